//! The swing foot (§4.4.2): interpolation tasks (3.65) in two stages, first to a point above
//! the middle of the step at the step height, then to the footprint; the sole's orientation
//! follows a minimum-jerk yaw from the lift-off footprint's to the landing footprint's, flat.
//!
//! [`add_tasks`], [`steer`] and [`remove_tasks`] hold the swing's two tasks (position by
//! interpolation, sole orientation) for every stack that swings a foot: the walking stack and
//! the capture-point step (§4.5.2).
use nalgebra::{Rotation3, Vector3};
use osid_rbd::{Motion, SE3};
use osid_tasks::reference::{Reference, Se3Sample, min_jerk};
use osid_tasks::tasks::{Interpolation, Se3};
use osid_tasks::{Controller, Gains, TaskError};

/// One step of the swing foot, in world coordinates (sole frame origin).
#[derive(Clone, Copy, Debug)]
pub struct Step {
    pub from: Vector3<f64>,
    pub to: Vector3<f64>,
    pub yaw_from: f64,
    pub yaw_to: f64,
    pub t_lift: f64,
    pub t_land: f64,
    /// Apex height above the higher footprint.
    pub height: f64,
    /// A first, vertical stage of this duration (s; 0: none) lifting the sole by
    /// [`LIFT_FRACTION`] of the step height above its footprint before it moves on (rough ground:
    /// the toe clears a stone just ahead).
    pub lift: f64,
}

/// The vertical stage lifts the sole to this fraction of the step height.
pub const LIFT_FRACTION: f64 = 0.7;

/// The target of the interpolation task: position, velocity and hard time (3.62)–(3.65).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub t_final: f64,
}

impl Step {
    pub fn t_mid(&self) -> f64 {
        0.5 * (self.t_lift + self.t_land)
    }

    /// Stage 1 before the middle of the single support: above the midway point at the step
    /// height, passing with the step's horizontal speed (the peak of a minimum-jerk profile,
    /// 1.875× its mean); stage 2: the footprint, at rest, at the landing time.
    pub fn target(&self, t: f64) -> Target {
        if t < self.t_lift + self.lift {
            let up = self.from + Vector3::new(0.0, 0.0, LIFT_FRACTION * self.height);
            Target { position: up, velocity: Vector3::zeros(), t_final: self.t_lift + self.lift }
        } else if t < self.t_mid() {
            let mut mid = 0.5 * (self.from + self.to);
            mid.z = self.from.z.max(self.to.z) + self.height;
            let mut v = (self.to - self.from) * (1.875 / (self.t_land - self.t_lift).max(1e-3));
            v.z = 0.0;
            Target { position: mid, velocity: v, t_final: self.t_mid() }
        } else {
            Target { position: self.to, velocity: Vector3::zeros(), t_final: self.t_land }
        }
    }

    /// The sole's position if both stages were tracked exactly (the cubic each interpolation
    /// task (3.65) follows from its start to its target), for the log and the figures.
    pub fn planned(&self, t: f64) -> Vector3<f64> {
        let s1 = self.target(self.t_lift + self.lift);
        let up = self.from + Vector3::new(0.0, 0.0, LIFT_FRACTION * self.height);
        let (p0, v0, p1, v1, t0, t1) = if t < self.t_lift + self.lift {
            (self.from, Vector3::zeros(), up, Vector3::zeros(), self.t_lift, self.t_lift + self.lift)
        } else if t < self.t_mid() {
            let start = if self.lift > 0.0 { up } else { self.from };
            (start, Vector3::zeros(), s1.position, s1.velocity, self.t_lift + self.lift, self.t_mid())
        } else {
            (s1.position, s1.velocity, self.to, Vector3::zeros(), self.t_mid(), self.t_land)
        };
        let d = (t1 - t0).max(1e-9);
        let s = ((t - t0) / d).clamp(0.0, 1.0);
        let (s2, s3) = (s * s, s * s * s);
        p0 * (2.0 * s3 - 3.0 * s2 + 1.0) + v0 * (d * (s3 - 2.0 * s2 + s)) + p1 * (-2.0 * s3 + 3.0 * s2) + v1 * (d * (s3 - s2))
    }

