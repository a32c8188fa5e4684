//! Shared helpers of the integration tests.
#![allow(dead_code)]
use osid_hqp::cascade::{self, CascadeOptions};
use osid_hqp::compare::level_scale;
use osid_hqp::random::{random_hierarchy, RandomSpec};
use osid_hqp::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Tolerance of the lexicographic check (relative to each level's data scale).
pub const LEX_TOL: f64 = 1e-6;
/// Tolerance below which the cascade counts as *not* worse at a level: its one-sided
/// band (`1e-8` relative) only ever worsens held levels; `1e-9` separates that from
/// Clarabel's noise (`1e-10`).
pub const LEX_TOL_CASCADE_WORSE: f64 = 1e-10;
/// Slack-vector agreement tolerance (relative to each level's data scale, ∞-norm).
pub const SLACK_TOL: f64 = 1e-6;
/// x agreement tolerance (relative to 1 + ‖x‖) where x is unique.
pub const X_TOL: f64 = 1e-5;

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|t| t * t).sum::<f64>().sqrt()
}

#[derive(Default, Debug)]
pub struct Stats {
    pub problems: usize,
    pub cascade_inexact: usize,
    pub cascade_failed: usize,
    pub slack_checked: usize,
    pub x_checked: usize,
    pub x_not_unique: usize,
    pub x_cascade_less_accurate: usize,
    pub as_better: usize,
    /// x not compared: the cascade is lexicographically worse (its x is not the optimum)
    pub x_cascade_worse: usize,
    pub max_iters: usize,
}

/// Compares the active-set solver with the cascade on one hierarchy; panics with a
/// description on failure.
pub fn check_against_cascade(h: &Hierarchy, label: &str, st: &mut Stats) {
    check_against_cascade_with(h, label, st, &CascadeOptions::default())
}

/// [`check_against_cascade`] with given cascade options (the long tests use
/// [`CascadeOptions::robust`]).
pub fn check_against_cascade_with(h: &Hierarchy, label: &str, st: &mut Stats, opts: &CascadeOptions) {
    let mut solver = ActiveSetSolver::new(h, Options::default());
    let a = solver.solve(h).unwrap().clone();
    st.problems += 1;
    st.max_iters = st.max_iters.max(a.iterations);
    assert_eq!(a.status, Status::Optimal, "{label}: status {:?} after {} iterations", a.status, a.iterations);
    let c = match cascade::solve(h, opts) {
        Ok(c) => c,
        Err(e) => {
            st.cascade_failed += 1;
            eprintln!("{label}: cascade failed ({e}); only self-consistency checked");
            return;
        }
    };
    if c.status != Status::Optimal {
        // the cascade needed a wider band: it is no longer a valid lexicographic oracle
        // below the first relaxed level; only record it
        st.cascade_inexact += 1;
        return;
    }
    let ord = osid_hqp::compare::lexicographic_compare_asym(h, &a.x, &c.x, LEX_TOL, LEX_TOL_CASCADE_WORSE);
    assert!(ord.a_not_worse(), "{label}: cascade lexicographically better: {ord:?}\nAS norms {:?}\ncascade norms {:?}", a.slack_norms, c.slack_norms);
    if matches!(ord, LexOrdering::ABetter { .. }) {
        st.as_better += 1;
    }
    if c.status != Status::Optimal {
        st.cascade_inexact += 1;
        return;
    }
    // slack vectors agree (when the cascade is `Solved`)
    // the cascade "reaches the precision" when it is lexicographically equivalent to the
    // active-set solution at the symmetric tolerance LEX_TOL
    if matches!(lexicographic_compare(h, &a.x, &c.x, LEX_TOL), LexOrdering::Equivalent) {
        st.slack_checked += 1;
        let xn = norm(&a.x).max(norm(&c.x));
        // data norm of the whole hierarchy (max level scale)
        let s = (0..h.num_levels()).map(|k| level_scale(h, k, xn)).fold(0.0, f64::max);
        // where the cascade is worse than the active set at level j (beyond its noise,
        // though within LEX_TOL) it did not reach that level's optimum: the slack vector
        // of j (only its norm is pinned, to within the gap) and every lower level (which
        // had more room) are not comparable; levels above j are.
        let kend = match ord {
            LexOrdering::ABetter { level: Some(j) } => j,
            LexOrdering::ABetter { level: None } => 0,
            _ => h.num_levels(),
        };
        for k in 0..kend {
            for i in 0..h.level(k).rows() {
                let d = (a.slacks[k][i] - c.slacks[k][i]).abs();
                assert!(d <= SLACK_TOL * s, "{label}: level {k} row {i} slack {} vs cascade {} (scale {s})", a.slacks[k][i], c.slacks[k][i]);
            }
        }
        let d = norm(&a.x.iter().zip(&c.x).map(|(p, q)| p - q).collect::<Vec<_>>());
        if d > X_TOL * (1.0 + xn) && matches!(ord, LexOrdering::ABetter { .. }) {
            // the cascade is worse than the active set at some level (beyond its noise,
            // LEX_TOL_CASCADE_WORSE) though within LEX_TOL: it did not reach that
            // level's optimum, so its x is not the hierarchy's solution and the lower
            // levels had more room; only the slacks (checked above) are comparable.
            st.x_cascade_worse += 1;
            return;
        }
        if d > X_TOL * (1.0 + xn) {
            // x counts as unique only if the cascade's x does not move when its band is
            // widened tenfold (otherwise the solution set is numerically flat and the
            // band selects the point).
            let o = CascadeOptions { band_rel: 10.0 * opts.band_rel, retries: 0, ..*opts };
            if let Ok(c2) = cascade::solve(h, &o) {
                let d2 = norm(&c2.x.iter().zip(&c.x).map(|(p, q)| p - q).collect::<Vec<_>>());
                if d2 > 0.05 * d {
                    st.x_not_unique += 1;
                    return;
                }
            }
            // the cascade's final stage is the less accurate one if the active-set x has
            // equivalent slacks and a lower regularization objective
            let f = |x: &[f64]| -> f64 {
                let r = h.regularization();
                (0..h.n()).map(|j| r.weights.as_ref().map_or(1.0, |w| w[j]) * (x[j] - r.x_ref.as_ref().map_or(0.0, |v| v[j])).powi(2)).sum()
            };
            if f(&a.x) <= f(&c.x) * (1.0 + 1e-12) {
                st.x_cascade_less_accurate += 1;
                return;
            }
            // The cascade can also reach a lower objective by violating rows it holds
            // (Clarabel's accuracy on ill-conditioned held levels: e.g. nearly parallel
            // equality rows with multipliers ~1e3 held to ~1e-7 instead of the band).
            // The active-set x is then accepted if it carries an exact optimality
            // certificate for the final stage: KKT residual of the reported multipliers
            // at rounding level and correct signs on the active inequalities (the slacks
            // were already checked equal above).
            if final_stage_certificate(h, &a) {
                st.x_cascade_less_accurate += 1;
                return;
            }
            panic!("{label}: x differs by {d} (‖x‖ = {xn})");
        }
        st.x_checked += 1;
    }
}

