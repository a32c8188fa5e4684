//! Dynamic retargeting (thesis §4.2): the geometric retargeting `q*(t)` of a recording
//! ((4.1)–(4.2), [`osid_imitation::retarget`]) tracked by the stack with dynamics and contacts.
//!
//! Built once at the start of the run: the clip is read, calibrated (4.4) at the robot's
//! standing pose and retargeted over the window. Each tick, before the solve:
//!
//! 1. the reference `q*(t)`: the retargeted frames interpolated at the clip time (blended from
//!    the initial posture over the first `blend` seconds, the last frame held after the window);
//! 2. the posture task's targets are `q*(t)`'s joints (the bottom of the stack);
//! 3. `q*(t)`'s points are moved by the translation of its support soles' centre onto the
//!    robot's (each centre moving between supports by minimum jerk): the recording's feet
//!    travel (05_02's pirouette ends 0.7 m from where it started) where the robot's stay; with
//!    `support_yaw`, also turned about it by the soles' heading difference (05_04 turns 180°);
//! 4. each followed SE(3) task (hands, free foot) aims at its frame's placement at `q*(t)`, so
//!    moved, plus its offset, with the finite-difference velocity as feed-forward;
//! 5. the CoM pattern: `q*(t)`'s CoM, so moved, clamped into a box around the robot's support
//!    centre, so that the CoM stays inside the support polygon; its height over the
//!    soles is `q*(t)`'s (so that the stack never asks for a fall: without it, a fast knee bend
//!    of the posture took both feet's forces to zero).
//!
//! With `servo`, the run is instead the kinematic replay: the plant gets a stiff joint servo's
//! torques `τ_j = k_p (q*_j − q_j) − k_d,j q̇_j` (a position-controlled robot's; the controller
//! still runs, for the log).
mod reference;
pub mod spec;

pub use spec::{ComPatternSpec, FollowSpec, ImitationSpec, ServoSpec, SupportChange};

use crate::build;
use crate::error::ScenarioError;
use crate::spec::Scenario;
use nalgebra::{Rotation3, Vector3};
use osid_rbd::spatial::{exp3, log3};
use osid_rbd::{Model, Motion, SE3};
use osid_tasks::tasks::{Com, Posture, Se3};
use osid_tasks::{Controller, Reference, Se3Sample};
use reference::Clip;
use std::sync::Arc;

/// A frame's position error against `q*(t)` over the clip (after the blend).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackedError {
    pub frame: String,
    pub rms: f64,
    pub max: f64,
}

/// What the dynamic retargeting reports: the geometric retargeting's frames and error, and the
/// tracked frames' errors in closed loop.
#[derive(Clone, Debug, Default)]
pub struct ImitationReport {
    pub frames: usize,
    pub retarget: Vec<osid_imitation::BodyError>,
    pub tracked: Vec<TrackedError>,
}

/// A followed task: its name, frame id, offset, ramp, the scale of `q*(t)`'s displacement if it
/// follows that only (relative), the last target (for the velocity), where the frame was when
/// the task appeared (the ramp's start) and where `q*(t)`'s was then.
struct Follow {
    task: String,
    frame: usize,
    offset: Vector3<f64>,
    ramp: f64,
    relative: Option<f64>,
    last: Option<SE3>,
    from: Option<(f64, SE3)>,
    origin: Vector3<f64>,
}

/// The support the CoM pattern is centred on: sole frames, and where the robot's are (their
/// centre and mean heading).
struct Support {
    frames: Vec<usize>,
    centre: Vector3<f64>,
    heading: f64,
}

/// Where `q*(t)`'s points go on the robot: `p ↦ R_z (p − c*) + c`, `c*` and `c` the support
/// centres (`q*(t)`'s and the robot's), `R_z` the turn of the support's heading (identity
/// without `support_yaw`), as `R_z p + shift` (`shift = c − R_z c*`).
#[derive(Clone, Copy)]
struct SupportMap {
    turn: Rotation3<f64>,
    shift: Vector3<f64>,
    robot: Vector3<f64>,
}

impl SupportMap {
    fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.turn * p + self.shift
    }
    fn placement(&self, m: &SE3) -> SE3 {
        SE3::new(self.turn.matrix() * m.rotation, self.point(&m.translation))
    }
}

