//! Exponential and logarithm maps of SO(3) and SE(3), quaternion helpers, roll–pitch–yaw.
use super::{Mat3, Motion, SE3, Vec3};

/// Skew-symmetric matrix `[a]×` with `[a]× b = a × b` (conventions: `MATH.md`).
#[inline]
pub fn skew(a: &Vec3) -> Mat3 {
    Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// `exp([ω]×)` by Rodrigues' formula.
pub fn exp3(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (a, b) = if t < 1e-4 {
        // Taylor: sin t / t, (1 − cos t)/t²
        (1.0 - t2 / 6.0 + t2 * t2 / 120.0, 0.5 - t2 / 24.0 + t2 * t2 / 720.0)
    } else {
        (t.sin() / t, (1.0 - t.cos()) / t2)
    };
    let k = skew(w);
    Mat3::identity() + k * a + k * k * b
}

/// `log(R)∨ ∈ ℝ³`, angle in `[0, π]` (the placement task (3.51)). Handles θ → 0 and θ → π.
pub fn log3(r: &Mat3) -> Vec3 {
    let tr = r.trace();
    let cos_t = ((tr - 1.0) * 0.5).clamp(-1.0, 1.0);
    let v = Vec3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    if cos_t > 1.0 - 1e-10 {
        // θ ≈ 0: log R ≈ (R − Rᵀ)/2, with second-order correction.
        let s2 = v.norm_squared() * 0.25; // sin²θ
        return v * (0.5 * (1.0 + s2 / 6.0));
    }
    let t = cos_t.acos();
    if cos_t > -0.99 {
        return v * (t / (2.0 * t.sin()));
    }
    // Near π: use the symmetric part. R = I + sinθ K + (1 − cosθ) K², K = [a]×.
    // (R + Rᵀ)/2 − cosθ I = (1 − cosθ) a aᵀ.
    let one_m_c = 1.0 - cos_t;
    let diag = Vec3::new(
        ((r[(0, 0)] - cos_t) / one_m_c).max(0.0).sqrt(),
        ((r[(1, 1)] - cos_t) / one_m_c).max(0.0).sqrt(),
        ((r[(2, 2)] - cos_t) / one_m_c).max(0.0).sqrt(),
    );
    // Pick the largest component and fix signs from the off-diagonal symmetric terms.
    let i = diag.imax();
    let mut a = Vec3::zeros();
    a[i] = diag[i];
    let j = (i + 1) % 3;
    let k = (i + 2) % 3;
    a[j] = (r[(i, j)] + r[(j, i)]) * 0.5 / (one_m_c * a[i]);
    a[k] = (r[(i, k)] + r[(k, i)]) * 0.5 / (one_m_c * a[i]);
    a.normalize_mut();
    // Sign from the antisymmetric part (sinθ a = v/2).
    if a.dot(&v) < 0.0 {
        a = -a;
    }
    a * t
}

/// SE(3) exponential of a twist `(v, ω)` (linear first), as Pinocchio's `exp6`:
/// `R = exp3(ω)`, `p = V(ω) v`, `V = I + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²`.
pub fn exp6(m: &Motion) -> SE3 {
    let w = &m.angular;
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (a, b, c) = if t < 1e-4 {
        (
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        (t.sin() / t, (1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    let k = skew(w);
    let k2 = k * k;
    let r = Mat3::identity() + k * a + k2 * b;
    let v = Mat3::identity() + k * b + k2 * c;
    SE3 { rotation: r, translation: v * m.linear }
}

/// SE(3) logarithm, the inverse of [`exp6`]: returns the twist `(v, ω)`.
pub fn log6(x: &SE3) -> Motion {
    let w = log3(&x.rotation);
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let k = skew(&w);
    // V⁻¹ = I − ½ K + β K², β = (1 − θ sinθ / (2(1 − cosθ))) / θ²
    let beta = if t < 1e-4 {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        (1.0 - t * t.sin() / (2.0 * (1.0 - t.cos()))) / t2
    };
    let vinv = Mat3::identity() - k * 0.5 + k * k * beta;
    Motion { linear: vinv * x.translation, angular: w }
}

/// Unit quaternion `(x, y, z, w)` to a rotation matrix. The quaternion is normalised first.
pub fn quat_to_matrix(x: f64, y: f64, z: f64, w: f64) -> Mat3 {
    let n = (x * x + y * y + z * z + w * w).sqrt();
    let (x, y, z, w) = (x / n, y / n, z / n, w / n);
    Mat3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - z * w),
        2.0 * (x * z + y * w),
        2.0 * (x * y + z * w),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - x * w),
        2.0 * (x * z - y * w),
        2.0 * (y * z + x * w),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Quaternion `(x, y, z, w)` of `exp3(ω)`: `(sin(θ/2) ω/θ, cos(θ/2))`.
pub fn quat_exp(w: &Vec3) -> [f64; 4] {
    let t = w.norm();
    let s = if t < 1e-6 { 0.5 - t * t / 48.0 } else { (0.5 * t).sin() / t };
    [w.x * s, w.y * s, w.z * s, (0.5 * t).cos()]
}

/// URDF roll–pitch–yaw to a rotation: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_to_matrix(roll: f64, pitch: f64, yaw: f64) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    Mat3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}
