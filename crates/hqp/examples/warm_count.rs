//! Small driver for instruction counts of the warm solve (repeatable on a loaded
//! machine, unlike wall time):
//! `valgrind --tool=callgrind --toggle-collect='*ActiveSetSolver*solve*' \
//!     target/release/examples/warm_count [reps] [reduced|full]`
//! One cold solve, then `reps` warm solves of the bench hierarchy (seed 42) perturbed
//! by 1e-5 (same sequence as the profile example); prints the mean iterations per stage.
use osid_hqp::random::{controller_like, perturb};
use osid_hqp::{ActiveSetSolver, Options};
use rand::SeedableRng;

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    let reduced = std::env::args().nth(2).as_deref() != Some("full");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    let h = controller_like(&mut rng, reduced);
    let mut hp = h.clone();
    let mut s = ActiveSetSolver::new(&hp, Options::default());
    let cold = s.solve(&hp).unwrap().iterations;
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut its = 0usize;
    let mut per = vec![0usize; h.num_levels() + 1];
    for k in 1..=reps {
        if k % 64 == 0 {
            hp = h.clone();
        }
        perturb(&mut hp, &mut r, 1e-5);
        let so = s.solve(&hp).unwrap();
        its += so.iterations;
        for (a, b) in per.iter_mut().zip(&so.level_iterations) {
            *a += b;
        }
    }
    println!(
        "{}: cold {cold} iterations; {reps} warm solves, mean iterations {:.2}, per stage {:?}",
        if reduced { "reduced" } else { "full" },
        its as f64 / reps as f64,
        per.iter().map(|v| format!("{:.2}", *v as f64 / reps as f64)).collect::<Vec<_>>()
    );
}