    /// The sole's orientation at `t`: flat, yaw by a minimum-jerk profile over the swing (a
    /// constant reference the stack sets every tick, so that a re-planned landing yaw is followed
    /// without allocating).
    pub fn orientation(&self, t: f64) -> Reference<Se3Sample> {
        let (y0, dy, t0, d) = (self.yaw_from, crate::heading::wrap(self.yaw_to - self.yaw_from), self.t_lift, self.t_land - self.t_lift);
        let (s, ds, dds) = min_jerk(t, t0, d);
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), y0 + dy * s).into_inner();
        Reference::Constant(Se3Sample {
            pos: SE3::new(rot, Vector3::zeros()),
            vel: Motion::new(Vector3::zeros(), Vector3::new(0.0, 0.0, dy * ds)),
            acc: Motion::new(Vector3::zeros(), Vector3::new(0.0, 0.0, dy * dds)),
        })
    }
}

/// The names of a swing foot's position and orientation tasks.
pub struct TaskNames<'a> {
    pub position: &'a str,
    pub orientation: &'a str,
}

/// Pushes the swing tasks of `frame` at `level`: the interpolation (3.65) towards `tg`, the sole's
/// roll, pitch and yaw on `orientation` (stiffness `kp`, critically damped).
pub fn add_tasks(ctrl: &mut Controller, names: &TaskNames<'_>, frame: &str, tg: Target, orientation: Reference<Se3Sample>, kp: f64, level: i32) -> Result<(), TaskError> {
    let mut it = Interpolation::new(names.position, frame, tg.position, tg.t_final);
    it.target_vel = tg.velocity;
    let orient = Se3::new(names.orientation, frame, SE3::identity(), Gains::critical(kp)).with_mask([false, false, false, true, true, true]).with_reference(orientation);
    ctrl.push_task(Box::new(it), level)?;
    ctrl.push_task(Box::new(orient), level)
}

/// Moves the swing tasks' target to `tg` and the sole's orientation reference.
pub fn steer(ctrl: &mut Controller, names: &TaskNames<'_>, tg: Target, orientation: Reference<Se3Sample>) -> Result<(), TaskError> {
    if let Some(it) = ctrl.task_mut(names.position)?.as_any_mut().and_then(|a| a.downcast_mut::<Interpolation>()) {
        it.target = tg.position;
        it.target_vel = tg.velocity;
        it.t_final = tg.t_final;
    }
    if let Some(se3) = ctrl.task_mut(names.orientation)?.as_any_mut().and_then(|a| a.downcast_mut::<Se3>()) {
        se3.reference = orientation;
    }
    Ok(())
}

/// Removes whichever of the swing tasks is in the controller; the names removed.
pub fn remove_tasks<'a>(ctrl: &mut Controller, names: &TaskNames<'a>) -> Result<Vec<&'a str>, TaskError> {
    let mut gone = Vec::with_capacity(2);
    for n in [names.position, names.orientation] {
        if ctrl.task_mut(n).is_ok() {
            ctrl.remove_task(n)?;
            gone.push(n);
        }
    }
    Ok(gone)
}


#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_stages_meet_above_the_middle() {
        let s = Step {
            from: Vector3::new(0.0, 0.1, 0.01),
            to: Vector3::new(0.2, 0.1, 0.03),
            yaw_from: 0.0,
            yaw_to: 0.2,
            t_lift: 1.0,
            t_land: 1.7,
            height: 0.05,
            lift: 0.0,
        };
        let a = s.target(1.1);
        assert!((a.position - Vector3::new(0.1, 0.1, 0.08)).norm() < 1e-12);
        assert!((a.t_final - 1.35).abs() < 1e-12 && a.velocity.z == 0.0 && a.velocity.x > 0.0);
        let b = s.target(1.4);
        assert_eq!(b.position, s.to);
        assert_eq!(b.velocity, Vector3::zeros());
        assert!((s.planned(1.0) - s.from).norm() < 1e-12 && (s.planned(1.7) - s.to).norm() < 1e-12);
        assert!((s.planned(1.35) - a.position).norm() < 1e-12);
        let o = s.orientation(1.7).sample(1.7);
        assert!((o.pos.rotation[(1, 0)] - 0.2f64.sin()).abs() < 1e-12);
    }
}
