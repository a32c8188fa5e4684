//! Iterations of the per-period solve, cold against warm (unshifted and shifted), on the test
//! walk and at the clipped top speed: the same plans, fewer iterations warm.
mod common;
use common::*;
use osid_walking::{ObjectiveForm, VelocityCommand, WarmStart};

struct Run {
    total: usize,
    max: usize,
    solves: usize,
    fallbacks: usize,
    /// The largest difference between a solve and a fresh solver's cold solve of its QP.
    max_vs_fresh: f64,
}

fn run(form: ObjectiveForm, mode: WarmStart, command: impl Fn(usize) -> VelocityCommand, periods: usize) -> Run {
    let mut w = standing_walker();
    w.set_objective_form(form).unwrap();
    w.set_warm_start(mode);
    let mut r = Run { total: 0, max: 0, solves: 0, fallbacks: 0, max_vs_fresh: 0.0 };
    for period in 0..periods {
        w.set_command(command(period)).unwrap();
        w.tick(0.1).unwrap();
        let it = w.plan().iterations;
        (r.total, r.max, r.solves) = (r.total + it, r.max.max(it), r.solves + 1);
        let h = w.mpc().hierarchy();
        let fresh = osid_hqp::solve(h).unwrap();
        let d = fresh.x.iter().zip(w.mpc().solution()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        r.max_vs_fresh = r.max_vs_fresh.max(d);
    }
    r.fallbacks = w.mpc().fallbacks();
    r
}

fn compare(name: &str, command: impl Fn(usize) -> VelocityCommand + Copy, periods: usize) -> [Run; 3] {
    let runs = [WarmStart::Cold, WarmStart::Unshifted, WarmStart::Shifted].map(|m| run(ObjectiveForm::Stacked, m, command, periods));
    for (m, r) in ["cold", "unshifted", "shifted"].iter().zip(&runs) {
        println!("{name}, {m}: {} iterations over {} solves (mean {:.1}, max {}), {} cold fallbacks, max |x − x_fresh| {:.1e}", r.total, r.solves, r.total as f64 / r.solves as f64, r.max, r.fallbacks, r.max_vs_fresh);
        assert!(r.max_vs_fresh < 1e-8, "{name}, {m}: the solve and a fresh solver's differ by {:.3e}", r.max_vs_fresh);
    }
    runs
}

#[test]
fn warm_starts_take_fewer_iterations_than_cold_solves() {
    let [cold, unshifted, shifted] = compare("test walk", scripted_command, 115);
    assert!(shifted.total < cold.total && unshifted.total < cold.total);
    let [cold, unshifted, shifted] = compare("top speed", |_| cmd(2.0, 0.0, 0.0), 60);
    assert!(shifted.total < cold.total && unshifted.total < cold.total);
}

/// The factored objective, solved by osid-hqp's dual path: the same plans as a fresh
/// active-set solver's, cold and warm (unshifted, shifted), with no fallback to the active-set
/// solver.
#[test]
fn the_factored_objective_gives_the_same_plans() {
    for mode in [WarmStart::Cold, WarmStart::Unshifted, WarmStart::Shifted] {
        let r = run(ObjectiveForm::Factored, mode, scripted_command, 115);
        println!("factored (dual), {mode:?}: {} iterations over {} solves (mean {:.1}, max {}), {} fallbacks, max |x − x_fresh| {:.1e}", r.total, r.solves, r.total as f64 / r.solves as f64, r.max, r.fallbacks, r.max_vs_fresh);
        assert!(r.max_vs_fresh < 1e-8);
        assert_eq!(r.fallbacks, 0);
    }
    // the same minimizer as the stacked rows, period by period along the walk
    let mut stacked = standing_walker();
    let mut factored = standing_walker();
    factored.set_objective_form(ObjectiveForm::Factored).unwrap();
    factored.set_warm_start(WarmStart::Unshifted);
    let mut worst: f64 = 0.0;
    for period in 0..115 {
        for w in [&mut stacked, &mut factored] {
            w.set_command(scripted_command(period)).unwrap();
            w.tick(0.1).unwrap();
        }
        let (a, b) = (stacked.mpc().solution(), factored.mpc().solution());
        worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(worst, f64::max);
    }
    println!("stacked vs factored plans: max |Δx| {worst:.1e}");
    assert!(worst < 1e-8, "the same minimizer");
}
