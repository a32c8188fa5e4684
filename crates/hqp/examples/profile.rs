//! Timing / iteration profile on controller-shaped hierarchies (same seeds as the bench).
//! `cargo run -p osid-hqp --release --example profile [reps]`
use osid_hqp::random::{controller_like, perturb};
use osid_hqp::{ActiveSetSolver, Options};
use rand::SeedableRng;
use std::time::Instant;

/// "median (10th percentile)" — the low percentile is robust to other jobs.
fn median(v: &mut [f64]) -> String {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    format!("{:.1} (p10 {:.1})", v[v.len() / 2], v[v.len() / 10])
}

fn main() {
    let reps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let only = std::env::args().nth(2).unwrap_or_default();
    for (label, reduced) in [("reduced", true), ("full", false)] {
        if !only.is_empty() && only != label {
            continue;
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
        let h = controller_like(&mut rng, reduced);
        let mut s = ActiveSetSolver::new(&h, Options { warm_start: false, ..Default::default() });
        let sol = s.solve(&h).unwrap().clone();
        let sizes: Vec<usize> = (0..h.num_levels()).map(|k| h.level(k).rows()).collect();
        println!("{label}: n = {}, rows {:?}, cold iterations {} per stage {:?}", h.n(), sizes, sol.iterations, sol.level_iterations);
        let warm_only = std::env::args().nth(3).as_deref() == Some("warm");
        let mut t = Vec::with_capacity(reps);
        for _ in 0..if warm_only { 1 } else { reps } {
            let t0 = Instant::now();
            std::hint::black_box(s.solve(&h).unwrap().iterations);
            t.push(t0.elapsed().as_secs_f64() * 1e6);
        }
        println!("  cold median {} us", median(&mut t));
        let mut hp = h.clone();
        let mut s = ActiveSetSolver::new(&hp, Options::default());
        s.solve(&hp).unwrap();
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut t = Vec::with_capacity(reps);
        let mut its = 0usize;
        let mut per = vec![0usize; h.num_levels() + 1];
        for k in 1..=reps {
            if k % 64 == 0 {
                hp = h.clone();
            }
            perturb(&mut hp, &mut r, 1e-5);
            let t0 = Instant::now();
            let so = s.solve(&hp).unwrap();
            t.push(t0.elapsed().as_secs_f64() * 1e6);
            its += so.iterations;
            for (a, b) in per.iter_mut().zip(&so.level_iterations) {
                *a += b;
            }
        }
        println!(
            "  warm median {} us, mean iterations {:.2}, per stage {:?}",
            median(&mut t),
            its as f64 / reps as f64,
            per.iter().map(|v| format!("{:.2}", *v as f64 / reps as f64)).collect::<Vec<_>>()
        );
    }
}
