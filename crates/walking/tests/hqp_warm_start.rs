//! A reproducer for osid-hqp (ignored: it fails today). With the factored objective
//! ([`osid_walking::ObjectiveForm::Factored`]) of the test walk, the hierarchy of period 17
//! solved warm from period 16's solution and active set shifted by one sample ends with level 1's
//! slack norm 0.11980 and status `Optimal`, where a cold solve (and Clarabel) reach 0.11963 (x
//! differs by 0.87). Run: `cargo test -p osid-walking --test hqp_warm_start -- --ignored`.
mod common;
use common::*;
use osid_hqp::{ActiveRow, ActiveSet, ActiveSetSolver, Options};

#[test]
#[ignore = "osid-hqp: a warm start ends at a non-optimal level 1 (see the module doc)"]
fn warm_start_reaches_the_level_1_optimum() {
    let mut w = standing_walker();
    w.set_objective_form(osid_walking::ObjectiveForm::Factored).unwrap();
    for p in 0..17 {
        w.set_command(scripted_command(p)).unwrap();
        w.tick(0.1).unwrap();
    }
    let h16 = w.mpc().hierarchy().clone();
    let x16 = w.mpc().solution().to_vec();
    let act16 = w.mpc().hqp_solution().active.clone();
    w.set_command(scripted_command(17)).unwrap();
    w.tick(0.1).unwrap();
    let h17 = w.mpc().hierarchy().clone();
    let n = w.mpc().samples();
    let mut xs = x16.clone();
    for a in 0..2 { for i in 0..n - 1 { xs[a * n + i] = x16[a * n + i + 1]; } }
    let zr = n * 8;
    let l0: Vec<ActiveRow> = act16[0].iter().filter_map(|r| if r.row < zr { r.row.checked_sub(8).map(|row| ActiveRow { row, bound: r.bound }) } else { Some(*r) }).collect();
    let set = ActiveSet { levels: vec![l0, act16[1].clone()], bounds: vec![] };
    let mut s = ActiveSetSolver::new(&h16, Options::default());
    let c16 = s.solve(&h16).unwrap().x.clone();
    assert!(c16.iter().zip(&x16).all(|(a, b)| (a - b).abs() < 1e-9), "the walker's period 16 is a cold solve's");
    s.set_warm_start(&set, Some(&xs));
    let warm = s.solve(&h17).unwrap().clone();
    let cold = osid_hqp::solve(&h17).unwrap();
    println!("warm {:?}, cold {:?}", warm.slack_norms, cold.slack_norms);
    assert!(warm.slack_norms[1] <= cold.slack_norms[1] + 1e-9, "warm level 1 {} > cold {}", warm.slack_norms[1], cold.slack_norms[1]);
}
