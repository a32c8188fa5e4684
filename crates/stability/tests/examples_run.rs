//! The crate's examples run and print what their documentation says: the hrp2c standing
//! posture's tools (the armchair and ladder postures take minutes in a test build: checked by
//! hand, `cargo run --release -p osid-stability --example hrp2c_postures`), the posture change
//! and the LP-against-gradient table.
use std::path::PathBuf;
use std::process::Command;

fn run(name: &str, args: &[&str]) -> String {
    let exe = std::env::current_exe().unwrap();
    let bin: PathBuf = exe.parent().unwrap().parent().unwrap().join("examples").join(name);
    assert!(bin.exists(), "{} not built", bin.display());
    let o = Command::new(&bin).args(args).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(o.status.success(), "{name} failed: {out}\n{}", String::from_utf8_lossy(&o.stderr));
    out
}

#[test]
fn standing_posture() {
    let out = run("hrp2c_postures", &["standing"]);
    assert!(out.contains("8 sensed points on 2 bodies"), "{out}");
    assert!(out.contains("Grübler 24 with 2 contact joints; nv − rank J_c = 24"), "{out}");
    assert!(out.contains("M-stop speed limits (4.17): forward"), "{out}");
}

#[test]
fn posture_change_and_balance_table() {
    let out = run("posture_change", &[]);
    assert!(out.contains("elbows back 0.00 m") && out.contains("elbows back 0.20 m"), "{out}");
    let table = run("balance_points", &[]);
    assert_eq!(table.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| polygon")).count(), 20, "{table}");
}
