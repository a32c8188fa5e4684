//! The facade's examples are built by `cargo test`; this runs the closed-loop one and checks
//! its exit status and its log.
use std::path::PathBuf;

fn example(name: &str) -> PathBuf {
    // target/<profile>/deps/<this test> → target/<profile>/examples/<name>
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().join("examples").join(name)
}

#[test]
fn closed_loop_example_reaches_standing_and_logs() {
    let bin = example("closed_loop");
    assert!(bin.exists(), "{} not built", bin.display());
    let out = std::env::temp_dir().join(format!("osid-closed-loop-test-{}.mcap", std::process::id()));
    let o = std::process::Command::new(&bin).arg(&out).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "example failed: {stdout}\n{}", String::from_utf8_lossy(&o.stderr));
    let log = osid::capture::LogReader::open(&out).unwrap();
    assert!(!log.truncated());
    assert_eq!(log.messages("/tf").count(), 250, "the 3D topics at 100 Hz");
    let (t, e) = log.series("/controller", "tasks.hand.error_norm").unwrap();
    assert_eq!(t.len(), 2500);
    assert!(*e.last().unwrap() < 0.01);
    std::fs::remove_file(out).ok();
}
