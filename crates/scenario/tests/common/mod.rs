//! Helpers shared by the scenario integration tests (each test binary uses a subset).
#![allow(dead_code)]
use osid_scenario::{CheckResult, RunSummary, Scenario, ScenarioError, Session, SessionOptions};
use std::path::{Path, PathBuf};

/// The repository root (scenario files name robots and scenes relative to it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Parses scenario text as if it were `test.toml` at the repository root.
pub fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_str(text, Path::new("test.toml"), &root())
}

/// Parses and builds the session (model-dependent checks happen there).
pub fn load(text: &str) -> Result<Session, ScenarioError> {
    Session::new(parse(text)?, SessionOptions::default())
}

/// Runs scenario text to its end.
pub fn run(text: &str) -> RunSummary {
    load(text).unwrap_or_else(|e| panic!("{e}")).run(|_| {}).unwrap()
}

/// Runs a scenario file (relative to the repository root) without a log, printing its report.
pub fn run_file(file: &str) -> RunSummary {
    run_file_with(file, SessionOptions::default())
}

/// [`run_file`] with session options (e.g. another backend).
pub fn run_file_with(file: &str, opts: SessionOptions) -> RunSummary {
    let sc = Scenario::from_file(root().join(file)).unwrap_or_else(|e| panic!("{e}"));
    let t0 = std::time::Instant::now();
    let s = Session::new(sc, opts).unwrap().run(|_| {}).unwrap();
    eprintln!("{file}: {:.1} s of simulated time in {:.1} s\n{}", s.t_end, t0.elapsed().as_secs_f64(), s.report());
    s
}

/// The end-of-run check called `name`.
pub fn check<'a>(s: &'a RunSummary, name: &str) -> &'a CheckResult {
    s.checks.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("no check `{name}` in\n{}", s.report()))
}

/// The 1-based line an error points at.
pub fn line_of(e: &ScenarioError) -> usize {
    match e {
        ScenarioError::Parse { line, .. } | ScenarioError::Invalid { line, .. } => *line,
        other => panic!("expected an error with a line, got {other}"),
    }
}

/// The 1-based line of `text` that contains `needle`.
pub fn line_containing(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).expect("needle") + 1
}
