use super::{Force, Inertia, Mat3, Mat6, Motion, Vec3};
use std::ops::Mul;

/// Rigid placement `aMb = (R, p)`: `x_a = R x_b + p` (Pinocchio's `SE3`).
///
/// Its action on spatial vectors (linear first) is
/// * motion: `aMb · (v, ω) = (R v + p × R ω, R ω)`;
/// * force:  `aMb · (f, n) = (R f, R n + p × R f)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SE3 {
    pub rotation: Mat3,
    pub translation: Vec3,
}

impl Default for SE3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl SE3 {
    #[inline]
    pub fn identity() -> Self {
        Self { rotation: Mat3::identity(), translation: Vec3::zeros() }
    }
    #[inline]
    pub fn new(rotation: Mat3, translation: Vec3) -> Self {
        Self { rotation, translation }
    }
    /// Inverse placement `bMa = (Rᵀ, −Rᵀ p)`.
    #[inline]
    pub fn inverse(&self) -> SE3 {
        let rt = self.rotation.transpose();
        SE3 { rotation: rt, translation: -(rt * self.translation) }
    }
    /// `self⁻¹ · other` without forming the inverse.
    #[inline]
    pub fn inv_mul(&self, other: &SE3) -> SE3 {
        let rt = self.rotation.transpose();
        SE3 { rotation: rt * other.rotation, translation: rt * (other.translation - self.translation) }
    }
    /// Point transform `R x + p`.
    #[inline]
    pub fn act_point(&self, x: &Vec3) -> Vec3 {
        self.rotation * x + self.translation
    }
    /// Inverse point transform `Rᵀ (x − p)`.
    #[inline]
    pub fn act_inv_point(&self, x: &Vec3) -> Vec3 {
        self.rotation.tr_mul(&(x - self.translation))
    }
    /// Motion transform `(R v + p × R ω, R ω)`.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation * m.angular;
        Motion { linear: self.rotation * m.linear + self.translation.cross(&w), angular: w }
    }
    /// Inverse motion transform `(Rᵀ (v − p × ω), Rᵀ ω)`.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.rotation.tr_mul(&(m.linear - self.translation.cross(&m.angular))),
            angular: self.rotation.tr_mul(&m.angular),
        }
    }
    /// Force transform `(R f, R n + p × R f)`.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rotation * f.linear;
        Force { linear: lin, angular: self.rotation * f.angular + self.translation.cross(&lin) }
    }
    /// Inverse force transform `(Rᵀ f, Rᵀ (n − p × f))`.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        Force {
            linear: self.rotation.tr_mul(&f.linear),
            angular: self.rotation.tr_mul(&(f.angular - self.translation.cross(&f.linear))),
        }
    }
    /// Inertia transform: mass unchanged, `c' = R c + p`, `I' = R I Rᵀ`.
    #[inline]
    pub fn act_inertia(&self, y: &Inertia) -> Inertia {
        Inertia {
            mass: y.mass,
            lever: self.act_point(&y.lever),
            rotational: self.rotation * y.rotational * self.rotation.transpose(),
        }
    }
    /// 6×6 motion action matrix `[R, [p]×R; 0, R]`.
    pub fn action_matrix(&self) -> Mat6 {
        let mut x = Mat6::zeros();
        let px = super::skew(&self.translation) * self.rotation;
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&px);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x
    }
    /// 4×4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<f64> {
        let mut h = nalgebra::Matrix4::identity();
        h.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        h.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        h
    }
    /// Quaternion `(x, y, z, w)` of the rotation, with `w ≥ 0`.
    pub fn quaternion_xyzw(&self) -> [f64; 4] {
        let r = nalgebra::Rotation3::from_matrix_unchecked(self.rotation);
        let q = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
        let s = if q.w < 0.0 { -1.0 } else { 1.0 };
        [s * q.i, s * q.j, s * q.k, s * q.w]
    }
    pub fn is_finite(&self) -> bool {
        self.rotation.iter().chain(self.translation.iter()).all(|x| x.is_finite())
    }
}

impl Mul for SE3 {
    type Output = SE3;
    #[inline]
    fn mul(self, o: SE3) -> SE3 {
        SE3 { rotation: self.rotation * o.rotation, translation: self.rotation * o.translation + self.translation }
    }
}
impl Mul<&SE3> for &SE3 {
    type Output = SE3;
    #[inline]
    fn mul(self, o: &SE3) -> SE3 {
        SE3 { rotation: self.rotation * o.rotation, translation: self.rotation * o.translation + self.translation }
    }
}
