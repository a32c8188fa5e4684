//! Kernels whose arithmetic the source fixes: no FMA (Rust does not contract `a * b + c`) and
//! a fixed summation order, so the compiler may vectorize them but every path, on every
//! architecture, gives the same bits. osid-tasks' QR and row maps are built from
//! [`dot_lanes`] and [`axpy_lanes`], their loops compiled whole per path by
//! [`multiversion!`](crate::multiversion).

/// `Σ aᵢ bᵢ` over the common length: eight independent partial sums `sₗ` (two registers of
/// four lanes, four of two), reduced as `((s₀ + s₄) + (s₂ + s₆)) + ((s₁ + s₅) + (s₃ + s₇))`,
/// then the remainder added in order.
#[inline(always)]
pub fn dot_lanes(a: &[f64], b: &[f64]) -> f64 {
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

/// `y += w x` over the common length, unfused.
#[inline(always)]
pub fn axpy_lanes(w: f64, x: &[f64], y: &mut [f64]) {
    for (a, b) in y.iter_mut().zip(x) {
        *a += w * b;
    }
}

crate::multiversion!(fn dot_vector(a: &[f64], b: &[f64]) -> f64 = dot_lanes);
crate::multiversion!(fn axpy_vector(w: f64, x: &[f64], y: &mut [f64]) = axpy_lanes);

/// [`dot_lanes`] called on its own: vector code from eight entries on (shorter ones stay inline).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    if a.len() >= 8 { dot_vector(a, b) } else { dot_lanes(a, b) }
}

/// [`axpy_lanes`] called on its own: vector code from eight entries on.
#[inline]
pub fn axpy(w: f64, x: &[f64], y: &mut [f64]) {
    if x.len() >= 8 { axpy_vector(w, x, y) } else { axpy_lanes(w, x, y) }
}
