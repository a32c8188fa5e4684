//! Level-2 kernels of the solver on column-major blocks (columns at stride `ld`): `Qᵀv`,
//! `Colsᵀ A` for rows picked from a row-major level, `Σ cₗ colₗ` and the rank-one update of the
//! Householder steps. The vector paths block rows so that a register of the result (or of `w`)
//! stays live across all columns; every output entry is still one FMA chain in column order.

use super::vector::{axpy_scalar, dot_on};
use super::{load, sum_pairs, Simd};

/// Row-block width of `gemv_n` / `rank1`: four registers.
const BLOCK: usize = 4;

/// `out[j] = cols[:, j] · v`, `j < k`.
#[inline(always)]
pub(super) fn gemv_t_on<S: Simd>(s: S, cols: &[f64], ld: usize, k: usize, v: &[f64], out: &mut [f64]) {
    for j in 0..k {
        out[j] = dot_on(s, &cols[j * ld..j * ld + v.len()], v);
    }
}

/// The four dots `q · rows[t]` (all of `q`'s length) sharing each load of `q`; each register
/// sum reduced pairwise, then the remainder by scalar FMA.
#[inline(always)]
fn dot4<S: Simd>(s: S, q: &[f64], rows: [&[f64]; 4]) -> [f64; 4] {
    let (qv, qt) = S::as_simd_f64s(q);
    let split = rows.map(|r| S::as_simd_f64s(&r[..q.len()]));
    let zero = s.splat_f64s(0.0);
    let mut acc = [zero; 4];
    for (i, x) in qv.iter().enumerate() {
        for t in 0..4 {
            acc[t] = s.mul_add_f64s(*x, split[t].0[i], acc[t]);
        }
    }
    let mut r = acc.map(sum_pairs::<S>);
    for (i, x) in qt.iter().enumerate() {
        for t in 0..4 {
            r[t] = x.mul_add(split[t].1[i], r[t]);
        }
    }
    r
}

/// `out[c·ldo + j] = cols[:, j] · a[idx[c]·lda ..][..len]`; vector path: four rows of `a` per
/// pass over a column of `cols`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn gemm_tn_on<S: Simd>(s: S, cols: &[f64], ld: usize, k: usize, a: &[f64], lda: usize, idx: &[usize], len: usize, out: &mut [f64], ldo: usize) {
    let row = |c: usize| &a[idx[c] * lda..idx[c] * lda + len];
    let mut c = 0;
    if !S::IS_SCALAR {
        while c + 4 <= idx.len() {
            let rows = [row(c), row(c + 1), row(c + 2), row(c + 3)];
            for j in 0..k {
                let r = dot4(s, &cols[j * ld..j * ld + len], rows);
                for (t, rt) in r.into_iter().enumerate() {
                    out[(c + t) * ldo + j] = rt;
                }
            }
            c += 4;
        }
    }
    for c in c..idx.len() {
        for j in 0..k {
            out[c * ldo + j] = dot_on(s, &cols[j * ld..j * ld + len], row(c));
        }
    }
}

/// `w = Σ_l c[l] cols[:, l]` (columns of length `w.len()`). Scalar path: axpys of the nonzero
/// coefficients; vector path: blocks of four registers, then single registers, then rows, each
/// accumulated over all columns from zero.
#[inline(always)]
pub(super) fn gemv_n_on<S: Simd>(s: S, cols: &[f64], ld: usize, c: &[f64], w: &mut [f64]) {
    let n = w.len();
    if S::IS_SCALAR {
        w.iter_mut().for_each(|t| *t = 0.0);
        for (l, &cl) in c.iter().enumerate() {
            if cl != 0.0 {
                axpy_scalar(cl, &cols[l * ld..l * ld + n], w);
            }
        }
        return;
    }
    let lanes = S::F64_LANES;
    let zero = s.splat_f64s(0.0);
    let mut i = 0;
    while i + BLOCK * lanes <= n {
        let mut acc = [zero; BLOCK];
        for (l, &cl) in c.iter().enumerate() {
            let b = s.splat_f64s(cl);
            let (p, _) = S::as_simd_f64s(&cols[l * ld + i..l * ld + i + BLOCK * lanes]);
            for t in 0..BLOCK {
                acc[t] = s.mul_add_f64s(b, p[t], acc[t]);
            }
        }
        S::as_mut_simd_f64s(&mut w[i..i + BLOCK * lanes]).0.copy_from_slice(&acc);
        i += BLOCK * lanes;
    }
    while i + lanes <= n {
        let mut acc = zero;
        for (l, &cl) in c.iter().enumerate() {
            acc = s.mul_add_f64s(s.splat_f64s(cl), load::<S>(&cols[l * ld + i..]), acc);
        }
        S::as_mut_simd_f64s(&mut w[i..i + lanes]).0[0] = acc;
        i += lanes;
    }
    for (i, wi) in w.iter_mut().enumerate().skip(i) {
        *wi = c.iter().enumerate().fold(0.0, |acc, (l, &cl)| cl.mul_add(cols[l * ld + i], acc));
    }
}