/// `a` moved towards `b` by `w`, along the shorter way round.
fn turn_towards(a: f64, b: f64, w: f64) -> f64 {
    a + crate::heading::wrap(b - a) * w
}

/// The imitation stack of a session.
pub struct ImitationStack {
    model: Arc<Model>,
    clip: Clip,
    posture: String,
    /// `idx_q` of each posture joint, in the task's order.
    posture_q: Vec<usize>,
    follow: Vec<Follow>,
    com: Option<(String, [f64; 2])>,
    /// The initial support and the changes `(at, duration, support)`.
    support: Support,
    changes: Vec<(f64, f64, Support)>,
    servo: Option<ServoSpec>,
    actuated: Vec<(usize, usize)>,
    /// The servo's stiffness and damping per joint ([`servo_gains`]).
    gains: Vec<(f64, f64)>,
    /// `q*(t)`, the map of its support onto the robot's, whether it turns, and workspaces.
    q_ref: Vec<f64>,
    map: SupportMap,
    support_yaw: bool,
    data: osid_rbd::Data,
    measured: osid_rbd::Data,
    tracked: Vec<(usize, f64, f64)>,
    track_ticks: usize,
    dt: f64,
    report: ImitationReport,
}

impl ImitationStack {
    /// The stack of `sc`'s `[imitation]` at the initial state `q0`, checked against the
    /// controller's tasks and contacts.
    pub fn new(sc: &Scenario, model: &Arc<Model>, q0: &[f64], ctrl: &mut Controller) -> Result<Option<ImitationStack>, ScenarioError> {
        let Some(sp) = &sc.spec.imitation else { return Ok(None) };
        let spec = sp.get_ref();
        spec.validate().map_err(|m| sc.err_at(sp, m))?;
        let clip = Clip::retarget(sc, spec, model, q0)?;
        let posture_q = posture_joints(sc, spec, model, ctrl)?;
        let follow = spec.follow.iter().map(|f| followed(sc, model, ctrl, f)).collect::<Result<Vec<_>, ScenarioError>>()?;
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(model, &mut data, q0)?;
        let all: Vec<String> = sc.spec.contacts.iter().filter(|c| c.active).map(|c| c.name.get_ref().clone()).collect();
        let initial = support(sc, sp, model, &data, &all)?;
        let changes = spec.com_support.iter().map(|c| Ok((c.at, c.duration, support(sc, sp, model, &data, &c.contacts)?))).collect::<Result<Vec<_>, ScenarioError>>()?;
        let com = spec.com.as_ref().map(|c| (c.get_ref().task.clone(), c.get_ref().half));
        if let Some((name, _)) = &com {
            com_task(ctrl, name).map_err(|m| sc.err_at(sp, m))?;
        }
        let track = tracked_frames(sc, sp, model, &follow, &spec.track)?;
        let report = ImitationReport { frames: clip.len(), retarget: clip.bodies.clone(), tracked: vec![] };
        let actuated = actuated(model);
        let dt = *sc.spec.dt.get_ref();
        let gains = match &spec.servo {
            Some(s) => servo_table(sc, s, model, q0, &actuated, dt)?,
            None => vec![],
        };
        Ok(Some(ImitationStack {
            q_ref: q0.to_vec(),
            map: SupportMap { turn: Rotation3::identity(), shift: Vector3::zeros(), robot: Vector3::zeros() },
            support_yaw: spec.support_yaw,
            measured: model.create_data(),
            model: model.clone(),
            clip,
            posture: spec.posture.get_ref().clone(),
            posture_q,
            follow,
            com,
            support: initial,
            changes,
            servo: spec.servo.as_ref().map(|s| *s.get_ref()),
            actuated,
            gains,
            data,
            tracked: track.into_iter().map(|f| (f, 0.0, 0.0)).collect(),
            track_ticks: 0,
            dt,
            report,
        }))
    }

    /// `q*(t)` (valid after [`ImitationStack::tick`]).
    pub fn reference(&self) -> &[f64] {
        &self.q_ref
    }

