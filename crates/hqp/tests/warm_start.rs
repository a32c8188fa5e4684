//! Warm start: after a small perturbation the warm solve equals a cold solve (x and
//! slack norms to 1e-8 relative) and takes fewer iterations: strictly fewer in ≥ 90 %
//! of the solves, more in ≤ 1 %, and at most half the iterations in total.
mod common;
use common::*;
use osid_hqp::random::{controller_like, perturb};
use osid_hqp::*;

#[test]
fn warm_equals_cold_in_fewer_iterations() {
    let (mut warm_total, mut cold_total, mut fewer, mut more, mut cases) = (0usize, 0usize, 0usize, 0usize, 0usize);
    for seed in 0..300u64 {
        let mut r = rng(seed);
        let mut h = controller_like(&mut r, seed % 3 != 0);
        let mut warm = ActiveSetSolver::new(&h, Options::default());
        warm.solve(&h).unwrap();
        for _tick in 0..3 {
            perturb(&mut h, &mut r, 1e-4);
            let w = warm.solve(&h).unwrap().clone();
            let mut cold = ActiveSetSolver::new(&h, Options { warm_start: false, ..Default::default() });
            let c = cold.solve(&h).unwrap().clone();
            assert_eq!(w.status, Status::Optimal);
            assert_eq!(c.status, Status::Optimal);
            // same answer (1e-8 relative on x and on every slack)
            let xn = 1.0 + norm(&c.x);
            let dx = norm(&w.x.iter().zip(&c.x).map(|(a, b)| a - b).collect::<Vec<_>>());
            assert!(dx <= 1e-8 * xn, "seed {seed}: warm x differs by {dx}");
            for k in 0..h.num_levels() {
                assert!((w.slack_norms[k] - c.slack_norms[k]).abs() <= 1e-8 * (1.0 + c.slack_norms[k]), "seed {seed} level {k}");
            }
            warm_total += w.iterations;
            cold_total += c.iterations;
            if w.iterations < c.iterations {
                fewer += 1;
            }
            if w.iterations > c.iterations {
                more += 1;
            }
            cases += 1;
        }
    }
    eprintln!("warm {warm_total} cold {cold_total} iterations over {cases} solves; warm fewer in {fewer}, more in {more}");
    assert!(2 * warm_total < cold_total, "warm start should at least halve the iterations: {warm_total} vs {cold_total}");
    assert!(fewer * 10 >= cases * 9, "warm start fewer iterations in only {fewer}/{cases}");
    assert!(more * 100 <= cases, "warm start needed more iterations in {more}/{cases}");
}

#[test]
fn unchanged_problem_needs_one_iteration_per_stage() {
    let mut r = rng(7);
    let h = controller_like(&mut r, true);
    let mut s = ActiveSetSolver::new(&h, Options::default());
    let c = s.solve(&h).unwrap().clone();
    let w = s.solve(&h).unwrap().clone();
    assert!(2 * w.iterations < c.iterations, "warm {} cold {}", w.iterations, c.iterations);
    s.reset_warm_start();
    let c2 = s.solve(&h).unwrap().clone();
    assert_eq!(c2.iterations, c.iterations);
    // explicit warm start from an active set
    let mut s2 = ActiveSetSolver::new(&h, Options::default());
    s2.set_warm_start(&c.active_set(), Some(&c.x));
    let w2 = s2.solve(&h).unwrap();
    assert!(w2.iterations < c.iterations);
}

#[test]
fn warm_start_does_not_recreate_regularization_cycle() {
    // Reduced bench hierarchy (seed 42, as in examples/profile.rs). Before the swap of
    // a released inequality for a dependent frozen row at freeze, every warm solve took
    // 5 iterations in the regularization stage (release, α = 0 block, twice, + final).
    let mut r = rng(42);
    let h = controller_like(&mut r, true);
    let mut hp = h.clone();
    let mut s = ActiveSetSolver::new(&hp, Options::default());
    s.solve(&hp).unwrap();
    let mut r = rng(7);
    let p = h.num_levels();
    let (mut reg, mut total) = (0usize, 0usize);
    for _ in 0..50 {
        perturb(&mut hp, &mut r, 1e-5);
        let w = s.solve(&hp).unwrap();
        assert_eq!(w.status, Status::Optimal);
        reg += w.level_iterations[p];
        total += w.iterations;
    }
    assert!(reg <= 60, "regularization stage: {reg} iterations in 50 warm solves");
    assert!(total <= 11 * 50, "{total} iterations in 50 warm solves");
}

/// `x ← H x` for the Householder reflection `H = I − 2 w wᵀ / ‖w‖²`.
fn reflect(w: &[f64], x: &mut [f64]) {
    let s = 2.0 * w.iter().zip(x.iter()).map(|(a, b)| a * b).sum::<f64>() / w.iter().map(|a| a * a).sum::<f64>();
    for (xi, wi) in x.iter_mut().zip(w) {
        *xi -= s * wi;
    }
}