pub fn random_case(seed: u64, n: (usize, usize), p: (usize, usize)) -> Hierarchy {
    let mut r = rng(seed);
    let spec = RandomSpec::random(&mut r, n, p);
    random_hierarchy(&mut r, &spec)
}

/// Checks the final-stage KKT conditions of an active-set solution from its reported
/// multipliers: `W(x − x_ref) = Σ μ_i a_i + μ_b` to 1e-9 relative, every row with a
/// nonzero multiplier at a bound (or frozen at a nonzero slack), inequality multipliers
/// with the sign of their active side.
pub fn final_stage_certificate(h: &Hierarchy, a: &Solution) -> bool {
    let n = h.n();
    let r = h.regularization();
    let mut res: Vec<f64> = (0..n).map(|j| r.weights.as_ref().map_or(1.0, |w| w[j]) * (a.x[j] - r.x_ref.as_ref().map_or(0.0, |v| v[j]))).collect();
    let mut scale = norm(&res);
    let xn = norm(&a.x);
    let side_ok = |mu: f64, v: f64, lo: f64, hi: f64, an: f64, mscale: f64| -> bool {
        let tmu = 1e-9 * mscale;
        if mu.abs() <= tmu || lo == hi {
            return true;
        }
        let t = 1e-9 * (lo.abs().max(hi.abs()).min(1e300) + an * xn);
        let at_lo = lo.is_finite() && (v - lo).abs() <= t;
        let at_hi = hi.is_finite() && (v - hi).abs() <= t;
        let outside = (lo.is_finite() && v < lo - t) || (hi.is_finite() && v > hi + t);
        // frozen at a nonzero slack: any sign on the violated side
        outside || (at_lo && mu > -tmu) || (at_hi && mu < tmu)
    };
    let mut signs = true;
    let mscale = scale.max(1e-300);
    for k in 0..h.num_levels() {
        let l = h.level(k);
        for i in 0..l.rows() {
            let row: Vec<f64> = (0..n).map(|j| l.a(n)[(i, j)]).collect();
            let mu = a.multipliers[k][i];
            let an = norm(&row);
            scale += mu.abs() * an;
            for j in 0..n {
                res[j] -= mu * row[j];
            }
            let v: f64 = row.iter().zip(&a.x).map(|(p, q)| p * q).sum();
            signs &= side_ok(mu, v, l.lo()[i], l.hi()[i], an, mscale);
        }
    }
    if let Some((lo, hi)) = h.bounds() {
        for j in 0..n {
            let mu = a.bound_multipliers[j];
            scale += mu.abs();
            res[j] -= mu;
            signs &= side_ok(mu, a.x[j], lo[j], hi[j], 1.0, mscale);
        }
    }
    signs && norm(&res) <= 1e-9 * (1.0 + scale)
}
