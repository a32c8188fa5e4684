//! Small dense kernels (dot, axpy and the loops built on them) with an AVX2+FMA path
//! chosen at run time (the workspace builds for baseline x86-64, so the compiler alone
//! emits SSE2 only). Results differ from the scalar path only by rounding.

#[cfg(target_arch = "x86_64")]
#[inline]
fn has_fma() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    static F: AtomicU8 = AtomicU8::new(0);
    match F.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let ok = std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
            F.store(if ok { 1 } else { 2 }, Ordering::Relaxed);
            ok
        }
    }
}

#[inline(always)]
fn dot_scalar(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let (mut s0, mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0, 0.0);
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

#[inline(always)]
fn axpy_scalar(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use std::arch::x86_64::*;

    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn dot(a: &[f64], b: &[f64]) -> f64 {
        let n = a.len().min(b.len());
        let (pa, pb) = (a.as_ptr(), b.as_ptr());
        let mut acc0 = _mm256_setzero_pd();
        let mut acc1 = _mm256_setzero_pd();
        let mut i = 0;
        unsafe {
            while i + 8 <= n {
                acc0 = _mm256_fmadd_pd(_mm256_loadu_pd(pa.add(i)), _mm256_loadu_pd(pb.add(i)), acc0);
                acc1 = _mm256_fmadd_pd(_mm256_loadu_pd(pa.add(i + 4)), _mm256_loadu_pd(pb.add(i + 4)), acc1);
                i += 8;
            }
            if i + 4 <= n {
                acc0 = _mm256_fmadd_pd(_mm256_loadu_pd(pa.add(i)), _mm256_loadu_pd(pb.add(i)), acc0);
                i += 4;
            }
            let acc = _mm256_add_pd(acc0, acc1);
            let lo = _mm256_castpd256_pd128(acc);
            let hi = _mm256_extractf128_pd(acc, 1);
            let s2 = _mm_add_pd(lo, hi);
            let mut s = _mm_cvtsd_f64(_mm_add_sd(s2, _mm_unpackhi_pd(s2, s2)));
            while i < n {
                s = (*pa.add(i)).mul_add(*pb.add(i), s);
                i += 1;
            }
            s
        }
    }

    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
        let n = x.len().min(y.len());
        let (px, py) = (x.as_ptr(), y.as_mut_ptr());
        let va = _mm256_set1_pd(alpha);
        let mut i = 0;
        unsafe {
            while i + 8 <= n {
                let y0 = _mm256_fmadd_pd(va, _mm256_loadu_pd(px.add(i)), _mm256_loadu_pd(py.add(i)));
                let y1 = _mm256_fmadd_pd(va, _mm256_loadu_pd(px.add(i + 4)), _mm256_loadu_pd(py.add(i + 4)));
                _mm256_storeu_pd(py.add(i), y0);
                _mm256_storeu_pd(py.add(i + 4), y1);
                i += 8;
            }
            if i + 4 <= n {
                let y0 = _mm256_fmadd_pd(va, _mm256_loadu_pd(px.add(i)), _mm256_loadu_pd(py.add(i)));
                _mm256_storeu_pd(py.add(i), y0);
                i += 4;
            }
            while i < n {
                *py.add(i) = alpha.mul_add(*px.add(i), *py.add(i));
                i += 1;
            }
        }
    }

    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn rot(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
        let n = x.len().min(y.len());
        let (px, py) = (x.as_mut_ptr(), y.as_mut_ptr());
        let vc = _mm256_set1_pd(c);
        let vs = _mm256_set1_pd(s);
        let mut i = 0;
        unsafe {
            while i + 4 <= n {
                let a = _mm256_loadu_pd(px.add(i));
                let b = _mm256_loadu_pd(py.add(i));
                _mm256_storeu_pd(px.add(i), _mm256_fmadd_pd(vc, a, _mm256_mul_pd(vs, b)));
                _mm256_storeu_pd(py.add(i), _mm256_fmsub_pd(vc, b, _mm256_mul_pd(vs, a)));
                i += 4;
            }
            while i < n {
                let (a, b) = (*px.add(i), *py.add(i));
                *px.add(i) = c * a + s * b;
                *py.add(i) = -s * a + c * b;
                i += 1;
            }
        }
    }

    /// `out[j] = dot(cols[j], v)` for the `k` columns (leading dimension `ld`).
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn gemv_t(cols: &[f64], ld: usize, k: usize, v: &[f64], out: &mut [f64]) {
        for j in 0..k {
            out[j] = unsafe { dot(&cols[j * ld..j * ld + v.len()], v) };
        }
    }

    /// `w = Σ_l c[l] · cols[l]` (`w` of length `ld`). Rows in blocks of 16 held in four
    /// accumulators across all columns (one broadcast per column and block; `w` is
    /// written once instead of once per column).
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn gemv_n(cols: &[f64], ld: usize, c: &[f64], w: &mut [f64]) {
        let n = w.len();
        let k = c.len();
        assert!(k == 0 || cols.len() >= (k - 1) * ld + n);
        let pc = cols.as_ptr();
        let pw = w.as_mut_ptr();
        let mut i = 0;
        unsafe {
            while i + 16 <= n {
                let mut a0 = _mm256_setzero_pd();
                let mut a1 = _mm256_setzero_pd();
                let mut a2 = _mm256_setzero_pd();
                let mut a3 = _mm256_setzero_pd();
                for l in 0..k {
                    let b = _mm256_set1_pd(*c.get_unchecked(l));
                    let p = pc.add(l * ld + i);
                    a0 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p), a0);
                    a1 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p.add(4)), a1);
                    a2 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p.add(8)), a2);
                    a3 = _mm256_fmadd_pd(b, _mm256_loadu_pd(p.add(12)), a3);
                }
                _mm256_storeu_pd(pw.add(i), a0);
                _mm256_storeu_pd(pw.add(i + 4), a1);
                _mm256_storeu_pd(pw.add(i + 8), a2);
                _mm256_storeu_pd(pw.add(i + 12), a3);
                i += 16;
            }
            while i + 4 <= n {
                let mut a0 = _mm256_setzero_pd();
                for l in 0..k {
                    let b = _mm256_set1_pd(*c.get_unchecked(l));
                    a0 = _mm256_fmadd_pd(b, _mm256_loadu_pd(pc.add(l * ld + i)), a0);
                }
                _mm256_storeu_pd(pw.add(i), a0);
                i += 4;
            }
            while i < n {
                let mut s = 0.0f64;
                for l in 0..k {
                    s = (*c.get_unchecked(l)).mul_add(*pc.add(l * ld + i), s);
                }
                *pw.add(i) = s;
                i += 1;
            }
        }
    }

    /// `out[c·ldo + j] = cols[:, j] · a[idx[c]·lda ..][..len]` for `j < k`,
    /// `c < idx.len()`: four right-hand sides per pass over a column of `cols` (one
    /// load of it feeds four FMAs).
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn gemm_tn(cols: &[f64], ld: usize, k: usize, a: &[f64], lda: usize, idx: &[usize], len: usize, out: &mut [f64], ldo: usize) {
        let m = idx.len();
        assert!(k == 0 || cols.len() >= (k - 1) * ld + len);
        assert!(idx.iter().all(|&i| a.len() >= i * lda + len));
        assert!(m == 0 || k == 0 || out.len() >= (m - 1) * ldo + k);
        let pq = cols.as_ptr();
        let pa = a.as_ptr();
        let po = out.as_mut_ptr();
        let mut c = 0;
        unsafe {
            while c + 4 <= m {
                let (p0, p1, p2, p3) = (pa.add(idx[c] * lda), pa.add(idx[c + 1] * lda), pa.add(idx[c + 2] * lda), pa.add(idx[c + 3] * lda));
                for j in 0..k {
                    let q = pq.add(j * ld);
                    let mut s0 = _mm256_setzero_pd();
                    let mut s1 = _mm256_setzero_pd();
                    let mut s2 = _mm256_setzero_pd();
                    let mut s3 = _mm256_setzero_pd();
                    let mut i = 0;
                    while i + 4 <= len {
                        let qv = _mm256_loadu_pd(q.add(i));
                        s0 = _mm256_fmadd_pd(qv, _mm256_loadu_pd(p0.add(i)), s0);
                        s1 = _mm256_fmadd_pd(qv, _mm256_loadu_pd(p1.add(i)), s1);
                        s2 = _mm256_fmadd_pd(qv, _mm256_loadu_pd(p2.add(i)), s2);
                        s3 = _mm256_fmadd_pd(qv, _mm256_loadu_pd(p3.add(i)), s3);
                        i += 4;
                    }
                    // [Σs0, Σs1, Σs2, Σs3]
                    let t0 = _mm256_hadd_pd(s0, s1);
                    let t1 = _mm256_hadd_pd(s2, s3);
                    let lo = _mm256_permute2f128_pd(t0, t1, 0x20);
                    let hi = _mm256_permute2f128_pd(t0, t1, 0x31);
                    let mut r = [0.0f64; 4];
                    _mm256_storeu_pd(r.as_mut_ptr(), _mm256_add_pd(lo, hi));
                    while i < len {
                        let qi = *q.add(i);
                        r[0] = qi.mul_add(*p0.add(i), r[0]);
                        r[1] = qi.mul_add(*p1.add(i), r[1]);
                        r[2] = qi.mul_add(*p2.add(i), r[2]);
                        r[3] = qi.mul_add(*p3.add(i), r[3]);
                        i += 1;
                    }
                    *po.add(c * ldo + j) = r[0];
                    *po.add((c + 1) * ldo + j) = r[1];
                    *po.add((c + 2) * ldo + j) = r[2];
                    *po.add((c + 3) * ldo + j) = r[3];
                }
                c += 4;
            }
            while c < m {
                for j in 0..k {
                    *po.add(c * ldo + j) = dot(std::slice::from_raw_parts(pq.add(j * ld), len), std::slice::from_raw_parts(pa.add(idx[c] * lda), len));
                }
                c += 1;
            }
        }
    }

    /// `cols[:, l] −= f[l] · w` for each column `l`. Rows in blocks of 16: that part
    /// of `w` stays in four registers across all columns.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn rank1(cols: &mut [f64], ld: usize, f: &[f64], w: &[f64]) {
        let n = w.len();
        let k = f.len();
        assert!(k == 0 || cols.len() >= (k - 1) * ld + n);
        let pc = cols.as_mut_ptr();
        let pw = w.as_ptr();
        let mut i = 0;
        unsafe {
            while i + 16 <= n {
                let w0 = _mm256_loadu_pd(pw.add(i));
                let w1 = _mm256_loadu_pd(pw.add(i + 4));
                let w2 = _mm256_loadu_pd(pw.add(i + 8));
                let w3 = _mm256_loadu_pd(pw.add(i + 12));
                for l in 0..k {
                    let b = _mm256_set1_pd(-*f.get_unchecked(l));
                    let p = pc.add(l * ld + i);
                    _mm256_storeu_pd(p, _mm256_fmadd_pd(b, w0, _mm256_loadu_pd(p)));
                    _mm256_storeu_pd(p.add(4), _mm256_fmadd_pd(b, w1, _mm256_loadu_pd(p.add(4))));
                    _mm256_storeu_pd(p.add(8), _mm256_fmadd_pd(b, w2, _mm256_loadu_pd(p.add(8))));
                    _mm256_storeu_pd(p.add(12), _mm256_fmadd_pd(b, w3, _mm256_loadu_pd(p.add(12))));
                }
                i += 16;
            }
            while i + 4 <= n {
                let w0 = _mm256_loadu_pd(pw.add(i));
                for l in 0..k {
                    let b = _mm256_set1_pd(-*f.get_unchecked(l));
                    let p = pc.add(l * ld + i);
                    _mm256_storeu_pd(p, _mm256_fmadd_pd(b, w0, _mm256_loadu_pd(p)));
                }
                i += 4;
            }
            while i < n {
                let wi = *pw.add(i);
                for l in 0..k {
                    let p = pc.add(l * ld + i);
                    *p = (-*f.get_unchecked(l)).mul_add(wi, *p);
                }
                i += 1;
            }
        }
    }
}

