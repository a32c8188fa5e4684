//! The stepping policy of §4.5.2, free of the controller: when to step, which foot, and the
//! swing foot's target in each stage.
//!
//! 1. Loss of balance: the capture point leaves the **real** support polygon (or, with
//!    `trigger_margin`, comes that close to its edge: a push's CP moves fast).
//! 2. The foot whose sole's centre is closer to the current CP lifts off.
//! 3. Stage 1 (lift): the target is horizontally at the current CP — it moves with it — and at
//!    the step height; the stage ends when the sole reaches that height (or its horizon ends).
//!    Aiming half-way would make the CP harder to reach later.
//! 4. Stage 2 (descent): the target is the current CP on the ground (time-varying, bounded by
//!    the capture-point task on the extended polygon), until the sole touches.
//!
//! The target is kept `min_width` across from the stance sole (on the swing foot's side), so that
//! the feet do not cross; the new support polygon still contains the CP, which lies between the
//! stance sole and the target.
use super::polygon::{self, Sole};
use crate::walk::swing::Target;
use nalgebra::Vector3;

/// Where the step is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// Standing: the CP inside the real support polygon.
    Standing,
    /// Stage 1, started at `t_lift`, the interpolation's horizon `t_final`.
    Lift { foot: usize, t_lift: f64, t_final: f64 },
    /// Stage 2, started at `t0`.
    Descend { foot: usize, t0: f64, t_final: f64 },
    /// The foot is down (one step only).
    Landed { foot: usize },
}

/// The foot that steps, if the CP has come closer than `early` to `real`'s edge (0: has left
/// it): among `feet` (indices into `soles`), the one whose sole's centre is closest to `cp`.
pub fn trigger(cp: [f64; 2], real: &[[f64; 2]], early: f64, soles: &[Sole], feet: &[usize]) -> Option<usize> {
    if polygon::inside_margin(real, cp) >= early {
        return None;
    }
    let d = |k: &usize| {
        let c = soles[*k].centre();
        (c[0] - cp[0]).hypot(c[1] - cp[1])
    };
    feet.iter().copied().min_by(|a, b| d(a).total_cmp(&d(b)))
}

/// The point `cp` moved, if needed, so that it lies at least `min_width` across (the stance
/// sole's lateral axis) from `stance`'s centre, on the side `side` (+1: the stance sole's left).
pub fn clear_of(stance: &Sole, side: f64, cp: [f64; 2], min_width: f64) -> [f64; 2] {
    let m = &stance.placement;
    let local = m.rotation.transpose() * (Vector3::new(cp[0], cp[1], m.translation.z) - m.translation);
    let mut l = local;
    if side * l.y < min_width {
        l.y = side * min_width;
    }
    let w = m.rotation * l + m.translation;
    [w.x, w.y]
}

/// Stage 1's target: at `goal` (x-y), `height` above `ground`, at rest by `t_final`.
pub fn lift_target(goal: [f64; 2], ground: f64, height: f64, t_final: f64) -> Target {
    Target { position: Vector3::new(goal[0], goal[1], ground + height), velocity: Vector3::zeros(), t_final }
}

/// Stage 2's target: `goal` on the ground by `t_final`; within `late` of it and past, on down
/// (5 cm below the ground, over a horizon that keeps the descent slow) until the sole touches.
pub fn descent_target(goal: [f64; 2], ground: f64, t: f64, t_final: f64, late: f64) -> Target {
    if t + late >= t_final {
        return Target { position: Vector3::new(goal[0], goal[1], ground - 0.05), velocity: Vector3::zeros(), t_final: t_final + 0.4 };
    }
    Target { position: Vector3::new(goal[0], goal[1], ground), velocity: Vector3::zeros(), t_final }
}

/// Whether stage 1 is over: the sole within 5 mm of the step height, or its horizon reached.
pub fn lifted(sole_z: f64, ground: f64, height: f64, t: f64, t_final: f64) -> bool {
    sole_z >= ground + height - 0.005 || t >= t_final
}

#[cfg(test)]
mod tests {
    use super::super::polygon::test_sole as sole;
    use super::*;

    #[test]
    fn the_foot_closer_to_an_escaping_cp_steps() {
        let soles = [sole(0.0, 0.1), sole(0.0, -0.1)];
        let real = polygon::support(&soles);
        // inside: no step, whichever direction
        assert_eq!(trigger([0.11, -0.1], &real, 0.0, &soles, &[0, 1]), None);
        // out in front, right of the middle: the right foot (1); left of it: the left foot
        assert_eq!(trigger([0.13, -0.02], &real, 0.0, &soles, &[0, 1]), Some(1));
        assert_eq!(trigger([0.13, 0.02], &real, 0.0, &soles, &[0, 1]), Some(0));
        // stepping early: 1 cm inside the front edge (x = 0.12) is close enough for 2 cm
        assert_eq!(trigger([0.11, -0.02], &real, 0.0, &soles, &[0, 1]), None);
        assert_eq!(trigger([0.11, -0.02], &real, 0.02, &soles, &[0, 1]), Some(1));
        // eight directions: out by 1 cm past the polygon's edge, the nearer foot, or the only
        // one allowed
        for (dx, dy) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0), (1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let n = f64::hypot(dx, dy);
            let (ux, uy) = (dx / n, dy / n);
            let s = (0..200).map(|i| i as f64 * 0.002).find(|s| polygon::inside_margin(&real, [s * ux, s * uy + 1e-3]) < 0.0).unwrap() + 0.01;
            let cp = [s * ux, s * uy + 1e-3];
            let foot = trigger(cp, &real, 0.0, &soles, &[0, 1]).expect("a step");
            assert_eq!(foot, if cp[1] > 0.0 { 0 } else { 1 }, "{cp:?}");
            assert_eq!(trigger(cp, &real, 0.0, &soles, &[1]), Some(1));
        }
    }

    #[test]
    fn the_targets_follow_the_cp_clear_of_the_stance_sole() {
        let stance = sole(0.0, 0.1);
        // a CP in front, 3 cm right of the stance sole: the step goes to 17 cm right of it
        let g = clear_of(&stance, -1.0, [0.3, 0.07], 0.17);
        assert!((g[0] - 0.3).abs() < 1e-12 && (g[1] + 0.07).abs() < 1e-12, "{g:?}");
        // one far enough across is kept
        let g = clear_of(&stance, -1.0, [0.3, -0.2], 0.17);
        assert!((g[0] - 0.3).abs() < 1e-12 && (g[1] + 0.2).abs() < 1e-12, "{g:?}");
        let a = lift_target([0.3, -0.1], 0.01, 0.05, 0.5);
        assert!((a.position.z - 0.06).abs() < 1e-12 && a.t_final == 0.5);
        assert!(!lifted(0.04, 0.01, 0.05, 0.4, 0.5) && lifted(0.056, 0.01, 0.05, 0.4, 0.5) && lifted(0.0, 0.01, 0.05, 0.5, 0.5));
        let b = descent_target([0.3, -0.1], 0.01, 0.6, 1.0, 0.02);
        assert!((b.position.z - 0.01).abs() < 1e-12 && b.t_final == 1.0);
        let c = descent_target([0.3, -0.1], 0.01, 0.99, 1.0, 0.02);
        assert!(c.position.z < 0.0 && c.t_final > 1.0);
    }
}