/// `cols[:, l] −= f[l] w` (columns of length `w.len()`). Scalar path: axpys of the nonzero
/// factors; vector path: a block of four registers of `w` kept across all columns, then single
/// registers, then rows, each updated by one FMA with `−f[l]`.
#[inline(always)]
pub(super) fn rank1_on<S: Simd>(s: S, cols: &mut [f64], ld: usize, f: &[f64], w: &[f64]) {
    let n = w.len();
    if S::IS_SCALAR {
        for (l, &fl) in f.iter().enumerate() {
            if fl != 0.0 {
                axpy_scalar(-fl, w, &mut cols[l * ld..l * ld + n]);
            }
        }
        return;
    }
    let lanes = S::F64_LANES;
    let mut i = 0;
    while i + BLOCK * lanes <= n {
        let (wv, _) = S::as_simd_f64s(&w[i..i + BLOCK * lanes]);
        for (l, &fl) in f.iter().enumerate() {
            let b = s.splat_f64s(-fl);
            let (p, _) = S::as_mut_simd_f64s(&mut cols[l * ld + i..l * ld + i + BLOCK * lanes]);
            for t in 0..BLOCK {
                p[t] = s.mul_add_f64s(b, wv[t], p[t]);
            }
        }
        i += BLOCK * lanes;
    }
    while i + lanes <= n {
        let wv = load::<S>(&w[i..]);
        for (l, &fl) in f.iter().enumerate() {
            let p = &mut S::as_mut_simd_f64s(&mut cols[l * ld + i..l * ld + i + lanes]).0[0];
            *p = s.mul_add_f64s(s.splat_f64s(-fl), wv, *p);
        }
        i += lanes;
    }
    for (i, &wi) in w.iter().enumerate().skip(i) {
        for (l, &fl) in f.iter().enumerate() {
            let p = &mut cols[l * ld + i];
            *p = (-fl).mul_add(wi, *p);
        }
    }
}

crate::multiversion!(
    /// `out[j] = cols[:, j] · v`, `j < k`, columns of length `v.len()` at stride `ld`.
    pub(crate) fn gemv_t(cols: &[f64], ld: usize, k: usize, v: &[f64], out: &mut [f64]) = simd gemv_t_on
);
crate::multiversion!(
    /// `out[c·ldo + j] = cols[:, j] · a[idx[c]·lda ..][..len]`, `j < k`, `c < idx.len()`:
    /// `Colsᵀ A` for `len`-long columns (`cols` at stride `ld`, the columns of `A` picked
    /// by `idx` from `a` at stride `lda` — e.g. rows of a row-major level —, `out` at
    /// stride `ldo`).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn gemm_tn(cols: &[f64], ld: usize, k: usize, a: &[f64], lda: usize, idx: &[usize], len: usize, out: &mut [f64], ldo: usize) = simd gemm_tn_on
);
crate::multiversion!(
    /// `w = Σ_l c[l] cols[:, l]` (columns of length `w.len()` at stride `ld`).
    pub(crate) fn gemv_n(cols: &[f64], ld: usize, c: &[f64], w: &mut [f64]) = simd gemv_n_on
);
crate::multiversion!(
    /// `cols[:, l] −= f[l] w` (columns of length `w.len()` at stride `ld`).
    pub(crate) fn rank1(cols: &mut [f64], ld: usize, f: &[f64], w: &[f64]) = simd rank1_on
);