#[test]
fn solve_from_a_mapped_start_survives_a_change_of_basis() {
    // The reduced formulation's variables are coordinates in kernels recomputed every tick: from
    // one solve to the next the basis turns. Here every row `a` becomes `a R` (`R` = three random
    // Householder reflections, so `x' = Rᵀ x` and `min ‖x‖²` is unchanged), after a 1e-4
    // perturbation. Stated: the plain warm start (the previous coordinates, a wrong point in the
    // new basis), `solve_from` the previous solution mapped (`Rᵀ x`) and a cold solve give the
    // same x (1e-8 relative) and slacks; the mapped start takes at most half the plain warm
    // start's iterations in total and fewer than the cold solves; and `solve_from` a start of the
    // wrong length is `solve`.
    let (mut plain_total, mut mapped_total, mut cold_total) = (0usize, 0usize, 0usize);
    for seed in 0..200u64 {
        let mut r = rng(1000 + seed);
        let mut h = controller_like(&mut r, true);
        let n = h.n();
        let opts = Options::default();
        let mut plain = ActiveSetSolver::new(&h, opts);
        let mut mapped = ActiveSetSolver::new(&h, opts);
        let x_prev = plain.solve(&h).unwrap().x.clone();
        mapped.solve(&h).unwrap();
        perturb(&mut h, &mut r, 1e-4);
        let ws: Vec<Vec<f64>> = (0..3).map(|_| (0..n).map(|_| osid_hqp::random::gauss(&mut r)).collect()).collect();
        // rows a ← a R = ((a H₁) H₂) H₃ (H symmetric: a H = (H aᵀ)ᵀ); x' = Rᵀ x = H₃ H₂ H₁ x
        for k in 0..h.num_levels() {
            let m = h.levels()[k].rows();
            let mut lm = h.level_mut(k).unwrap();
            for i in 0..m {
                let row = lm.row_mut(i);
                for w in &ws {
                    reflect(w, row);
                }
            }
        }
        let mut x_map = x_prev.clone();
        for w in &ws {
            reflect(w, &mut x_map);
        }
        let p = plain.solve(&h).unwrap().clone();
        let q = mapped.solve_from(&h, &x_map).unwrap().clone();
        let mut cold = ActiveSetSolver::new(&h, Options { warm_start: false, ..opts });
        let c = cold.solve(&h).unwrap().clone();
        for (label, s) in [("plain", &p), ("mapped", &q)] {
            assert_eq!(s.status, Status::Optimal, "seed {seed} {label}");
            let dx = norm(&s.x.iter().zip(&c.x).map(|(a, b)| a - b).collect::<Vec<_>>());
            assert!(dx <= 1e-8 * (1.0 + norm(&c.x)), "seed {seed}: {label} x differs from cold by {dx}");
            for k in 0..h.num_levels() {
                assert!((s.slack_norms[k] - c.slack_norms[k]).abs() <= 1e-8 * (1.0 + c.slack_norms[k]), "seed {seed} {label} level {k}");
            }
        }
        plain_total += p.iterations;
        mapped_total += q.iterations;
        cold_total += c.iterations;
        // wrong length: the same as `solve` from the same state
        let mut a = ActiveSetSolver::new(&h, opts);
        let mut b = ActiveSetSolver::new(&h, opts);
        a.solve(&h).unwrap();
        b.solve(&h).unwrap();
        let sa = a.solve(&h).unwrap().clone();
        let sb = b.solve_from(&h, &x_map[1..]).unwrap();
        assert!(sa.x == sb.x && sa.iterations == sb.iterations, "seed {seed}: solve_from with a short start differs from solve");
    }
    eprintln!("iterations after a change of basis: plain warm {plain_total}, mapped start {mapped_total}, cold {cold_total}");
    assert!(2 * mapped_total <= plain_total, "mapped start {mapped_total} vs plain warm {plain_total}");
    assert!(mapped_total < cold_total, "mapped start {mapped_total} vs cold {cold_total}");
}

/// `solve_from` a feasible start with no active set, on the walking MPC's QP of one period
/// (factored objective: 36 equality rows on 36 variables below 132 inequality rows; recorded
/// from `osid-walking`, period 17 of its test walk, started from period 16's solution shifted
/// by one sample): the level-1 optimum of a cold solve. The updated level decomposition once
/// ended the stage at slack 0.11980 (cold: 0.11963) with status `Optimal`; the stage's
/// stationarity check now rebuilds it.
#[test]
fn solve_from_a_feasible_start_reaches_the_level_optimum() {
    let bytes = include_bytes!("data/walking_mpc_solve_from.bin");
    let h = &osid_hqp::record::read(bytes, 1).unwrap()[0];
    let n = h.n();
    let tail = &bytes[bytes.len() - 8 * n..];
    let start: Vec<f64> = tail.chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect();
    let mut s = ActiveSetSolver::new(h, Options::default());
    let warm = s.solve_from(h, &start).unwrap().clone();
    let cold = solve(h).unwrap();
    assert_eq!(warm.status, Status::Optimal);
    assert!(warm.slack_norms[1] <= cold.slack_norms[1] + 1e-9, "warm level 1 {} > cold {}", warm.slack_norms[1], cold.slack_norms[1]);
    let dx = warm.x.iter().zip(&cold.x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(dx < 1e-8, "|x_warm − x_cold| = {dx:.3e}");
}
