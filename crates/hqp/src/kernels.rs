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

    /// `w = Σ_l c[l] · cols[l]` (`w` of length `ld`).
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn gemv_n(cols: &[f64], ld: usize, c: &[f64], w: &mut [f64]) {
        w.iter_mut().for_each(|t| *t = 0.0);
        for (l, &cl) in c.iter().enumerate() {
            if cl != 0.0 {
                unsafe { axpy(cl, &cols[l * ld..(l + 1) * ld], w) };
            }
        }
    }

    /// `cols[:, l] −= f[l] · w` for each column `l`.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn rank1(cols: &mut [f64], ld: usize, f: &[f64], w: &[f64]) {
        for (l, &fl) in f.iter().enumerate() {
            if fl != 0.0 {
                unsafe { axpy(-fl, w, &mut cols[l * ld..(l + 1) * ld]) };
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