    /// The walking commands of `walk = true`: from the end of the blend to the end of the window,
    /// every `period` seconds, `q*(t)`'s base velocity over the next period (its displacement
    /// and turn, in its frame at the period's middle heading); then a stop. Only commands
    /// before `duration` are kept.
    pub fn walking_commands(&mut self, period: f64, duration: f64) -> Result<Vec<crate::walk::CommandSpec>, ScenarioError> {
        let (end, blend, mut q) = (self.clip.end(), self.clip.blend, self.q_ref.clone());
        let mut base = |t: f64| -> Result<(Vector3<f64>, f64), ScenarioError> {
            self.clip.sample(&self.model, t, &mut q)?;
            let r = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[6], q[3], q[4], q[5]));
            Ok((Vector3::new(q[0], q[1], 0.0), crate::heading::yaw(r.to_rotation_matrix().matrix())))
        };
        let mut out = vec![];
        let mut a = blend;
        while a < end - 1e-9 && a < duration {
            let b = (a + period).min(end);
            let ((pa, ya), (pb, yb)) = (base(a)?, base(b)?);
            let turn = turn_towards(ya, yb, 1.0) - ya;
            let v = Rotation3::from_axis_angle(&Vector3::z_axis(), -(ya + 0.5 * turn)) * (pb - pa) / (b - a);
            out.push(crate::walk::CommandSpec { at: a, vx: v.x, vy: v.y, wz: turn / (b - a) });
            a = b;
        }
        if end < duration {
            out.push(crate::walk::CommandSpec { at: end, vx: 0.0, vy: 0.0, wz: 0.0 });
        }
        Ok(out)
    }

    /// Frame `frame`'s position at `q*(t)`, moved with the support (what a followed task aims
    /// at, without its offset; valid after [`ImitationStack::tick`]).
    pub fn target(&self, frame: usize) -> Vector3<f64> {
        self.map.point(&osid_rbd::frame_placement(&self.model, &self.data, frame).translation)
    }

    /// Before the solve: the reference at `t`, the posture, followed and CoM targets (the
    /// measured `q` for the followed tasks' ramps); the tracked frames' errors at `q`.
    pub fn tick(&mut self, ctrl: &mut Controller, t: f64, q: &[f64]) -> Result<(), ScenarioError> {
        self.clip.sample(&self.model, t, &mut self.q_ref)?;
        osid_rbd::forward_kinematics(&self.model, &mut self.data, &self.q_ref)?;
        osid_rbd::forward_kinematics(&self.model, &mut self.measured, q)?;
        self.map = self.support_map(t);
        self.set_posture(ctrl)?;
        self.set_follow(ctrl, t);
        self.set_com(ctrl)?;
        if t >= self.clip.blend {
            self.accumulate();
        }
        Ok(())
    }

    fn set_posture(&self, ctrl: &mut Controller) -> Result<(), ScenarioError> {
        let task = ctrl.task_mut(&self.posture)?;
        let Some(p) = task.as_any_mut().and_then(|a| a.downcast_mut::<Posture>()) else { return Ok(()) };
        for (x, &iq) in p.target.iter_mut().zip(&self.posture_q) {
            *x = self.q_ref[iq];
        }
        Ok(())
    }

    /// Each followed task that exists aims at its frame at `q*(t)` plus the offset, reached over
    /// `ramp` seconds (minimum jerk) from where the frame was when the task appeared; a relative
    /// one at where the frame was then plus `q*(t)`'s displacement since, scaled. The velocity
    /// is the difference from the last tick's target.
    fn set_follow(&mut self, ctrl: &mut Controller, t: f64) {
        for f in &mut self.follow {
            if ctrl.task_mut(&f.task).is_err() {
                (f.last, f.from) = (None, None);
                continue;
            }
            let m = self.map.placement(&osid_rbd::frame_placement(&self.model, &self.data, f.frame));
            let followed = m.translation;
            if f.from.is_none() {
                (f.from, f.origin) = (Some((t, osid_rbd::frame_placement(&self.model, &self.measured, f.frame))), followed);
            }
            let start = f.from.unwrap();
            let Some(se3) = ctrl.task_mut(&f.task).ok().and_then(|task| task.as_any_mut()).and_then(|a| a.downcast_mut::<Se3>()) else { continue };
            let at = match f.relative {
                Some(k) => start.1.translation + (followed - f.origin) * k,
                None => followed,
            };
            let pos = ramped(start, SE3::new(m.rotation, at + f.offset), t, f.ramp);
            let vel = match f.last {
                Some(l) => Motion::new((pos.translation - l.translation) / self.dt, log3(&(pos.rotation * l.rotation.transpose())) / self.dt),
                None => Motion::zero(),
            };
            se3.reference = Reference::Constant(Se3Sample { pos, vel, acc: Motion::zero() });
            f.last = Some(pos);
        }
    }

    /// The support map at `t`: the centres (and headings) of `q*(t)`'s soles and of the
    /// robot's (at the initial kinematics), each moving to the next support by minimum jerk.
    fn support_map(&self, t: f64) -> SupportMap {
        let (mut human, mut robot) = (self.centre_at(&self.support.frames), self.support.centre);
        let yaw = self.support_yaw;
        let (mut human_yaw, mut robot_yaw) = (if yaw { self.heading_at(&self.support.frames) } else { 0.0 }, self.support.heading);
        for (at, duration, s) in &self.changes {
            let (w, _, _) = osid_tasks::min_jerk(t, *at, *duration);
            if w > 0.0 {
                human += (self.centre_at(&s.frames) - human) * w;
                robot += (s.centre - robot) * w;
                if yaw {
                    human_yaw = turn_towards(human_yaw, self.heading_at(&s.frames), w);
                    robot_yaw = turn_towards(robot_yaw, s.heading, w);
                }
            }
        }
        let turn = if yaw { Rotation3::from_axis_angle(&Vector3::z_axis(), turn_towards(human_yaw, robot_yaw, 1.0) - human_yaw) } else { Rotation3::identity() };
        SupportMap { turn, shift: robot - turn * human, robot }
    }

    /// The CoM pattern: `c*(t) − centre*(t) + centre`, x and y clamped into `centre ± box`
    /// (the task's mask selects the axes it holds; z is the height of `q*(t)`'s CoM above its soles).
    fn set_com(&mut self, ctrl: &mut Controller) -> Result<(), ScenarioError> {
        let Some((name, half)) = &self.com else { return Ok(()) };
        let robot = self.map.robot;
        let c = self.map.point(&osid_rbd::center_of_mass(&self.model, &mut self.data, &self.q_ref, None, None)?);
        let target = [c.x.clamp(robot.x - half[0], robot.x + half[0]), c.y.clamp(robot.y - half[1], robot.y + half[1]), c.z];
        let com = com_task(ctrl, name).map_err(ScenarioError::Other)?;
        if let Reference::Constant(s) = &mut com.reference {
            s.pos.as_mut_slice().copy_from_slice(&target);
        }
        Ok(())
    }

    /// The mean of sole frames at `q*(t)` (the data holds its kinematics).
    fn centre_at(&self, frames: &[usize]) -> Vector3<f64> {
        let sum: Vector3<f64> = frames.iter().map(|&f| osid_rbd::frame_placement(&self.model, &self.data, f).translation).sum();
        sum / frames.len().max(1) as f64
    }

    /// The mean heading of sole frames at `q*(t)`.
    fn heading_at(&self, frames: &[usize]) -> f64 {
        mean_heading(frames.iter().map(|&f| osid_rbd::frame_placement(&self.model, &self.data, f)))
    }

    /// Adds each tracked frame's position error at the measured `q` against `q*(t)`'s (moved
    /// with the support centre).
    fn accumulate(&mut self) {
        for (f, sum2, max) in &mut self.tracked {
            let target = self.map.point(&osid_rbd::frame_placement(&self.model, &self.data, *f).translation);
            let e = (osid_rbd::frame_placement(&self.model, &self.measured, *f).translation - target).norm();
            *sum2 += e * e;
            *max = max.max(e);
        }
        self.track_ticks += 1;
    }

    /// The kinematic replay's torques, if the scenario asks for it: `τ_j = k_p (q*_j − q_j) −
    /// k_d,j q̇_j` on the actuated joints (the reference of this tick's [`ImitationStack::tick`]).
    pub fn servo(&self, q: &[f64], v: &[f64], tau: &mut [f64]) -> bool {
        if self.servo.is_none() {
            return false;
        }
        for (k, &(iq, iv)) in self.actuated.iter().enumerate() {
            let (kp, kd) = self.gains[k];
            tau[k] = kp * (self.q_ref[iq] - q[iq]) - kd * v[iv];
        }
        true
    }

    /// The report, with the tracked frames' errors.
    pub fn report(&self) -> ImitationReport {
        let n = self.track_ticks.max(1) as f64;
        let tracked = self.tracked.iter().map(|&(f, s, m)| TrackedError { frame: self.model.frames[f].name.clone(), rms: (s / n).sqrt(), max: m }).collect();
        ImitationReport { tracked, ..self.report.clone() }
    }
}

