//! Headings on the floor: a frame's yaw and angle differences taken the short way round, shared
//! by the walking, stepping and imitation stacks.
use nalgebra::Matrix3;

/// The yaw of a rotation: the angle of its x axis in the horizontal plane.
pub fn yaw(r: &Matrix3<f64>) -> f64 {
    r[(1, 0)].atan2(r[(0, 0)])
}

/// An angle in (−π, π].
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI { r - t } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_yaw() {
        assert!((wrap(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap(-0.5 - std::f64::consts::TAU) + 0.5).abs() < 1e-12);
        let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), 2.5);
        assert!((yaw(r.matrix()) - 2.5).abs() < 1e-12);
    }
}
