//! The scalar path of the SIMD layer (`osid_hqp::kernels`, forced by `OSID_SIMD=scalar`) on a
//! whole motion: `scenarios/reach.toml` runs in a child process of this test binary with the
//! scalar path forced, passes all its checks there, and its final state (q, v) agrees with this
//! process's run (the vector path, where the CPU has one) to `TOL`. The two differ by the
//! rounding of the solver's fused multiply-adds only.
mod common;
use common::root;
use osid_scenario::{Scenario, Session, SessionOptions};
use std::process::Command;

/// Set (to the output file) in the child process only.
const CHILD_OUT: &str = "OSID_TEST_SCALAR_PATH_OUT";
/// Largest difference of a final coordinate (rad, m, rad/s, m/s) between the two paths
/// (measured on x86-64-v3: 1.3e-12).
const TOL: f64 = 1e-9;

/// Runs reach; returns whether it passed, its report, and the final `q` then `v`.
fn reach() -> (bool, String, Vec<f64>) {
    let sc = Scenario::from_file(root().join("scenarios/reach.toml")).unwrap_or_else(|e| panic!("{e}"));
    let mut s = Session::new(sc, SessionOptions::default()).unwrap();
    while s.step().unwrap() {}
    let state = [s.q(), s.v()].concat();
    let summary = s.finish().unwrap();
    (summary.passed(), summary.report(), state)
}

/// The child's half: does nothing unless spawned by the test below.
#[test]
fn reach_child_on_the_scalar_path() {
    let Some(out) = std::env::var_os(CHILD_OUT) else { return };
    assert_eq!(osid_hqp::kernels::lanes(), 1, "OSID_SIMD=scalar did not force the scalar path");
    let (passed, report, state) = reach();
    assert!(passed, "reach on the scalar path failed:\n{report}");
    let text: String = state.iter().map(|v| format!("{v}\n")).collect();
    std::fs::write(out, text).unwrap();
}

#[test]
fn reach_on_the_scalar_path_agrees_with_the_vector_path() {
    if std::env::var_os(CHILD_OUT).is_some() {
        return;
    }
    let out = std::env::temp_dir().join(format!("osid-scalar-path-{}.txt", std::process::id()));
    let child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "reach_child_on_the_scalar_path", "--test-threads=1"])
        .env("OSID_SIMD", "scalar")
        .env(CHILD_OUT, &out)
        .output()
        .expect("spawn the scalar-path child");
    let (passed, report, state) = reach();
    assert!(passed, "reach failed:\n{report}");
    assert!(child.status.success(), "scalar-path child failed:\n{}{}", String::from_utf8_lossy(&child.stdout), String::from_utf8_lossy(&child.stderr));
    let text = std::fs::read_to_string(&out).expect("the child's final state");
    let _ = std::fs::remove_file(&out);
    let scalar: Vec<f64> = text.lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(scalar.len(), state.len());
    let diff = state.iter().zip(&scalar).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("reach: vector path ({} lanes) against scalar path, max |Δ(q, v)| at the end = {diff:.3e}", osid_hqp::kernels::lanes());
    assert!(diff <= TOL, "final states differ by {diff:e} > {TOL:e}");
}
