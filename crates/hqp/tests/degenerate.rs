//! Degenerate hierarchies against the cascade (same checks as cascade_agreement):
//! duplicated rows, zero rows, a level that is an exact copy of a higher one, lo = hi
//! on inequality-typed rows, huge and tiny scales; plus damping.
mod common;
use common::*;
use osid_hqp::random::{random_hierarchy, RandomSpec};
use osid_hqp::*;

fn spec(seed: u64) -> RandomSpec {
    let mut r = rng(seed);
    RandomSpec::random(&mut r, (5, 25), (2, 6))
}

fn run(label: &str, max_failed: usize, f: impl Fn(&mut RandomSpec)) {
    let mut st = Stats::default();
    for seed in 0..120u64 {
        let mut s = spec(seed);
        f(&mut s);
        let h = random_hierarchy(&mut rng(seed + 77), &s);
        check_against_cascade(&h, &format!("{label} seed {seed}"), &mut st);
    }
    eprintln!("{label}: {st:?}");
    assert!(st.cascade_failed <= max_failed, "{label}: {st:?}");
}

// Seed 41 used to fail here: x differed from the cascade's by 3.4e-4 with equal slacks
// and a larger ‖x‖. Diagnosis: level 2 holds two nearly parallel equality rows
// (multipliers ±2e3); Clarabel holds them only to ~1.5e-7 instead of its 1e-9 band, and
// that violation buys exactly the ‖x‖² difference (Σ μ·w ≈ 6.5e-4). The active-set x
// satisfies the final-stage KKT conditions to 2.6e-14 with correct signs; it is now
// accepted through `final_stage_certificate` (tests/common/mod.rs).
#[test]
fn duplicated_rows() {
    run("dup", 24, |s| s.p_duplicate = 0.4);
}
#[test]
fn zero_rows() {
    run("zero", 24, |s| s.p_zero_row = 0.3);
}
#[test]
fn copied_levels() {
    run("copy", 24, |s| s.p_copy_level = 0.6);
}
#[test]
fn flat_double_bounds() {
    run("flat", 24, |s| {
        s.p_ineq = 1.0;
        s.p_flat_double = 0.7
    });
}
#[test]
fn huge_scale() {
    // Clarabel fails on most 1e6-scaled problems; the active set is checked where it
    // succeeds, and against its own unscaled solution in `scale_invariance`.
    run("huge", 120, |s| s.scale = 1e6);
}
#[test]
fn tiny_scale() {
    run("tiny", 24, |s| s.scale = 1e-6);
}
#[test]
fn mixed_level_scales() {
    run("spread", 24, |s| s.level_scale_spread = 1e3);
}

#[test]
fn scale_invariance() {
    // scaling all data by s leaves x unchanged and scales the slacks by s
    for seed in 0..100u64 {
        let s0 = spec(seed);
        let h1 = random_hierarchy(&mut rng(seed), &s0);
        for scale in [1e-6, 1e6] {
            let mut s1 = s0.clone();
            s1.scale = scale;
            let h2 = random_hierarchy(&mut rng(seed), &s1);
            let a = solve(&h1).unwrap();
            let b = solve(&h2).unwrap();
            let d = norm(&a.x.iter().zip(&b.x).map(|(p, q)| p - q).collect::<Vec<_>>());
            assert!(d <= 1e-6 * (1.0 + norm(&a.x)), "seed {seed} scale {scale}: x moved by {d}");
            for k in 0..h1.num_levels() {
                assert!((b.slack_norms[k] / scale - a.slack_norms[k]).abs() <= 1e-6 * (1.0 + a.slack_norms[k]), "seed {seed} level {k}");
            }
        }
    }
}

#[test]
fn damping_matches_closed_form() {
    // one equality level, full row rank, damping d: x = Aᵀ(AAᵀ + d²I)⁻¹ b from x0 = 0
    let mut h = Hierarchy::new(3);
    h.push_level(faer::mat![[1.0, 2.0, 0.0], [0.0, 1.0, 1.0]].as_ref(), &[1.0, 2.0], &[1.0, 2.0], "t").unwrap();
    let d: f64 = 0.5;
    h.set_damping(0, d).unwrap();
    let sol = solve(&h).unwrap();
    // (AAᵀ + d²I) = [[5 + d², 2], [2, 2 + d²]]
    let (a11, a12, a22) = (5.0 + d * d, 2.0, 2.0 + d * d);
    let det = a11 * a22 - a12 * a12;
    let y = [(a22 * 1.0 - a12 * 2.0) / det, (a11 * 2.0 - a12 * 1.0) / det];
    let x = [y[0], 2.0 * y[0] + y[1], y[1]];
    for j in 0..3 {
        assert!((sol.x[j] - x[j]).abs() < 1e-12, "{:?} vs {:?}", sol.x, x);
    }
    // damping leaves a residual (reported as slack), undamped does not
    assert!(sol.slack_norms[0] > 1e-3);
    h.set_damping(0, 0.0).unwrap();
    assert!(solve(&h).unwrap().slack_norms[0] < 1e-12);
}

