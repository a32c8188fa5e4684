//! osid-hqp benchmarks on controller-shaped hierarchies: the dedicated active-set
//! solver (cold and warm), the Clarabel cascade, and a single weighted Clarabel QP.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use osid_hqp::random::{controller_like, perturb};
use osid_hqp::{cascade, ActiveSetSolver, Options};
use rand::SeedableRng;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    for (label, reduced) in [("reduced", true), ("full", false)] {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
        let h = controller_like(&mut rng, reduced);
        eprintln!("{label}: n = {}, levels = {}, rows = {}", h.n(), h.num_levels(), h.total_rows());
        let mut g = c.benchmark_group(format!("hqp_{label}"));
        g.bench_function(BenchmarkId::new("active_set", "cold"), |b| {
            let mut s = ActiveSetSolver::new(&h, Options { warm_start: false, ..Default::default() });
            b.iter(|| black_box(s.solve(black_box(&h)).unwrap().iterations))
        });
        g.bench_function(BenchmarkId::new("active_set", "warm"), |b| {
            // 1 kHz case: data changes slightly between calls
            let mut hp = h.clone();
            let mut s = ActiveSetSolver::new(&hp, Options::default());
            s.solve(&hp).unwrap();
            let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(7);
            let base = h.clone();
            let mut k = 0usize;
            // only the solve is timed (perturbing ~n·rows entries with Gaussian noise
            // costs as much as a warm solve itself)
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    k += 1;
                    if k % 64 == 0 {
                        hp.clone_from(&base);
                    }
                    perturb(&mut hp, &mut r, 1e-5);
                    let t0 = std::time::Instant::now();
                    black_box(s.solve(black_box(&hp)).unwrap().iterations);
                    total += t0.elapsed();
                }
                total
            })
        });
        g.bench_function(BenchmarkId::new("clarabel", "cascade"), |b| {
            let o = cascade::CascadeOptions::default();
            b.iter(|| black_box(cascade::solve(black_box(&h), &o).map(|s| s.x[0]).unwrap_or(0.0)))
        });
        g.bench_function(BenchmarkId::new("clarabel", "weighted_qp"), |b| {
            let o = cascade::CascadeOptions { tol: 1e-8, ..Default::default() };
            let w: Vec<f64> = (0..h.num_levels()).map(|k| 10f64.powi(-2 * k as i32)).collect();
            b.iter(|| black_box(cascade::solve_weighted(black_box(&h), &w, 1e-8, &o).map(|s| s.x[0]).unwrap_or(0.0)))
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