/// Plane rotation `(x, y) ← (c x + s y, −s x + c y)`.
#[inline]
pub(crate) fn rot(c: f64, s: f64, x: &mut [f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_fma() {
        return unsafe { avx::rot(c, s, x, y) };
    }
    for (u, v) in x.iter_mut().zip(y.iter_mut()) {
        let (a, b) = (*u, *v);
        *u = c * a + s * b;
        *v = -s * a + c * b;
    }
}

/// `a · b`.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if has_fma() {
        return unsafe { avx::dot(a, b) };
    }
    dot_scalar(a, b)
}

/// `y += alpha x`.
#[inline]
pub(crate) fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_fma() {
        return unsafe { avx::axpy(alpha, x, y) };
    }
    axpy_scalar(alpha, x, y)
}

/// `out[j] = cols[:, j] · v`, `j < k`, columns of length `v.len()` at stride `ld`.
#[inline]
pub(crate) fn gemv_t(cols: &[f64], ld: usize, k: usize, v: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_fma() {
        return unsafe { avx::gemv_t(cols, ld, k, v, out) };
    }
    for j in 0..k {
        out[j] = dot_scalar(&cols[j * ld..j * ld + v.len()], v);
    }
}

/// `out[c·ldo + j] = cols[:, j] · a[idx[c]·lda ..][..len]`, `j < k`, `c < idx.len()`:
/// `Colsᵀ A` for `len`-long columns (`cols` at stride `ld`, the columns of `A` picked
/// by `idx` from `a` at stride `lda` — e.g. rows of a row-major level —, `out` at
/// stride `ldo`).
#[inline]
pub(crate) fn gemm_tn(cols: &[f64], ld: usize, k: usize, a: &[f64], lda: usize, idx: &[usize], len: usize, out: &mut [f64], ldo: usize) {
    #[cfg(target_arch = "x86_64")]
    if has_fma() {
        return unsafe { avx::gemm_tn(cols, ld, k, a, lda, idx, len, out, ldo) };
    }
    for (c, &ic) in idx.iter().enumerate() {
        for j in 0..k {
            out[c * ldo + j] = dot_scalar(&cols[j * ld..j * ld + len], &a[ic * lda..ic * lda + len]);
        }
    }
}

