use super::{Force, Mat3, Mat6, Motion, Vec3, skew};
use std::ops::Add;

/// Spatial inertia of a rigid body (Pinocchio's `Inertia`): mass `m`, centre of mass `c` (the
/// "lever", in the frame's coordinates) and rotational inertia `I_c` about the centre of mass.
///
/// As a 6×6 matrix acting on `(v, ω)` (thesis §3.1.3, `N_i` of (3.16), here linear first and about the frame
/// origin): `Y = [m I, −m[c]×; m[c]×, I_c − m[c]×[c]×]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    pub mass: f64,
    pub lever: Vec3,
    pub rotational: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    pub fn zero() -> Self {
        Self { mass: 0.0, lever: Vec3::zeros(), rotational: Mat3::zeros() }
    }
    pub fn new(mass: f64, lever: Vec3, rotational: Mat3) -> Self {
        Self { mass, lever, rotational }
    }
    /// Momentum `Y v`: `f = m (v − c × ω)`, `n = I_c ω + c × f`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        let f = (m.linear - self.lever.cross(&m.angular)) * self.mass;
        Force { linear: f, angular: self.rotational * m.angular + self.lever.cross(&f) }
    }
    /// Kinetic energy-like quadratic form `vᵀ Y v`.
    #[inline]
    pub fn quad(&self, m: &Motion) -> f64 {
        m.dot(&self.mul_motion(m))
    }
    /// The 6×6 matrix form.
    pub fn matrix(&self) -> Mat6 {
        let mut y = Mat6::zeros();
        let cx = skew(&self.lever);
        let mcx = cx * self.mass;
        y.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Mat3::identity() * self.mass));
        y.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mcx));
        y.fixed_view_mut::<3, 3>(3, 0).copy_from(&mcx);
        y.fixed_view_mut::<3, 3>(3, 3).copy_from(&(self.rotational - mcx * cx));
        y
    }
}

impl Add for Inertia {
    type Output = Inertia;
    /// Sum of two inertias expressed in the same frame (parallel-axis theorem).
    fn add(self, o: Inertia) -> Inertia {
        let m = self.mass + o.mass;
        if m <= 0.0 {
            return Inertia { mass: m, lever: Vec3::zeros(), rotational: self.rotational + o.rotational };
        }
        let c = (self.lever * self.mass + o.lever * o.mass) / m;
        let d1 = self.lever - c;
        let d2 = o.lever - c;
        let s1 = skew(&d1);
        let s2 = skew(&d2);
        let rot = self.rotational - s1 * s1 * self.mass + o.rotational - s2 * s2 * o.mass;
        Inertia { mass: m, lever: c, rotational: rot }
    }
}

/// Spatial inertia about the frame origin, `(m, h = m c, I_o)` with `I_o = I_c − m [c]×²` — the
/// form in which composite inertias add by plain sums (CRBA, centroidal map).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OriginInertia {
    pub mass: f64,
    pub h: Vec3,
    pub io: Mat3,
}

impl OriginInertia {
    pub fn zero() -> Self {
        Self { mass: 0.0, h: Vec3::zeros(), io: Mat3::zeros() }
    }
    #[inline]
    pub fn from_inertia(y: &Inertia) -> Self {
        // I_o = I_c − m [c]×² = I_c + m (|c|² I − c cᵀ)
        let c = &y.lever;
        let mut io = y.rotational - (c * c.transpose()) * y.mass;
        let d = y.mass * c.norm_squared();
        io[(0, 0)] += d;
        io[(1, 1)] += d;
        io[(2, 2)] += d;
        Self { mass: y.mass, h: c * y.mass, io }
    }
    /// Back to `(m, c, I_c)` (zero lever for a massless body).
    pub fn to_inertia(&self) -> Inertia {
        if self.mass <= 0.0 {
            return Inertia { mass: self.mass, lever: Vec3::zeros(), rotational: self.io };
        }
        let c = self.h / self.mass;
        let cx = skew(&c);
        Inertia { mass: self.mass, lever: c, rotational: self.io + cx * cx * self.mass }
    }
    /// Momentum at the origin: `f = m v − h × ω`, `n = I_o ω + h × v`.
    #[inline]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            linear: m.linear * self.mass - self.h.cross(&m.angular),
            angular: self.io * m.angular + self.h.cross(&m.linear),
        }
    }
    /// Expressed in the parent frame through `X = (R, t)` (child → parent):
    /// `h' = R h + m t`, `I_o' = R I_o Rᵀ + 2 (t·Rh) I − Rh tᵀ − t (Rh)ᵀ + m (|t|² I − t tᵀ)`.
    #[inline]
    pub fn transformed(&self, r: &Mat3, t: &Vec3) -> OriginInertia {
        let hr = r * self.h;
        let rio = r * self.io * r.transpose();
        let th = t.dot(&hr);
        let tt = t.norm_squared();
        let mut io = rio - hr * t.transpose() - t * hr.transpose() - (t * t.transpose()) * self.mass;
        let d = 2.0 * th + self.mass * tt;
        io[(0, 0)] += d;
        io[(1, 1)] += d;
        io[(2, 2)] += d;
        OriginInertia { mass: self.mass, h: hr + t * self.mass, io }
    }
    #[inline]
    pub fn add_assign(&mut self, o: &OriginInertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.io += o.io;
    }
}
