use super::{Force, Vec3, Vec6};
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// Spatial motion vector (twist or spatial acceleration) `(v, ω)`, linear part first.
///
/// `v` is the velocity of the point of the body that coincides with the frame origin, `ω` the
/// angular velocity, both in the frame's axes.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    pub linear: Vec3,
    pub angular: Vec3,
}

impl Motion {
    #[inline]
    pub fn new(linear: Vec3, angular: Vec3) -> Self {
        Self { linear, angular }
    }
    #[inline]
    pub fn zero() -> Self {
        Self { linear: Vec3::zeros(), angular: Vec3::zeros() }
    }
    #[inline]
    pub fn from_vec6(x: &Vec6) -> Self {
        Self { linear: Vec3::new(x[0], x[1], x[2]), angular: Vec3::new(x[3], x[4], x[5]) }
    }
    #[inline]
    pub fn from_slice(x: &[f64]) -> Self {
        Self { linear: Vec3::new(x[0], x[1], x[2]), angular: Vec3::new(x[3], x[4], x[5]) }
    }
    #[inline]
    pub fn to_vec6(&self) -> Vec6 {
        Vec6::new(self.linear.x, self.linear.y, self.linear.z, self.angular.x, self.angular.y, self.angular.z)
    }
    /// Motion cross product `self × m` (Featherstone's `crm`):
    /// `(ω × v_m + v × ω_m, ω × ω_m)`.
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }
    /// Force cross product `self ×* f` (Featherstone's `crf`):
    /// `(ω × f, ω × n + v × f)`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
        }
    }
    /// Power pairing `⟨m, f⟩ = v·f + ω·n`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.linear.iter().chain(self.angular.iter()).all(|x| x.is_finite())
    }
}

impl Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion { linear: self.linear + o.linear, angular: self.angular + o.angular }
    }
}
impl Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion { linear: self.linear - o.linear, angular: self.angular - o.angular }
    }
}
impl AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.linear += o.linear;
        self.angular += o.angular;
    }
}
impl Neg for Motion {
    type Output = Motion;
    #[inline]
    fn neg(self) -> Motion {
        Motion { linear: -self.linear, angular: -self.angular }
    }
}
impl Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion { linear: self.linear * s, angular: self.angular * s }
    }
}
