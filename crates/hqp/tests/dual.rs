//! `DualActiveSet` (the dual path for inequalities below a triangular least-squares factor)
//! against the lexicographic active-set solver, cold and warm, on random problems: level 0
//! feasible inequalities (two-sided, one-sided, a few equalities and free rows, feasible around a
//! random point), level 1 an upper triangular factor with permuted columns and free rows (their
//! columns set by the regularization, untouched by level 0); and its errors.
mod common;
use common::*;
use osid_hqp::*;
use rand::Rng;

/// A random problem of `n` variables and `m` level-0 rows (seeded).
fn problem(seed: u64, n: usize, m: usize) -> Hierarchy {
    let mut r = rng(seed);
    let perm = {
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            p.swap(i, r.random_range(0..=i));
        }
        p
    };
    let free_rows: Vec<bool> = (0..n).map(|_| r.random_bool(0.1)).collect();
    let mut a1 = vec![0.0; n * n];
    let (mut lo1, mut hi1) = (vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        if free_rows[i] {
            (lo1[i], hi1[i]) = (f64::NEG_INFINITY, f64::INFINITY);
            continue;
        }
        for k in i..n {
            // a free row's column is untouched by every row
            if !free_rows[k] && (k == i || r.random_bool(0.6)) {
                a1[i * n + perm[k]] = if k == i { 1.0 + r.random::<f64>() } else { r.random::<f64>() - 0.5 };
            }
        }
        lo1[i] = 2.0 * r.random::<f64>() - 1.0;
        hi1[i] = lo1[i];
    }
    // the columns of the free rows (the regularization's): no level-0 row touches them, so the
    // lexicographic solution is the dual path's QP
    let mut regularized = vec![false; n];
    (0..n).filter(|&i| free_rows[i]).for_each(|i| regularized[perm[i]] = true);
    let x0: Vec<f64> = (0..n).map(|_| 0.2 * (r.random::<f64>() - 0.5)).collect();
    let mut a0 = vec![0.0; m * n];
    let (mut lo0, mut hi0) = (vec![0.0; m], vec![0.0; m]);
    for i in 0..m {
        let kind = r.random_range(0..10);
        if kind == 0 {
            (lo0[i], hi0[i]) = (f64::NEG_INFINITY, f64::INFINITY);
            continue;
        }
        let row = &mut a0[i * n..(i + 1) * n];
        for (c, v) in row.iter_mut().enumerate() {
            *v = if r.random_bool(0.5) && !regularized[c] { r.random::<f64>() - 0.5 } else { 0.0 };
        }
        let v: f64 = row.iter().zip(&x0).map(|(a, b)| a * b).sum();
        (lo0[i], hi0[i]) = match kind {
            1 if i % 7 == 0 => (v, v),
            1..=3 => (f64::NEG_INFINITY, v + 0.05 * r.random::<f64>()),
            4..=6 => (v - 0.05 * r.random::<f64>(), f64::INFINITY),
            _ => (v - 0.05 * r.random::<f64>(), v + 0.05 * r.random::<f64>()),
        };
    }
    let mut h = Hierarchy::new(n);
    h.push_level_row_major(m, &a0, &lo0, &hi0, "inequalities").unwrap();
    h.push_level_row_major(n, &a1, &lo1, &hi1, "objective").unwrap();
    let x_ref: Vec<f64> = (0..n).map(|_| r.random::<f64>() - 0.5).collect();
    h.set_regularization(Some(&x_ref), None).unwrap();
    h
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn the_dual_path_matches_the_active_set_solver() {
    let (mut worst, mut active) = (0.0f64, 0usize);
    for seed in 0..200u64 {
        let n = 4 + (seed as usize % 30);
        let mut h = problem(seed, n, 3 * n);
        let mut dual = DualActiveSet::new(&h, Options::default());
        for step in 0..3 {
            if step > 0 {
                // a warm start: the same rows, the bounds moved a little
                let mut l = h.level_mut(0).unwrap();
                let (lo, hi) = l.bounds_mut();
                for i in 0..lo.len() {
                    if lo[i].is_finite() && hi[i].is_finite() && lo[i] == hi[i] {
                        continue;
                    }
                    lo[i] += 1e-3 * step as f64;
                    hi[i] += 1e-3 * step as f64;
                }
            }
            let d = dual.solve(&h).unwrap().clone();
            let a = osid_hqp::solve(&h).unwrap();
            assert_eq!(d.status, Status::Optimal);
            assert!(d.slack_norms[0] < 1e-9, "seed {seed}: level 0 slack {}", d.slack_norms[0]);
            let dx = max_diff(&d.x, &a.x) / (1.0 + norm(&a.x));
            assert!(dx < 1e-8, "seed {seed} step {step}: |x_dual − x_active_set| = {dx:.3e}");
            worst = worst.max(dx);
            active += d.active[0].len();
        }
    }
    println!("dual vs active set: max relative |Δx| {worst:.1e}, {active} active rows over 600 solves");
    assert!(active > 600);
}

#[test]
fn the_dual_path_reports_what_it_cannot_solve() {
    let h = problem(3, 6, 12);
    let mut dual = DualActiveSet::new(&h, Options::default());
    // infeasible level 0: x_0 ≥ 1 and x_0 ≤ 0, below an identity objective
    let mut bad = Hierarchy::new(2);
    bad.push_level_row_major(2, &[1.0, 0.0, 1.0, 0.0], &[1.0, f64::NEG_INFINITY], &[f64::INFINITY, 0.0], "c").unwrap();
    bad.push_level_row_major(2, &[1.0, 0.0, 0.0, 1.0], &[0.0, 0.0], &[0.0, 0.0], "o").unwrap();
    assert!(matches!(dual.solve(&bad), Err(HqpError::Infeasible { level: 0, .. })));
    // a level 1 that is not triangular under any column order: a full square matrix
    let mut full = Hierarchy::new(2);
    full.push_level_row_major(1, &[1.0, 1.0], &[0.0], &[1.0], "c").unwrap();
    full.push_level_row_major(2, &[1.0, 2.0, 3.0, 4.0], &[0.0, 0.0], &[0.0, 0.0], "o").unwrap();
    assert!(matches!(dual.solve(&full), Err(HqpError::Unsupported { .. })));
    // three levels
    let mut three = Hierarchy::new(1);
    for k in 0..3 {
        three.push_level_row_major(1, &[1.0], &[0.0], &[0.0], &format!("l{k}")).unwrap();
    }
    assert!(matches!(dual.solve(&three), Err(HqpError::Unsupported { .. })));
}
