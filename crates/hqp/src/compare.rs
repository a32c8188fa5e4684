//! Lexicographic comparison of two candidate solutions on the slack each implies,
//! `w = clip(A x, lo, hi) − A x`, level by level (the lexicographic order (3.36)).
use crate::hierarchy::Hierarchy;

/// Result of [`lexicographic_compare`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LexOrdering {
    /// `x_a` is strictly better: at the first differing level its slack norm is smaller.
    ABetter {
        /// First level (0-based; `None` = the hard bounds) where the two differ.
        level: Option<usize>,
    },
    /// `x_b` is strictly better.
    BBetter {
        /// First differing level (`None` = the hard bounds).
        level: Option<usize>,
    },
    /// Every level's slack norm agrees within the tolerance.
    Equivalent,
}

impl LexOrdering {
    /// `true` unless `x_b` is strictly better (i.e. `x_a` is not the worse one).
    pub fn a_not_worse(&self) -> bool {
        !matches!(self, LexOrdering::BBetter { .. })
    }
}

/// Implied slack of one row: `clip(v, lo, hi) − v`.
#[inline]
pub fn row_slack(v: f64, lo: f64, hi: f64) -> f64 {
    if v < lo {
        lo - v
    } else if v > hi {
        hi - v
    } else {
        0.0
    }
}

/// Writes the implied slack `w_k = clip(A_k x, lo_k, hi_k) − A_k x` of level `k` into `out`.
pub fn level_slack(h: &Hierarchy, k: usize, x: &[f64], out: &mut [f64]) {
    let l = &h.levels[k];
    for i in 0..l.m {
        let v = dot(l.row(i), x);
        out[i] = row_slack(v, l.lo[i], l.hi[i]);
    }
}

/// Implied slack vectors of all levels (allocates).
pub fn slacks(h: &Hierarchy, x: &[f64]) -> Vec<Vec<f64>> {
    (0..h.levels.len())
        .map(|k| {
            let mut w = vec![0.0; h.levels[k].m];
            level_slack(h, k, x, &mut w);
            w
        })
        .collect()
}

/// Norm of the violation of the hard bounds by `x`.
pub fn bound_violation(h: &Hierarchy, x: &[f64]) -> f64 {
    match &h.bounds {
        None => 0.0,
        Some((lo, hi)) => x.iter().zip(lo.iter().zip(hi)).map(|(&v, (&l, &u))| row_slack(v, l, u).powi(2)).sum::<f64>().sqrt(),
    }
}

/// Data scale of level `k` used by tolerances: `max_i ‖a_i‖·max(1,‖x‖) + |finite bounds of i|`.
pub fn level_scale(h: &Hierarchy, k: usize, xnorm: f64) -> f64 {
    let l = &h.levels[k];
    let mut s: f64 = 0.0;
    for i in 0..l.m {
        let an = norm(l.row(i));
        let mut b: f64 = 0.0;
        if l.lo[i].is_finite() {
            b = b.max(l.lo[i].abs());
        }
        if l.hi[i].is_finite() {
            b = b.max(l.hi[i].abs());
        }
        s = s.max(an * xnorm.max(1.0) + b);
    }
    s
}

/// Compares `x_a` and `x_b` lexicographically on their implied slacks.
///
/// Level by level (hard bounds first, then level 0, 1, …), the slack norms
/// `‖w_k(x_a)‖` and `‖w_k(x_b)‖` are compared; they differ when
/// `|‖w_k(x_a)‖ − ‖w_k(x_b)‖| > tol · s_k` with `s_k` = [`level_scale`] (relative
/// tolerance; `s_k = 1` for the bounds). The first differing level decides.
pub fn lexicographic_compare(h: &Hierarchy, x_a: &[f64], x_b: &[f64], tol: f64) -> LexOrdering {
    lexicographic_compare_asym(h, x_a, x_b, tol, tol)
}

/// Asymmetric variant of [`lexicographic_compare`]: at each level, `x_a` counts as
/// worse when its slack norm exceeds `x_b`'s by more than `tol_a_worse · s_k`, and as
/// better when `x_b`'s exceeds it by more than `tol_b_worse · s_k`. Use a small
/// `tol_b_worse` when `x_b` comes from a method known to err on the worse side only
/// (the Clarabel cascade, `cascade` with feature `oracle`, with its one-sided band), so that a tiny relaxation of a
/// higher level by `x_b` is not overlooked while it buys a larger gain lower down.
pub fn lexicographic_compare_asym(h: &Hierarchy, x_a: &[f64], x_b: &[f64], tol_a_worse: f64, tol_b_worse: f64) -> LexOrdering {
    let tol = tol_a_worse;
    let xn = norm(x_a).max(norm(x_b));
    if h.bounds.is_some() {
        let (va, vb) = (bound_violation(h, x_a), bound_violation(h, x_b));
        if va > vb + tol * (1.0 + xn) {
            return LexOrdering::BBetter { level: None };
        }
        if vb > va + tol_b_worse * (1.0 + xn) {
            return LexOrdering::ABetter { level: None };
        }
    }
    for k in 0..h.levels.len() {
        let l = &h.levels[k];
        let (mut na, mut nb) = (0.0f64, 0.0f64);
        for i in 0..l.m {
            let r = l.row(i);
            na += row_slack(dot(r, x_a), l.lo[i], l.hi[i]).powi(2);
            nb += row_slack(dot(r, x_b), l.lo[i], l.hi[i]).powi(2);
        }
        let (na, nb) = (na.sqrt(), nb.sqrt());
        let s = level_scale(h, k, xn);
        if na > nb + tol * s {
            return LexOrdering::BBetter { level: Some(k) };
        }
        if nb > na + tol_b_worse * s {
            return LexOrdering::ABetter { level: Some(k) };
        }
    }
    LexOrdering::Equivalent
}

#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s0 = 0.0;
    let mut s1 = 0.0;
    let mut s2 = 0.0;
    let mut s3 = 0.0;
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut ca = a.chunks_exact(4);
    let mut cb = b.chunks_exact(4);
    for (x, y) in (&mut ca).zip(&mut cb) {
        s0 += x[0] * y[0];
        s1 += x[1] * y[1];
        s2 += x[2] * y[2];
        s3 += x[3] * y[3];
    }
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        s0 += x * y;
    }
    (s0 + s1) + (s2 + s3)
}

#[inline]
pub(crate) fn norm(a: &[f64]) -> f64 {
    // scaled to avoid overflow/underflow for huge/tiny data
    let mx = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if mx == 0.0 || !mx.is_finite() {
        return mx;
    }
    let inv = 1.0 / mx;
    let mut s = 0.0;
    for v in a {
        let t = v * inv;
        s += t * t;
    }
    mx * s.sqrt()
}