/// `from ⊕ w (to ⊖ from)` with the minimum-jerk `w(t)` of a ramp that started at `from.0`.
fn ramped(from: (f64, SE3), to: SE3, t: f64, ramp: f64) -> SE3 {
    let (w, _, _) = osid_tasks::min_jerk(t, from.0, ramp);
    if w >= 1.0 {
        return to;
    }
    let a = from.1;
    let r = a.rotation * exp3(&(log3(&(a.rotation.transpose() * to.rotation)) * w));
    SE3::new(r, a.translation + (to.translation - a.translation) * w)
}

/// `[imitation] walk = true`: the `[walking]` section's command timeline from the recording
/// ([`ImitationStack::walking_commands`], one command per step duration).
pub fn walk_from_recording(sc: &mut Scenario, stack: Option<&mut ImitationStack>, duration: f64) -> Result<(), ScenarioError> {
    let (Some(sp), Some(stack)) = (&sc.spec.imitation, stack) else { return Ok(()) };
    if !sp.get_ref().walk {
        return Ok(());
    }
    let Some(w) = &sc.spec.walking else {
        return Err(sc.err_at(sp, "imitation.walk needs a [walking] section (its feet, tasks and gait)"));
    };
    if !w.get_ref().commands.is_empty() {
        return Err(sc.err_at(w, "walking.commands: with imitation.walk the commands come from the recording; give none"));
    }
    let commands = stack.walking_commands(w.get_ref().step_duration, duration)?;
    if let Some(w) = &mut sc.spec.walking {
        w.get_mut().commands = commands;
    }
    Ok(())
}