/// `w = Σ_l c[l] cols[:, l]` (columns of length `ld = w.len()`).
#[inline]
pub(crate) fn gemv_n(cols: &[f64], ld: usize, c: &[f64], w: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_fma() {
        return unsafe { avx::gemv_n(cols, ld, c, w) };
    }
    w.iter_mut().for_each(|t| *t = 0.0);
    for (l, &cl) in c.iter().enumerate() {
        if cl != 0.0 {
            axpy_scalar(cl, &cols[l * ld..(l + 1) * ld], w);
        }
    }
}

/// `cols[:, l] −= f[l] w` (columns of length `ld = w.len()`).
#[inline]
pub(crate) fn rank1(cols: &mut [f64], ld: usize, f: &[f64], w: &[f64]) {
    #[cfg(target_arch = "x86_64")]
    if has_fma() {
        return unsafe { avx::rank1(cols, ld, f, w) };
    }
    for (l, &fl) in f.iter().enumerate() {
        if fl != 0.0 {
            axpy_scalar(-fl, w, &mut cols[l * ld..(l + 1) * ld]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn kernels_match_scalar() {
        for n in 0..40 {
            let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
            assert!((dot(&a, &b) - dot_scalar(&a, &b)).abs() < 1e-12);
            let mut y = b.clone();
            axpy(0.3, &a, &mut y);
            for i in 0..n {
                assert!((y[i] - (b[i] + 0.3 * a[i])).abs() < 1e-14);
            }
        }
        // blocked products against plain loops
        for n in [1usize, 3, 4, 5, 15, 16, 17, 33, 40] {
            for k in [0usize, 1, 2, 7] {
                let ld = n + 2;
                let cols: Vec<f64> = (0..ld * k.max(1)).map(|i| (i as f64 * 0.29).sin()).collect();
                let c: Vec<f64> = (0..k).map(|i| (i as f64 * 0.7).cos()).collect();
                let mut w = vec![9.0; n];
                gemv_n(&cols, ld, &c, &mut w);
                for i in 0..n {
                    let e: f64 = (0..k).map(|l| c[l] * cols[l * ld + i]).sum();
                    assert!((w[i] - e).abs() < 1e-13, "gemv_n n {n} k {k}");
                }
                let mut c2 = cols.clone();
                rank1(&mut c2, ld, &c, &w);
                for l in 0..k {
                    for i in 0..ld {
                        let e = if i < n { cols[l * ld + i] - c[l] * w[i] } else { cols[l * ld + i] };
                        assert!((c2[l * ld + i] - e).abs() < 1e-13, "rank1 n {n} k {k}");
                    }
                }
                for m in [0usize, 1, 3, 4, 5, 9] {
                    let lda = n + 1;
                    let a: Vec<f64> = (0..lda * m.max(1)).map(|i| (i as f64 * 0.13).cos()).collect();
                    let ldo = k + 3;
                    let mut out = vec![7.0; ldo * m.max(1)];
                    // columns of `a` picked in reverse order
                    let idx: Vec<usize> = (0..m).rev().collect();
                    gemm_tn(&cols, ld, k, &a, lda, &idx, n, &mut out, ldo);
                    for cc in 0..m {
                        for j in 0..k {
                            let e: f64 = (0..n).map(|i| cols[j * ld + i] * a[idx[cc] * lda + i]).sum();
                            assert!((out[cc * ldo + j] - e).abs() < 1e-13, "gemm_tn n {n} k {k} m {m}");
                        }
                    }
                }
            }
        }
    }
}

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