#[test]
fn damping_towards_the_reference_matches_closed_form() {
    // one equality level, full row rank, damping d towards x_ref:
    // x = x_ref + Aᵀ(AAᵀ + d²I)⁻¹ (b − A x_ref), whatever the solve starts from
    let mut h = Hierarchy::new(3);
    h.push_level(faer::mat![[1.0, 2.0, 0.0], [0.0, 1.0, 1.0]].as_ref(), &[1.0, 2.0], &[1.0, 2.0], "t").unwrap();
    let d: f64 = 0.5;
    h.set_damping(0, d).unwrap();
    let xr = [0.3, -0.2, 0.5];
    h.set_regularization(Some(&xr), None).unwrap();
    let r = [1.0 - (xr[0] + 2.0 * xr[1]), 2.0 - (xr[1] + xr[2])];
    let (a11, a12, a22) = (5.0 + d * d, 2.0, 2.0 + d * d);
    let det = a11 * a22 - a12 * a12;
    let y = [(a22 * r[0] - a12 * r[1]) / det, (a11 * r[1] - a12 * r[0]) / det];
    let want = [xr[0] + y[0], xr[1] + 2.0 * y[0] + y[1], xr[2] + y[1]];
    let opts = Options { damping_anchor: DampingAnchor::Reference, ..Options::default() };
    let mut s = ActiveSetSolver::new(&h, opts);
    for start in [None, Some([4.0, -3.0, 7.0])] {
        if let Some(x) = start {
            s.set_warm_start(&ActiveSet::default(), Some(&x));
        }
        let x = s.solve(&h).unwrap().x.clone();
        for j in 0..3 {
            assert!((x[j] - want[j]).abs() < 1e-12, "start {start:?}: {x:?} vs {want:?}");
        }
    }
}

#[test]
fn reference_anchored_damping_is_the_same_warm_or_cold() {
    // level 0: x0 = 1; level 1 (damped): x1 + x2 = 3; level 2: x3 = 0. A cold solve reaches
    // level 1 at (1, 0, 0, 0), one warm-started from (1, 5, 5, 5) at (1, 5, 5, 5): with the
    // stage-start anchor the damped level ends at x1 + x2 = 6/(2 + d²) cold and at
    // 10 − 14/(2 + d²) warm; anchored at x_ref = 0 both end at 6/(2 + d²).
    let mut h = Hierarchy::new(4);
    h.push_level(faer::mat![[1.0, 0.0, 0.0, 0.0]].as_ref(), &[1.0], &[1.0], "a").unwrap();
    h.push_level(faer::mat![[0.0, 1.0, 1.0, 0.0]].as_ref(), &[3.0], &[3.0], "b").unwrap();
    h.push_level(faer::mat![[0.0, 0.0, 0.0, 1.0]].as_ref(), &[0.0], &[0.0], "c").unwrap();
    let d: f64 = 0.3;
    h.set_damping(1, d).unwrap();
    let level1 = |x: &[f64]| x[1] + x[2];
    for (anchor, warm_value) in [(DampingAnchor::Start, 10.0 - 14.0 / (2.0 + d * d)), (DampingAnchor::Reference, 6.0 / (2.0 + d * d))] {
        let opts = Options { damping_anchor: anchor, ..Options::default() };
        let cold = ActiveSetSolver::new(&h, Options { warm_start: false, ..opts }).solve(&h).unwrap().x.clone();
        assert!((level1(&cold) - 6.0 / (2.0 + d * d)).abs() < 1e-12, "{anchor:?} cold: {cold:?}");
        let mut s = ActiveSetSolver::new(&h, opts);
        s.set_warm_start(&ActiveSet::default(), Some(&[1.0, 5.0, 5.0, 5.0]));
        let warm = s.solve(&h).unwrap().x.clone();
        assert!((level1(&warm) - warm_value).abs() < 1e-12, "{anchor:?} warm: {warm:?}");
        assert!(warm[3].abs() < 1e-12 && (warm[0] - 1.0).abs() < 1e-12, "{anchor:?} warm: {warm:?}");
    }
}