/// A followed task, checked: its task exists (or the timeline adds it), its frame does.
fn followed(sc: &Scenario, model: &Model, ctrl: &mut Controller, f: &FollowSpec) -> Result<Follow, ScenarioError> {
    check_task_named(sc, ctrl, &f.task)?;
    if !(f.ramp.is_finite() && f.ramp >= 0.0) {
        return Err(sc.err_at(&f.task, format!("imitation.follow: ramp {} must be finite and ≥ 0", f.ramp)));
    }
    if !(f.scale.is_finite() && (f.relative || f.scale == 1.0)) {
        return Err(sc.err_at(&f.task, format!("imitation.follow: scale {} needs `relative = true` and must be finite", f.scale)));
    }
    let frame = build::frame_id(sc, model, &f.frame)?;
    Ok(Follow { task: f.task.get_ref().clone(), frame, offset: Vector3::from(f.offset), ramp: f.ramp, relative: f.relative.then_some(f.scale), last: None, from: None, origin: Vector3::zeros() })
}

/// The servo's gains per actuated joint, from each joint's apparent inertia at `q0` (everything
/// else free: `1 / (M⁻¹)_jj`).
fn servo_table(sc: &Scenario, s: &toml::Spanned<ServoSpec>, model: &Model, q0: &[f64], actuated: &[(usize, usize)], dt: f64) -> Result<Vec<(f64, f64)>, ScenarioError> {
    let mut data = model.create_data();
    let minv = osid_rbd::crba(model, &mut data, q0)?.clone().try_inverse().ok_or_else(|| sc.err_at(s, "imitation.servo: singular mass matrix"))?;
    Ok(actuated.iter().map(|&(_, iv)| servo_gains(*s.get_ref(), 1.0 / minv[(iv, iv)], dt)).collect())
}

/// A joint's servo gains from its apparent inertia `I_j = 1 / (M⁻¹)_jj`: `k_p` capped at
/// `0.1 I_j / dt²` (the joint's own period at least 20 control periods, so that the plant's
/// step stays stable on the light wrist and hand joints), `k_d = 2 ζ √(k_p I_j)`.
fn servo_gains(s: ServoSpec, inertia: f64, dt: f64) -> (f64, f64) {
    let kp = s.kp.min(0.1 * inertia / (dt * dt));
    (kp, 2.0 * s.damping * (kp * inertia).sqrt())
}

