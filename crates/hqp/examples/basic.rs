//! Minimal use of osid-hqp: two levels, bounds, oracle check.
use osid_hqp::{cascade, faer, lexicographic_compare, ActiveSetSolver, Hierarchy, Options};

fn main() {
    let mut h = Hierarchy::new(3);
    h.push_level(faer::mat![[1.0, 1.0, 1.0]].as_ref(), &[1.0], &[1.0], "sum").unwrap();
    h.push_level(faer::mat![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]].as_ref(), &[0.8, 0.8], &[f64::INFINITY, f64::INFINITY], "wishes").unwrap();
    h.set_bounds(&[-1.0; 3], &[1.0; 3]).unwrap();
    let mut solver = ActiveSetSolver::new(&h, Options::default());
    let sol = solver.solve(&h).unwrap().clone();
    let c = cascade::solve(&h, &Default::default()).unwrap();
    println!("x = {:?}, slack norms = {:?}, iterations = {}", sol.x, sol.slack_norms, sol.iterations);
    println!("cascade x = {:?}", c.x);
    assert!(lexicographic_compare(&h, &sol.x, &c.x, 1e-6).a_not_worse());
}
