//! The `osid` command line on bad input: errors name the line, outputs are not overwritten.
use std::process::Command;

fn osid() -> Command {
    Command::new(env!("CARGO_BIN_EXE_osid"))
}

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn run_refuses_to_overwrite_without_force() {
    let dir = std::env::temp_dir().join(format!("osid-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run.mcap");
    std::fs::write(&out, b"keep me").unwrap();
    let o = osid().args(["run", root().join("scenarios/reach.toml").to_str().unwrap(), "--out", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("exists; pass --force"), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&out).unwrap(), b"keep me");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_names_the_line_of_a_typo() {
    let dir = std::env::temp_dir().join(format!("osid-cli-typo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/reach.toml")).unwrap();
    let bad = text.replace("type = \"gaze\"", "type = \"gaze_task\"").replace("../", &format!("{}/", root().display()));
    let line = bad.lines().position(|l| l.contains("gaze_task")).unwrap() + 1;
    let f = dir.join("bad.toml");
    std::fs::write(&f, bad).unwrap();
    let o = osid().args(["run", f.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("bad.toml:{line}: unknown task type `gaze_task`")), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plot_of_a_missing_file_is_an_error() {
    let o = osid().args(["plot", "/nonexistent/run.mcap"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no such file"));
}

/// The MuJoCo plant runs from Python: `--backend mujoco` says where, before any run.
#[test]
fn run_with_mujoco_points_at_python() {
    let o = osid().args(["run", root().join("scenarios/reach.toml").to_str().unwrap(), "--backend", "mujoco"]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("python -m osid run SCENARIO --backend mujoco"), "{err}");
}
