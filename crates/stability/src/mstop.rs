//! Speed and acceleration limits for M-stop safety (§4.6.3): an M-stop de-energizes every
//! motor and the brakes hold the posture, so the robot is a point mass at its CoM that must not
//! tip over when stopped suddenly.
//!
//! Geometry: `(x0, z0)` is the CoM relative to the support edge it would tip about, `x0` the
//! horizontal distance from the CoM's projection back to that edge (positive when the CoM is
//! inside the support), `z0` its height. All kinetic energy is taken to become potential
//! energy (4.14), which is conservative: at the stop the angular momentum about the edge is
//! kept, so less energy goes into the rotation.
use crate::error::{Result, StabilityError, finite};
use crate::polygon::SupportPolygon;
use nalgebra::Vector2;

/// Gravity (m/s²).
pub const G: f64 = 9.81;

fn check(x0: f64, z0: f64) -> Result<()> {
    finite("CoM position", &[x0, z0])?;
    if z0 <= 0.0 {
        return Err(StabilityError::Invalid(format!("CoM height z0 = {z0} m: must be positive")));
    }
    if x0 < 0.0 {
        return Err(StabilityError::Invalid(format!("x0 = {x0} m: the CoM is already beyond the edge")));
    }
    Ok(())
}

/// The CoM's rise `Δz_c = v² / (2g)` when its speed `v` turns into height (4.14).
pub fn rise(v: f64) -> f64 {
    v * v / (2.0 * G)
}

/// The angle `θ_f` of the CoM about the edge once the speed `v` is spent (4.15)–(4.16), or
/// `None` when it passes the vertical (`v ≥` [`critical_speed`]): the robot tips over.
pub fn tip_angle(v: f64, x0: f64, z0: f64) -> Result<Option<f64>> {
    check(x0, z0)?;
    finite("speed", &[v])?;
    let den = 4.0 * G * G * x0 * x0 - 4.0 * G * z0 * v * v - v.powi(4);
    if den <= 0.0 {
        return Ok(None);
    }
    Ok(Some(((v * v + 2.0 * G * z0) / den.sqrt()).atan()))
}

/// The speed at which a sudden stop tips the robot over the edge,
/// `v_crit = √(2g (√(x0² + z0²) − z0))` (4.17): the CoM just reaches the top of its circle.
pub fn critical_speed(x0: f64, z0: f64) -> Result<f64> {
    check(x0, z0)?;
    Ok((2.0 * G * (x0.hypot(z0) - z0)).sqrt())
}

/// How high the rear end of a track (or sole) of length `x_tr` rises when a stop at speed `v`
/// rotates the robot by `Δθ = θ_f − atan(z0/x0)`: `Δz_tr = x_tr sin Δθ` (4.18)–(4.19); `None`
/// when it tips over.
pub fn rear_lift(v: f64, x0: f64, z0: f64, x_tr: f64) -> Result<Option<f64>> {
    finite("track length", &[x_tr])?;
    if x_tr < 0.0 {
        return Err(StabilityError::Invalid(format!("track length {x_tr} m: must be ≥ 0")));
    }
    Ok(tip_angle(v, x0, z0)?.map(|th| x_tr * (th - z0.atan2(x0)).sin()))
}

/// The largest initial acceleration that does not tip the robot backward about the rear edge,
/// `ẍ_max = g / tan θ0 = g x0 / z0` (4.20)–(4.21), `(x0, z0)` the CoM relative to the rear edge.
pub fn acceleration_limit(x0: f64, z0: f64) -> Result<f64> {
    check(x0, z0)?;
    Ok(G * x0 / z0)
}

/// The largest speed of the CoM in the horizontal direction `u` from which a stop does not tip
/// the robot over any edge of `support`: for each edge the motion leaves through (outward
/// component `c_i = −n̂_iᵀ u > 0`), the critical speed (4.17) about it with `x0` the CoM's
/// perpendicular distance to the edge, over `c_i` (the thesis's refinement: the normal
/// component of the velocity and the perpendicular distance).
pub fn speed_limit(support: &SupportPolygon, com: Vector2<f64>, z0: f64, u: Vector2<f64>) -> Result<f64> {
    finite("direction", u.as_slice())?;
    if u.norm() < 1e-12 {
        return Err(StabilityError::Invalid("a zero direction".into()));
    }
    if support.margin(com) < 0.0 {
        return Err(StabilityError::Invalid("the CoM is outside the support polygon".into()));
    }
    let u = u.normalize();
    let mut best = f64::INFINITY;
    for i in 0..support.normals().len() {
        let c = -support.normals()[i].dot(&u);
        if c > 1e-12 {
            best = best.min(critical_speed(support.edge_distance(i, com), z0)? / c);
        }
    }
    Ok(best)
}

/// The largest turn rate `ω_max = v_max / r` (§4.6.3, angular speed): the CoM turns about the
/// tracks' centre `centre` at the distance `r`, its tangential velocity `ω ẑ × (c − centre)` is
/// bounded by [`speed_limit`] in that direction; the smaller of the two turning senses.
/// Infinite when the CoM is at the centre.
pub fn turn_rate_limit(support: &SupportPolygon, com: Vector2<f64>, z0: f64, centre: Vector2<f64>) -> Result<f64> {
    finite("turn centre", centre.as_slice())?;
    let r = com - centre;
    if r.norm() < 1e-12 {
        return Ok(f64::INFINITY);
    }
    let t = Vector2::new(-r.y, r.x);
    let v = speed_limit(support, com, z0, t)?.min(speed_limit(support, com, z0, -t)?);
    Ok(v / r.norm())
}