/// The `idx_q` of the posture task's joints (the task must exist and be a posture).
fn posture_joints(sc: &Scenario, spec: &ImitationSpec, model: &Model, ctrl: &mut Controller) -> Result<Vec<usize>, ScenarioError> {
    let name = &spec.posture;
    let task = ctrl.task_mut(name.get_ref()).map_err(|_| sc.err_at(name, format!("imitation.posture: no task `{}` in [[tasks]]", name.get_ref())))?;
    let p = task.as_any_mut().and_then(|a| a.downcast_mut::<Posture>()).ok_or_else(|| sc.err_at(name, format!("imitation.posture: `{}` is not a posture task", name.get_ref())))?;
    p.joints().iter().map(|j| model.joint_id(j).map(|id| model.idx_q[id]).map_err(ScenarioError::from)).collect()
}

/// The followed frames, then the other `track` ones.
fn tracked_frames<T>(sc: &Scenario, at: &toml::Spanned<T>, model: &Model, follow: &[Follow], names: &[String]) -> Result<Vec<usize>, ScenarioError> {
    let mut track: Vec<usize> = follow.iter().map(|f| f.frame).collect();
    for t in names {
        let id = model.frame_id(t).map_err(|_| sc.err_at(at, format!("imitation.track: unknown frame `{t}`")))?;
        if !track.contains(&id) {
            track.push(id);
        }
    }
    Ok(track)
}

/// A followed task must be in `[[tasks]]` or added by the timeline.
fn check_task_named(sc: &Scenario, ctrl: &mut Controller, name: &toml::Spanned<String>) -> Result<(), ScenarioError> {
    let later = sc.spec.timeline.iter().flat_map(|s| &s.add_task).any(|t| t.name.get_ref() == name.get_ref());
    if ctrl.task_mut(name.get_ref()).is_ok() || later {
        return Ok(());
    }
    Err(sc.err_at(name, format!("imitation.follow: no task `{}` in [[tasks]] or added by the timeline", name.get_ref())))
}

/// The CoM task, with a constant reference.
fn com_task<'c>(ctrl: &'c mut Controller, name: &str) -> Result<&'c mut Com, String> {
    let task = ctrl.task_mut(name).map_err(|_| format!("imitation.com: no task `{name}`"))?;
    let com = task.as_any_mut().and_then(|a| a.downcast_mut::<Com>()).ok_or_else(|| format!("imitation.com: `{name}` is not a com task"))?;
    if !matches!(com.reference, Reference::Constant(_)) {
        return Err(format!("imitation.com: `{name}` must have a constant target (no duration)"));
    }
    Ok(com)
}

/// The sole frames of named contacts and their centre at the initial kinematics.
fn support<T>(sc: &Scenario, at: &toml::Spanned<T>, model: &Model, data: &osid_rbd::Data, names: &[String]) -> Result<Support, ScenarioError> {
    let mut frames = Vec::new();
    for n in names {
        let c = sc.spec.contacts.iter().find(|c| c.name.get_ref() == n).ok_or_else(|| sc.err_at(at, format!("imitation: no contact `{n}` in [[contacts]]")))?;
        frames.push(build::frame_id(sc, model, &c.frame)?);
    }
    if frames.is_empty() {
        return Err(sc.err_at(at, "imitation: the CoM pattern needs at least one active contact"));
    }
    let centre = frames.iter().map(|&f| osid_rbd::frame_placement(model, data, f).translation).sum::<Vector3<f64>>() / frames.len() as f64;
    let heading = mean_heading(frames.iter().map(|&f| osid_rbd::frame_placement(model, data, f)));
    Ok(Support { frames, centre, heading })
}

/// The circular mean of the soles' headings.
fn mean_heading(soles: impl Iterator<Item = SE3>) -> f64 {
    let (s, c) = soles.map(|m| crate::heading::yaw(&m.rotation)).fold((0.0, 0.0), |(s, c), a| (s + a.sin(), c + a.cos()));
    s.atan2(c)
}

/// The actuated one-coordinate joints: (idx_q, idx_v), in τ's order.
fn actuated(model: &Model) -> Vec<(usize, usize)> {
    let first = if model.has_free_flyer { 2 } else { 1 };
    (first..model.njoints).filter(|&j| model.nvs[j] == 1).map(|j| (model.idx_q[j], model.idx_v[j])).collect()
}
