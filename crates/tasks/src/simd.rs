//! `dot` and `axpy` on slices with an AVX2 + FMA path picked at run time (the workspace builds
//! for baseline x86-64, where the compiler emits SSE2 only). The two paths differ by rounding.

#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn avx2() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    static STATE: AtomicU8 = AtomicU8::new(0);
    match STATE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            // OSID_TASKS_NO_AVX2 (any value) forces the baseline path, e.g. to time both.
            let ok = std::env::var_os("OSID_TASKS_NO_AVX2").is_none() && std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma");
            STATE.store(if ok { 1 } else { 2 }, Ordering::Relaxed);
            ok
        }
    }
}

/// Declares `$avx` (compiled for AVX2 + FMA) and `$base` wrappers around an `#[inline(always)]`
/// kernel, and a dispatching `$name` that picks one at run time: whole loops of short dots and
/// axpys get vector code without a call per kernel.
macro_rules! multiversion {
    ($vis:vis fn $name:ident / $avx:ident ( $($arg:ident : $ty:ty),* ) $(-> $ret:ty)? = $kernel:path) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn $avx($($arg: $ty),*) $(-> $ret)? {
            $kernel($($arg),*)
        }
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            if $crate::simd::avx2() {
                // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
                return unsafe { $avx($($arg),*) };
            }
            $kernel($($arg),*)
        }
    };
}
pub(crate) use multiversion;

/// Eight independent partial sums (the compiler keeps them in vector lanes).
#[inline(always)]
pub(crate) fn dot_lanes(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut s = [0.0f64; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for l in 0..8 {
            s[l] += x[l] * y[l];
        }
    }
    let mut t = ((s[0] + s[4]) + (s[2] + s[6])) + ((s[1] + s[5]) + (s[3] + s[7]));
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        t += x * y;
    }
    t
}

#[inline(always)]
pub(crate) fn axpy_lanes(w: f64, x: &[f64], y: &mut [f64]) {
    for (a, b) in y.iter_mut().zip(x) {
        *a += w * b;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn dot_avx2(a: &[f64], b: &[f64]) -> f64 {
    dot_lanes(a, b)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn axpy_avx2(w: f64, x: &[f64], y: &mut [f64]) {
    axpy_lanes(w, x, y)
}

/// `Σ a_i b_i` over the common length.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if a.len() >= 8 && avx2() {
        // SAFETY: the CPU supports AVX2 and FMA (checked at run time).
        return unsafe { dot_avx2(a, b) };
    }
    dot_lanes(a, b)
}

/// `y += w x` over the common length.
#[inline]
pub(crate) fn axpy(w: f64, x: &[f64], y: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if x.len() >= 8 && avx2() {
        // SAFETY: as in `dot`.
        return unsafe { axpy_avx2(w, x, y) };
    }
    axpy_lanes(w, x, y)
}

#[cfg(test)]
mod tests {
    #[test]
    fn dot_and_axpy() {
        for n in [0usize, 1, 3, 7, 8, 9, 17, 40] {
            let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).cos()).collect();
            let d: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!((super::dot(&a, &b) - d).abs() < 1e-13);
            let mut y = b.clone();
            super::axpy(0.5, &a, &mut y);
            assert!(y.iter().zip(a.iter().zip(&b)).all(|(y, (a, b))| (y - (b + 0.5 * a)).abs() < 1e-15));
        }
    }
}
