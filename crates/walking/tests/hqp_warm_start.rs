//! A reproducer for osid-hqp (ignored: it fails today). With the factored objective
//! ([`osid_walking::ObjectiveForm::Factored`]) of the test walk, a fresh solver's
//! `solve_from(h17, x)` (the hierarchy of period 17, started from period 16's solution shifted by
//! one sample, no active set) ends with level 1's slack norm 0.11980 and status `Optimal`, where
//! a cold solve (and Clarabel) reach 0.11963 (x differs by 0.87).
//! Run: `cargo test -p osid-walking --test hqp_warm_start -- --ignored`.
mod common;
use common::*;
use osid_hqp::{ActiveSetSolver, Options};

#[test]
#[ignore = "osid-hqp: a warm start ends at a non-optimal level 1 (see the module doc)"]
fn warm_start_reaches_the_level_1_optimum() {
    let mut w = standing_walker();
    w.set_objective_form(osid_walking::ObjectiveForm::Factored).unwrap();
    for p in 0..17 {
        w.set_command(scripted_command(p)).unwrap();
        w.tick(0.1).unwrap();
    }
    let x16 = w.mpc().solution().to_vec();
    w.set_command(scripted_command(17)).unwrap();
    w.tick(0.1).unwrap();
    let h17 = w.mpc().hierarchy().clone();
    // period 16's solution shifted by one sample (no footstep landed in between)
    let n = w.mpc().samples();
    let mut xs = x16.clone();
    for a in 0..2 {
        xs[a * n..(a + 1) * n - 1].copy_from_slice(&x16[a * n + 1..(a + 1) * n]);
    }
    // a fresh solver (no active set) started from that point
    let mut s = ActiveSetSolver::new(&h17, Options::default());
    let warm = s.solve_from(&h17, &xs).unwrap().clone();
    let cold = osid_hqp::solve(&h17).unwrap();
    println!("warm {:?}, cold {:?}", warm.slack_norms, cold.slack_norms);
    assert!(warm.slack_norms[1] <= cold.slack_norms[1] + 1e-9, "warm level 1 {} > cold {}", warm.slack_norms[1], cold.slack_norms[1]);
}