/// The speed from which a stop tips the robot when the angular momentum about the edge is kept
/// at the impact instead of all the energy going into the rotation (the reason (4.14) is
/// conservative): `v = v_crit √(I_edge / (m z0²))`, `I_edge` the robot's inertia about the edge
/// and `m` its mass.
pub fn critical_speed_momentum(x0: f64, z0: f64, mass: f64, inertia_about_edge: f64) -> Result<f64> {
    finite("mass and inertia", &[mass, inertia_about_edge])?;
    if mass <= 0.0 || inertia_about_edge < mass * (x0 * x0 + z0 * z0) - 1e-9 * mass {
        return Err(StabilityError::Invalid("mass > 0 and I_edge ≥ m r² (parallel axes)".into()));
    }
    Ok(critical_speed(x0, z0)? * (inertia_about_edge / (mass * z0 * z0)).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_critical_speed_is_where_the_tip_angle_reaches_the_vertical() {
        let (x0, z0) = (0.13, 0.75);
        let vc = critical_speed(x0, z0).unwrap();
        let below = tip_angle(vc * (1.0 - 1e-9), x0, z0).unwrap().unwrap();
        assert!((below - std::f64::consts::FRAC_PI_2).abs() < 1e-3, "{below}");
        assert_eq!(tip_angle(vc * 1.001, x0, z0).unwrap(), None);
        // at rest the angle is the CoM's own
        let at_rest = tip_angle(0.0, x0, z0).unwrap().unwrap();
        assert!((at_rest - z0.atan2(x0)).abs() < 1e-15);
        assert_eq!(rear_lift(0.0, x0, z0, 0.5).unwrap(), Some(0.0));
    }

    #[test]
    fn the_tip_angle_matches_the_energy_balance() {
        // (4.15) from the risen height: the CoM on its circle of radius r at height z0 + v²/2g
        let (x0, z0, v): (f64, f64, f64) = (0.3, 0.6, 0.5);
        let r = x0.hypot(z0);
        let zf = z0 + rise(v);
        let direct = zf.atan2((r * r - zf * zf).sqrt());
        assert!((tip_angle(v, x0, z0).unwrap().unwrap() - direct).abs() < 1e-13);
    }

    #[test]
    fn the_thesis_figures() {
        // v_crit ≈ 0.75 m/s ⇔ r − z0 ≈ 2.9 cm; ẍ_max = 2.6 m/s² ⇔ x0/z0 ≈ 0.265
        let z0 = 0.8;
        let x0 = ((z0 + 0.0287f64).powi(2) - z0 * z0).sqrt();
        assert!((critical_speed(x0, z0).unwrap() - 0.75).abs() < 0.01);
        assert!((acceleration_limit(0.265 * z0, z0).unwrap() - 2.6).abs() < 0.01);
    }

    #[test]
    fn the_speed_limit_in_a_direction_uses_the_edge_it_leaves_through() {
        let s = SupportPolygon::hull(&[[-0.1, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.1, 0.2]]).unwrap();
        let c = Vector2::new(0.0, 0.0);
        let fwd = speed_limit(&s, c, 0.8, Vector2::new(1.0, 0.0)).unwrap();
        assert!((fwd - critical_speed(0.2, 0.8).unwrap()).abs() < 1e-15);
        let back = speed_limit(&s, c, 0.8, Vector2::new(-1.0, 0.0)).unwrap();
        assert!((back - critical_speed(0.1, 0.8).unwrap()).abs() < 1e-15);
        // a diagonal leaves through both front and side edges: the smaller bound over c_i
        let diag = speed_limit(&s, c, 0.8, Vector2::new(1.0, 1.0)).unwrap();
        let expect = (critical_speed(0.2, 0.8).unwrap() * 2f64.sqrt()).min(critical_speed(0.2, 0.8).unwrap() * 2f64.sqrt());
        assert!((diag - expect).abs() < 1e-12);
        // turning about the centre at the CoM: no bound
        assert_eq!(turn_rate_limit(&s, c, 0.8, c).unwrap(), f64::INFINITY);
        let w = turn_rate_limit(&s, c, 0.8, Vector2::new(0.0, 0.5)).unwrap();
        assert!((w - back / 0.5).abs() < 1e-12, "{w}");
    }

    #[test]
    fn bad_geometry_is_an_error() {
        assert!(matches!(critical_speed(0.1, 0.0), Err(StabilityError::Invalid(_))));
        assert!(matches!(critical_speed(-0.1, 0.8), Err(StabilityError::Invalid(_))));
        assert!(matches!(critical_speed(f64::NAN, 0.8), Err(StabilityError::NonFinite(_))));
        assert!(matches!(critical_speed_momentum(0.1, 0.8, 10.0, 1.0), Err(StabilityError::Invalid(_))));
    }
}
