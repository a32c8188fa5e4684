//! `osid plot` renders the figures of a run in Rust: a short reach run, plotted with a PATH that
//! has no Python, gives one SVG per figure with its title and drawn lines.
use std::path::{Path, PathBuf};
use std::process::Command;

fn osid(path_env: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_osid"));
    c.env("PATH", path_env).env_remove("OSID_PYTHON");
    c
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Polylines with at least two points.
fn drawn_lines(svg: &str) -> usize {
    svg.match_indices("<polyline").filter(|(i, _)| svg[*i..].split("points=\"").nth(1).and_then(|s| s.split('"').next()).is_some_and(|p| p.split_whitespace().count() >= 2)).count()
}

#[test]
fn plot_of_a_reach_run_needs_no_python() {
    let dir = std::env::temp_dir().join(format!("osid-plot-{}", std::process::id()));
    let empty = dir.join("bin");
    std::fs::create_dir_all(&empty).unwrap();
    let log = dir.join("reach.mcap");
    let scenario = root().join("scenarios/reach.toml");
    let o = osid(&empty).args(["run", scenario.to_str().unwrap(), "--duration=0.5", "-q", "--force", "--out"]).arg(&log).output().unwrap();
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("figures");
    let o = osid(&empty).arg("plot").arg(&log).arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let expected = [
        ("joints", "hrp2c · reach — joint positions within their limits"),
        ("forces", "hrp2c · reach — vertical contact forces"),
        ("com", "hrp2c · reach — CoM and capture point on the ground"),
        ("timing", "hrp2c · reach — controller compute time (500 ticks)"),
    ];
    for (name, title) in expected {
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap_or_else(|e| panic!("{name}.svg: {e}"));
        assert!(svg.contains(title), "{name}.svg lacks its title {title:?}");
        assert!(drawn_lines(&svg) > 0, "{name}.svg draws no line");
    }
    for (name, series) in [("joints", "other joints"), ("forces", "left_foot (controller)"), ("com", "capture point"), ("timing", "total (median")] {
        assert!(std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap().contains(series), "{name}: {series}");
    }
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("walking: no data, skipped") && !out.join("walking.svg").exists(), "{stdout}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plot_only_and_unknown_figure() {
    let o = Command::new(env!("CARGO_BIN_EXE_osid")).args(["plot", "x.mcap", "--only=joints,nope"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("invalid value 'nope'"));
}
