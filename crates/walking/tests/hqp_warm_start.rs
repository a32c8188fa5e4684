//! osid-hqp's `ActiveSetSolver::solve_from` on the walk's QPs (factored objective): a fresh
//! solver (no active set) started from the previous period's solution shifted by one sample must
//! reach the same level-1 optimum as a cold solve, at every period of the test walk. (It once
//! ended period 17 at level-1 slack 0.11980 instead of 0.11963 with status `Optimal`.)
mod common;
use common::*;
use osid_hqp::{ActiveSetSolver, Options, Status};

#[test]
fn warm_start_reaches_the_level_1_optimum() {
    let mut w = standing_walker();
    w.set_objective_form(osid_walking::ObjectiveForm::Factored).unwrap();
    let n = w.mpc().samples();
    let mut worst: f64 = 0.0;
    for p in 0..115 {
        let prev = w.mpc().solution().to_vec();
        w.set_command(scripted_command(p)).unwrap();
        w.tick(0.1).unwrap();
        let h = w.mpc().hierarchy().clone();
        // the previous solution shifted by one sample (the footsteps as they were)
        let mut xs = prev.clone();
        for a in 0..2 {
            xs[a * n..(a + 1) * n - 1].copy_from_slice(&prev[a * n + 1..(a + 1) * n]);
        }
        let cold = osid_hqp::solve(&h).unwrap();
        for trial in 0..40 {
            let mut x0 = if trial % 2 == 0 { xs.clone() } else { prev.clone() };
            let scale = [0.0, 1e-6, 1e-4, 1e-2, 1e-1][trial / 2 % 5] * if trial >= 10 { 10.0 } else { 1.0 };
            for (j, v) in x0.iter_mut().enumerate() {
                *v += scale * (((j * 7919 + trial * 104729 + p * 31) % 1000) as f64 / 500.0 - 1.0);
            }
            let mut s = ActiveSetSolver::new(&h, Options::default());
            let warm = s.solve_from(&h, &x0).unwrap().clone();
            assert_eq!(warm.status, Status::Optimal);
            let dx = warm.x.iter().zip(&cold.x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            worst = worst.max(dx);
            if warm.slack_norms[1] > cold.slack_norms[1] + 1e-9 { println!("period {p} trial {trial}: warm level 1 {} > cold {} (|Δx| {dx:.3e})", warm.slack_norms[1], cold.slack_norms[1]); }
        }
    }
    println!("max |x_warm − x_cold| {worst:.1e}");
    assert!(worst < 1e-8);
}
