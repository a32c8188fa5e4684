//! Level-1 kernels of the solver: `a · b`, `y += αx`, plane rotations, the norm and the support.
//! Each `*_on` is the kernel for one path: the scalar one (`S::IS_SCALAR`, no FMA) or the
//! vector one (registers of `S::F64_LANES`, fused multiply-adds, scalar FMA on the remainder).

use super::{sum_halves, Simd};

/// `a · b` on the scalar path: four partial sums, the remainder into the first,
/// `(s₀ + s₁) + (s₂ + s₃)` (the reference dot of [`compare`](crate::compare)).
pub(super) use crate::compare::dot as dot_scalar;

/// `a · b` over the common length. Vector path: two register accumulators over pairs of
/// registers (a last single register into the first), their sum folded by halves, then the
/// remainder by scalar FMA.
#[inline(always)]
pub(super) fn dot_on<S: Simd>(s: S, a: &[f64], b: &[f64]) -> f64 {
    if S::IS_SCALAR {
        return dot_scalar(a, b);
    }
    let n = a.len().min(b.len());
    let (av, at) = S::as_simd_f64s(&a[..n]);
    let (bv, bt) = S::as_simd_f64s(&b[..n]);
    let zero = s.splat_f64s(0.0);
    let (mut acc0, mut acc1) = (zero, zero);
    for (x, y) in av.chunks_exact(2).zip(bv.chunks_exact(2)) {
        acc0 = s.mul_add_f64s(x[0], y[0], acc0);
        acc1 = s.mul_add_f64s(x[1], y[1], acc1);
    }
    if av.len() % 2 == 1 {
        let last = av.len() - 1;
        acc0 = s.mul_add_f64s(av[last], bv[last], acc0);
    }
    let mut sum = sum_halves::<S>(s.add_f64s(acc0, acc1));
    for (x, y) in at.iter().zip(bt) {
        sum = x.mul_add(*y, sum);
    }
    sum
}

/// `y += α x` over the common length (vector path: one FMA per lane).
#[inline(always)]
pub(super) fn axpy_on<S: Simd>(s: S, alpha: f64, x: &[f64], y: &mut [f64]) {
    if S::IS_SCALAR {
        return axpy_scalar(alpha, x, y);
    }
    let n = x.len().min(y.len());
    let va = s.splat_f64s(alpha);
    let (xv, xt) = S::as_simd_f64s(&x[..n]);
    let (yv, yt) = S::as_mut_simd_f64s(&mut y[..n]);
    for (yi, xi) in yv.iter_mut().zip(xv) {
        *yi = s.mul_add_f64s(va, *xi, *yi);
    }
    for (yi, xi) in yt.iter_mut().zip(xt) {
        *yi = alpha.mul_add(*xi, *yi);
    }
}

/// `y += α x` on the scalar path.
#[inline(always)]
pub(super) fn axpy_scalar(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// Plane rotation `(x, y) ← (c x + s y, −s x + c y)`. Vector path: `c x + (s y)` and
/// `c y − (s x)` each with one FMA; the remainder and the scalar path unfused.
#[inline(always)]
pub(super) fn rot_on<S: Simd>(simd: S, c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
    let n = x.len().min(y.len());
    let (x, y) = (&mut x[..n], &mut y[..n]);
    let (xt, yt) = if S::IS_SCALAR {
        (x, y)
    } else {
        let (vc, vs) = (simd.splat_f64s(c), simd.splat_f64s(s));
        let (xv, xt) = S::as_mut_simd_f64s(x);
        let (yv, yt) = S::as_mut_simd_f64s(y);
        for (u, v) in xv.iter_mut().zip(yv.iter_mut()) {
            let (a, b) = (*u, *v);
            *u = simd.mul_add_f64s(vc, a, simd.mul_f64s(vs, b));
            *v = simd.mul_add_f64s(vc, b, simd.neg_f64s(simd.mul_f64s(vs, a)));
        }
        (xt, yt)
    };
    for (u, v) in xt.iter_mut().zip(yt.iter_mut()) {
        let (a, b) = (*u, *v);
        *u = c * a + s * b;
        *v = -s * a + c * b;
    }
}

crate::multiversion!(
    /// `a · b`.
    pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 = simd dot_on
);
crate::multiversion!(
    /// `y += alpha x`.
    pub(crate) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) = simd axpy_on
);
crate::multiversion!(
    /// Plane rotation `(x, y) ← (c x + s y, −s x + c y)`.
    pub(crate) fn rot(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) = simd rot_on
);

/// Euclidean norm: `sqrt(a·a)` with the fast kernel, falling back to the scaled
/// two-pass norm when the sum of squares could have over- or underflowed.
#[inline]
pub(crate) fn norm(a: &[f64]) -> f64 {
    let s = dot(a, a);
    if s.is_finite() && s > 1e-280 {
        s.sqrt()
    } else if s == 0.0 && a.iter().all(|v| *v == 0.0) {
        0.0
    } else {
        crate::compare::norm(a)
    }
}

/// Support of `a`: one past its last nonzero entry (0 for a zero vector).
#[inline]
pub(crate) fn support(a: &[f64]) -> usize {
    a.iter().rposition(|&v| v != 0.0).map_or(0, |i| i + 1)
}

