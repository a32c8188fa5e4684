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

fn stdout_of(args: &[&str]) -> String {
    let o = osid().args(args).output().unwrap();
    assert!(o.status.success(), "osid {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `--help` of the tool and of each command succeeds and lists every option.
#[test]
fn help_of_each_command_lists_its_options() {
    let top = stdout_of(&["--help"]);
    for cmd in ["info", "run", "plot"] {
        assert!(top.contains(cmd), "{top}");
    }
    let cases: [(&str, &[&str]); 3] = [
        ("info", &["--fixed-base", "--allow-massless", "--package-dir"]),
        ("run", &["--out", "--plots", "--force", "--backend", "--mode", "--formulation", "--duration", "--seed", "--quiet"]),
        ("plot", &["--out"]),
    ];
    for (cmd, options) in cases {
        let help = stdout_of(&[cmd, "--help"]);
        for o in options {
            assert!(help.contains(o), "osid {cmd} --help lacks {o}:\n{help}");
        }
    }
}

/// The value spellings of `osid run` are the scenario file's (`osid_scenario::choice`).
#[test]
fn run_help_lists_the_scenario_spellings() {
    use osid::scenario::choice::Choice;
    let help = stdout_of(&["run", "--help"]);
    let names = osid::tasks::Formulation::NAMES.iter().chain(osid::scenario::Mode::NAMES).chain(&["native", "rapier"]);
    for n in names {
        assert!(help.contains(n), "{n}:\n{help}");
    }
}

/// `--opt=value` and `--opt value` are the same; a short run with `--seed=3` passes.
#[test]
fn run_accepts_opt_equals_value() {
    let scenario = root().join("scenarios/reach.toml");
    let o = osid().args(["run", scenario.to_str().unwrap(), "--seed=3", "--duration=0.05", "--formulation", "full", "-q"]).output().unwrap();
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stdout).is_empty());
}

/// An unknown option or value fails with a message naming it and a nonzero status.
#[test]
fn unknown_option_is_a_clear_error() {
    let scenario = root().join("scenarios/reach.toml");
    for (args, says) in [
        (vec!["run", scenario.to_str().unwrap(), "--bogus"], "unexpected argument '--bogus'"),
        (vec!["run", scenario.to_str().unwrap(), "--formulation=reduced_explicit"], "invalid value 'reduced_explicit'"),
        (vec!["plot", "run.mcap", "--dpi", "3"], "unexpected argument '--dpi'"),
        (vec!["info", "--package-dir"], "a value is required"),
        (vec!["frobnicate"], "unrecognized subcommand"),
    ] {
        let o = osid().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `osid recover`: a log cut as a crash leaves it (a prefix: the writer never seeks back) is
/// copied into a complete file with a summary, holding every message of the cut file's whole
/// chunks; a file that is not MCAP is an error.
#[test]
fn recover_reindexes_a_cut_log() {
    let dir = std::env::temp_dir().join(format!("osid-cli-recover-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (full, cut, fixed) = (dir.join("run.mcap"), dir.join("cut.mcap"), dir.join("fixed.mcap"));
    let o = osid().args(["run", root().join("scenarios/reach.toml").to_str().unwrap(), "--duration=2.5", "--quiet", "--out", full.to_str().unwrap()]).output().unwrap();
    // Cut short at 2.5 s the reach's final checks may fail (exit 1): only the log matters here.
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&full).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4]).unwrap();
    let o = osid().args(["run", root().join("scenarios/reach.toml").to_str().unwrap(), "--duration=2.5", "--quiet", "--exact-log", "--force", "--out", full.to_str().unwrap()]).output().unwrap();
    assert!(matches!(o.status.code(), Some(0 | 1)), "{}", String::from_utf8_lossy(&o.stderr));
    let exact = osid::capture::LogReader::open(&full).unwrap();
    assert_eq!(exact.messages("/tf").count(), 2500, "--exact-log: /tf at every tick");
    let held = osid::capture::LogReader::open(&cut).unwrap();
    assert!(held.truncated());
    assert!(!matches!(mcap::Summary::read(&std::fs::read(&cut).unwrap()), Ok(Some(_))));

    let o = osid().args(["recover", cut.to_str().unwrap(), fixed.to_str().unwrap()]).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("was cut"), "{stdout}");
    let fixed_bytes = std::fs::read(&fixed).unwrap();
    let summary = mcap::Summary::read(&fixed_bytes).unwrap().expect("a summary");
    let n: u64 = held.topics().iter().map(|t| t.count).sum();
    assert_eq!(summary.stats.unwrap().message_count, n);
    assert!(n > 1000);

    std::fs::write(&cut, b"not a log").unwrap();
    let o = osid().args(["recover", cut.to_str().unwrap(), fixed.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not an MCAP file"));
    std::fs::remove_dir_all(&dir).ok();
}
