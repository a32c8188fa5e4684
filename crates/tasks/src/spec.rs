//! One vocabulary for every task: [`TaskSpec`], a serde-tagged description (`type = "se3"`, …)
//! that scenario files deserialize directly, the Python task classes construct (their keyword
//! arguments are these fields), and Rust users may build or skip for the task builders.
//!
//! Field names, defaults and errors are the same in all three front ends:
//!
//! * gains are `kp` and `kv` (the thesis's `K_p`, `K_v` of (3.50)); `kv` omitted is `2√kp`
//!   (critical damping);
//! * a target that is omitted is the task's value at the state it starts from (`position`,
//!   `rpy`, a posture's joints), `offset` is added to that value; building such a task needs the
//!   start state ([`Start`]);
//! * masks name components: `x y z rx ry rz` (SE(3), world axes or, `local = true`, the frame's
//!   own), `x y z` (CoM, angular momentum);
//! * `duration` (SE(3), gaze with a point) moves the target along a minimum-jerk path from the
//!   start value; interpolation tasks (3.65) reach their target `duration` seconds after the
//!   start.
//!
//! [`TaskSpec::validate`] checks what needs no model; [`TaskSpec::build`] checks the rest
//! (frames, joints) and returns the task. An invalid field is a [`TaskError::InvalidField`]
//! naming it, so that a scenario file can point at its line.
use crate::error::TaskError;
use crate::reference::{Gains, Reference, Sample, Se3Sample, min_jerk};
use crate::task::Task;
use crate::tasks as tk;
use nalgebra::{DVector, Matrix3, Rotation3, Vector2, Vector3};
use osid_rbd::spatial::{exp3, log3};
use osid_rbd::{Data, Model, Motion, SE3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Every task type, by its `type` name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum TaskSpec {
    Se3(Se3Spec),
    Com(ComSpec),
    AngularMomentum(AngularMomentumSpec),
    Posture(PostureSpec),
    Gaze(GazeSpec),
    Interpolation(InterpolationSpec),
    CapturePoint(CapturePointSpec),
    JointPositionLimits(JointPositionLimitsSpec),
    JointVelocityLimits(JointVelocityLimitsSpec),
    TorqueLimits(TorqueLimitsSpec),
    TorqueRegularization(TorqueRegularizationSpec),
    ForceRegularization(ForceRegularizationSpec),
    ForceRate(ForceRateSpec),
    Cop(CopSpec),
    NormalForce(NormalForceSpec),
    SelfCollision(SelfCollisionSpec),
}

/// The state a task starts from: it gives the omitted targets, the origin of `offset`, and the
/// start of a `duration`.
#[derive(Clone, Copy, Debug)]
pub struct Start<'a> {
    pub q: &'a [f64],
    pub t: f64,
}

fn default_kp() -> f64 {
    10.0
}
fn default_com_kp() -> f64 {
    20.0
}
fn one() -> f64 {
    1.0
}
fn gravity() -> f64 {
    9.81
}
fn threshold() -> f64 {
    0.02
}
fn min_distance() -> f64 {
    0.01
}
fn influence() -> f64 {
    0.1
}
fn self_collision_kp() -> f64 {
    400.0
}
fn hops() -> usize {
    3
}
fn max_rows() -> usize {
    48
}

/// SE(3) placement of a frame (3.51), with a selection mask (4.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Se3Spec {
    pub name: String,
    pub frame: String,
    /// Target position (world, m); omitted: the frame's start position (plus `offset`).
    pub position: Option<[f64; 3]>,
    pub offset: Option<[f64; 3]>,
    /// Target orientation as roll, pitch, yaw (rad, world) or as a rotation matrix (rows);
    /// omitted: the frame's start orientation.
    pub rpy: Option<[f64; 3]>,
    pub rotation: Option<[[f64; 3]; 3]>,
    /// Components held: any of `x y z rx ry rz`; omitted: all six.
    pub mask: Option<Vec<String>>,
    /// Rows and mask in the frame's own axes instead of the world's.
    #[serde(default)]
    pub local: bool,
    #[serde(default = "default_kp")]
    pub kp: f64,
    pub kv: Option<f64>,
    /// Reach the target along a minimum-jerk path (line, geodesic) over this many seconds.
    pub duration: Option<f64>,
}

/// CoM position (3.52).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComSpec {
    pub name: String,
    /// Target (world, m); omitted: the start CoM (plus `offset`).
    pub position: Option<[f64; 3]>,
    pub offset: Option<[f64; 3]>,
    /// Any of `x y z`; omitted: all three.
    pub mask: Option<Vec<String>>,
    #[serde(default = "default_com_kp")]
    pub kp: f64,
    pub kv: Option<f64>,
}

/// Centroidal angular momentum `L` about the CoM: `L̇* = −kp (L − target)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AngularMomentumSpec {
    pub name: String,
    /// Target momentum (world axes, kg·m²/s); omitted: zero.
    #[serde(default)]
    pub target: [f64; 3],
    pub mask: Option<Vec<String>>,
    #[serde(default = "default_kp")]
    pub kp: f64,
}

/// Joint angles, as a full vector (in the order of the task's joints) or by joint name (the
/// others keep their start value).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JointValues {
    Vector(Vec<f64>),
    ByName(BTreeMap<String, f64>),
}

/// A gain for every joint, or one per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    All(f64),
    Each(Vec<f64>),
}

/// Posture of the actuated joints (3.53)–(3.54).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostureSpec {
    pub name: String,
    /// Joints held: names, or prefixes ending in `*` (`"LARM_*"`); omitted: all actuated.
    pub joints: Option<Vec<String>>,
    /// Targets; omitted joints (or all): their start value.
    pub target: Option<JointValues>,
    #[serde(default = "default_posture_kp")]
    pub kp: PerJoint,
    pub kv: Option<PerJoint>,
}

fn default_posture_kp() -> PerJoint {
    PerJoint::All(10.0)
}

/// Gaze (3.55): a camera frame looks at a world point or keeps a frame at the image
/// centre.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GazeSpec {
    pub name: String,
    /// The camera frame.
    pub frame: String,
    pub point: Option<[f64; 3]>,
    /// With `point`: the target starts on the optical axis and turns to `point` (minimum jerk).
    pub duration: Option<f64>,
    pub follow: Option<String>,
    /// Where the point should appear (normalized image coordinates); omitted: the centre.
    pub image_target: Option<[f64; 2]>,
    #[serde(default = "default_kp")]
    pub kp: f64,
    pub kv: Option<f64>,
}

/// A frame's position by the interpolation of (3.65), reaching `position` `duration` s after
/// the start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InterpolationSpec {
    pub name: String,
    pub frame: String,
    pub position: Option<[f64; 3]>,
    pub offset: Option<[f64; 3]>,
    pub duration: f64,
    /// Velocity at arrival (world, m/s); omitted: zero.
    pub target_velocity: Option<[f64; 3]>,
    /// Distance (m) under which the task holds the target.
    #[serde(default = "threshold")]
    pub threshold: f64,
}

/// Capture point (3.66)–(3.68) inside a box (`lo`, `hi`) or a convex polygon (`vertices`,
/// counter-clockwise); `point = "com"` bounds the CoM's ground projection instead.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CapturePointSpec {
    pub name: String,
    /// `capture_point` (default) or `com`.
    #[serde(default)]
    pub point: BoundedPoint,
    pub lo: Option<[f64; 2]>,
    pub hi: Option<[f64; 2]>,
    pub vertices: Option<Vec<[f64; 2]>>,
    /// Preview Δt (s); omitted: the control period.
    pub preview: Option<f64>,
    #[serde(default = "gravity")]
    pub gravity: f64,
}

/// The point a `capture_point` task bounds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundedPoint {
    #[default]
    CapturePoint,
    Com,
}

/// Joint position limits by the braking bound (3.58).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointPositionLimitsSpec {
    pub name: String,
    /// Keep this far (rad or m) inside every limit.
    #[serde(default)]
    pub margin: f64,
    /// Preview horizon Δt (s) of the braking bound; omitted: 10 control periods.
    pub preview: Option<f64>,
    /// Damping ratio ζ of the braking bound (1: critically damped).
    #[serde(default = "one")]
    pub damping_ratio: f64,
}

/// Joint velocity limits (3.59)–(3.60).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointVelocityLimitsSpec {
    pub name: String,
    /// Horizon (s); omitted: the control period.
    pub horizon: Option<f64>,
    /// Fraction of the model's velocity limits.
    #[serde(default = "one")]
    pub scale: f64,
}

/// Actuated torques within the model's limits (3.61).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueLimitsSpec {
    pub name: String,
    #[serde(default = "one")]
    pub scale: f64,
}

/// `τ = reference` in least squares (omitted: zero).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueRegularizationSpec {
    pub name: String,
    pub reference: Option<Vec<f64>>,
}

/// Contact forces to zero in least squares (the named contacts; omitted: all).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceRegularizationSpec {
    pub name: String,
    #[serde(default)]
    pub contacts: Vec<String>,
}

/// Each named contact's resultant within `max_rate · dt` of the last tick's (N/s, per axis).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceRateSpec {
    pub name: String,
    pub max_rate: f64,
    #[serde(default)]
    pub contacts: Vec<String>,
}

/// A contact's centre of pressure at a world point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CopSpec {
    pub name: String,
    pub contact: String,
    pub target: [f64; 3],
}

/// A contact's total normal force (N).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalForceSpec {
    pub name: String,
    pub contact: String,
    pub target: f64,
}

/// The robot's collision shapes kept `min_distance` apart: a damped bound on each near pair's
/// distance (thesis §3.4's task inequalities on a distance function).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelfCollisionSpec {
    pub name: String,
    /// Safety distance `d_s` (m).
    #[serde(default = "min_distance")]
    pub min_distance: f64,
    /// Pairs closer than this (m) are bounded.
    #[serde(default = "influence")]
    pub influence: f64,
    /// Stiffness of the bound (1/s²).
    #[serde(default = "self_collision_kp")]
    pub kp: f64,
    /// Damping ratio ζ of the bound (`kv = 2ζ√kp`; 1, critically damped, does not overshoot
    /// onto `min_distance` at approach speeds up to 1.8 m/s from the default influence).
    #[serde(default = "one")]
    pub damping_ratio: f64,
    /// Links at most this many joints apart along the tree are not paired.
    #[serde(default = "hops")]
    pub hops: usize,
    /// Points bounded per tick at most (the closest).
    #[serde(default = "max_rows")]
    pub max_rows: usize,
    /// Link pairs left out, as names or prefixes ending in `*` (e.g. `[["LLEG_*", "RLEG_*"]]`
    /// for feet that stand as contacts all along).
    #[serde(default)]
    pub exclude: Vec<[String; 2]>,
}

/// The type names, in the order of [`TaskSpec`]'s variants.
pub const TASK_TYPES: &[&str] = &[
    "se3",
    "com",
    "angular_momentum",
    "posture",
    "gaze",
    "interpolation",
    "capture_point",
    "joint_position_limits",
    "joint_velocity_limits",
    "torque_limits",
    "torque_regularization",
    "force_regularization",
    "force_rate",
    "cop",
    "normal_force",
    "self_collision",
];

const SE3_AXES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];
const XYZ: [&str; 3] = ["x", "y", "z"];

fn invalid(task: &str, field: &str, reason: impl Into<String>) -> TaskError {
    TaskError::InvalidField { task: task.into(), field: field.into(), reason: reason.into() }
}

/// A selection mask from component names (`None`: all selected).
fn mask<const N: usize>(task: &str, names: &Option<Vec<String>>, axes: [&str; N]) -> Result<[bool; N], TaskError> {
    let Some(names) = names else { return Ok([true; N]) };
    let mut m = [false; N];
    for n in names {
        let k = axes.iter().position(|a| a == n).ok_or_else(|| invalid(task, "mask", format!("unknown component `{n}` (expected {})", axes.join(", "))))?;
        m[k] = true;
    }
    if !m.iter().any(|b| *b) {
        return Err(invalid(task, "mask", "selects no component"));
    }
    Ok(m)
}

fn gains(kp: f64, kv: Option<f64>) -> Gains {
    match kv {
        Some(kv) => Gains::Fixed { kp, kv },
        None => Gains::critical(kp),
    }
}

fn check_gains(task: &str, kp: f64, kv: Option<f64>) -> Result<(), TaskError> {
    if !(kp.is_finite() && kp >= 0.0) {
        return Err(invalid(task, "kp", format!("must be finite and ≥ 0, got {kp}")));
    }
    match kv {
        Some(kv) if !(kv.is_finite() && kv >= 0.0) => Err(invalid(task, "kv", format!("must be finite and ≥ 0, got {kv}"))),
        _ => Ok(()),
    }
}

fn finite(task: &str, field: &str, v: &[f64]) -> Result<(), TaskError> {
    match v.iter().all(|x| x.is_finite()) {
        true => Ok(()),
        false => Err(invalid(task, field, "non-finite value")),
    }
}

fn positive(task: &str, field: &str, v: Option<f64>) -> Result<(), TaskError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(invalid(task, field, format!("must be a positive number, got {x}"))),
        _ => Ok(()),
    }
}

/// Target position: `position`, else the start value plus `offset`, else the start value.
fn target3(position: Option<[f64; 3]>, offset: Option<[f64; 3]>, start: Vector3<f64>) -> Vector3<f64> {
    match (position, offset) {
        (Some(p), _) => Vector3::from(p),
        (None, Some(o)) => start + Vector3::from(o),
        (None, None) => start,
    }
}

/// The rotation of roll, pitch, yaw (world axes: `Rz(yaw) Ry(pitch) Rx(roll)`).
pub fn rpy_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner()
}

/// A minimum-jerk path from `from` to `to` over `[t0, t0 + duration]`: the position along the
/// straight line, the orientation along the geodesic `R(s) = exp(s w) R₀`, `w = log(R₁ R₀ᵀ)`
/// (world axes, so `ω = ṡ w` and `ω̇ = s̈ w`, the convention of the SE(3) task's error
/// `log(R R*ᵀ)`). The reference velocity and acceleration are zero at both ends.
pub fn min_jerk_pose(from: SE3, to: SE3, t0: f64, duration: f64) -> Reference<Se3Sample> {
    let d = to.translation - from.translation;
    let w = log3(&(to.rotation * from.rotation.transpose()));
    Reference::Function(std::sync::Arc::new(move |t| {
        let (s, ds, dds) = min_jerk(t, t0, duration);
        let rot = if s >= 1.0 { to.rotation } else { exp3(&(w * s)) * from.rotation };
        Se3Sample { pos: SE3::new(rot, from.translation + d * s), vel: Motion::new(d * ds, w * ds), acc: Motion::new(d * dds, w * dds) }
    }))
}

/// A minimum-jerk line from `from` to `to` over `[t0, t0 + duration]` (e.g. a CoM target).
pub fn min_jerk_point(from: Vector3<f64>, to: Vector3<f64>, t0: f64, duration: f64) -> Reference<Sample> {
    let d = to - from;
    Reference::Function(std::sync::Arc::new(move |t| {
        let (s, ds, dds) = min_jerk(t, t0, duration);
        Sample {
            pos: DVector::from_column_slice((from + d * s).as_slice()),
            vel: DVector::from_column_slice((d * ds).as_slice()),
            acc: DVector::from_column_slice((d * dds).as_slice()),
        }
    }))
}

/// The kinematics of the start state, computed once per build.
struct StartState<'a> {
    model: &'a Model,
    data: Data,
    q: &'a [f64],
    t: f64,
}

impl<'a> StartState<'a> {
    fn new(model: &'a Model, start: Start<'a>) -> Result<Self, TaskError> {
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(model, &mut data, start.q)?;
        osid_rbd::update_frame_placements(model, &mut data);
        Ok(StartState { model, data, q: start.q, t: start.t })
    }
    fn placement(&self, frame: &str) -> Result<SE3, TaskError> {
        let f = self.model.frame_id(frame).map_err(|_| TaskError::UnknownFrame(frame.into()))?;
        Ok(osid_rbd::frame_placement(self.model, &self.data, f))
    }
    fn com(&mut self) -> Result<Vector3<f64>, TaskError> {
        Ok(osid_rbd::center_of_mass(self.model, &mut self.data, self.q, None, None)?)
    }
}

impl TaskSpec {
    /// The task's name.
    pub fn name(&self) -> &str {
        match self {
            TaskSpec::Se3(s) => &s.name,
            TaskSpec::Com(s) => &s.name,
            TaskSpec::AngularMomentum(s) => &s.name,
            TaskSpec::Posture(s) => &s.name,
            TaskSpec::Gaze(s) => &s.name,
            TaskSpec::Interpolation(s) => &s.name,
            TaskSpec::CapturePoint(s) => &s.name,
            TaskSpec::JointPositionLimits(s) => &s.name,
            TaskSpec::JointVelocityLimits(s) => &s.name,
            TaskSpec::TorqueLimits(s) => &s.name,
            TaskSpec::TorqueRegularization(s) => &s.name,
            TaskSpec::ForceRegularization(s) => &s.name,
            TaskSpec::ForceRate(s) => &s.name,
            TaskSpec::Cop(s) => &s.name,
            TaskSpec::NormalForce(s) => &s.name,
            TaskSpec::SelfCollision(s) => &s.name,
        }
    }

    /// The `type` name (one of [`TASK_TYPES`]).
    pub fn type_name(&self) -> &'static str {
        let k = match self {
            TaskSpec::Se3(_) => 0,
            TaskSpec::Com(_) => 1,
            TaskSpec::AngularMomentum(_) => 2,
            TaskSpec::Posture(_) => 3,
            TaskSpec::Gaze(_) => 4,
            TaskSpec::Interpolation(_) => 5,
            TaskSpec::CapturePoint(_) => 6,
            TaskSpec::JointPositionLimits(_) => 7,
            TaskSpec::JointVelocityLimits(_) => 8,
            TaskSpec::TorqueLimits(_) => 9,
            TaskSpec::TorqueRegularization(_) => 10,
            TaskSpec::ForceRegularization(_) => 11,
            TaskSpec::ForceRate(_) => 12,
            TaskSpec::Cop(_) => 13,
            TaskSpec::NormalForce(_) => 14,
            TaskSpec::SelfCollision(_) => 15,
        };
        TASK_TYPES[k]
    }

    /// The contacts the task names (force tasks), to check against the declared ones.
    pub fn contacts(&self) -> Vec<&str> {
        match self {
            TaskSpec::ForceRegularization(s) => s.contacts.iter().map(String::as_str).collect(),
            TaskSpec::ForceRate(s) => s.contacts.iter().map(String::as_str).collect(),
            TaskSpec::Cop(s) => vec![s.contact.as_str()],
            TaskSpec::NormalForce(s) => vec![s.contact.as_str()],
            _ => vec![],
        }
    }

    /// Whether [`build`](Self::build) needs the start state (a target taken from it, or a
    /// duration starting then).
    pub fn needs_start(&self) -> bool {
        match self {
            TaskSpec::Se3(s) => s.position.is_none() || (s.rpy.is_none() && s.rotation.is_none()) || s.duration.is_some(),
            TaskSpec::Com(s) => s.position.is_none(),
            TaskSpec::Posture(s) => !matches!(s.target, Some(JointValues::Vector(_))),
            TaskSpec::Gaze(s) => s.duration.is_some(),
            TaskSpec::Interpolation(_) | TaskSpec::SelfCollision(_) => true,
            _ => false,
        }
    }

    /// The checks that need no model: numbers in range, masks, exclusive fields.
    pub fn validate(&self) -> Result<(), TaskError> {
        let n = self.name();
        if n.is_empty() {
            return Err(invalid(n, "name", "a task needs a non-empty name"));
        }
        match self {
            TaskSpec::Se3(s) => s.validate(),
            TaskSpec::Com(s) => {
                mask(n, &s.mask, XYZ)?;
                check_gains(n, s.kp, s.kv)?;
                finite(n, "position", s.position.as_ref().map_or(&[][..], |a| &a[..]))?;
                finite(n, "offset", s.offset.as_ref().map_or(&[][..], |a| &a[..]))
            }
            TaskSpec::AngularMomentum(s) => {
                mask(n, &s.mask, XYZ)?;
                check_gains(n, s.kp, None)?;
                finite(n, "target", &s.target)
            }
            TaskSpec::Posture(s) => s.validate(),
            TaskSpec::Gaze(s) => s.validate(),
            TaskSpec::Interpolation(s) => {
                positive(n, "duration", Some(s.duration))?;
                positive(n, "threshold", Some(s.threshold))
            }
            TaskSpec::CapturePoint(s) => s.validate(),
            TaskSpec::JointPositionLimits(s) => {
                if !(s.margin.is_finite() && s.margin >= 0.0) {
                    return Err(invalid(n, "margin", format!("must be ≥ 0, got {}", s.margin)));
                }
                positive(n, "preview", s.preview)?;
                positive(n, "damping_ratio", Some(s.damping_ratio))
            }
            TaskSpec::JointVelocityLimits(s) => {
                positive(n, "horizon", s.horizon)?;
                positive(n, "scale", Some(s.scale))
            }
            TaskSpec::TorqueLimits(s) => positive(n, "scale", Some(s.scale)),
            TaskSpec::TorqueRegularization(s) => finite(n, "reference", s.reference.as_deref().unwrap_or(&[])),
            TaskSpec::ForceRegularization(_) => Ok(()),
            TaskSpec::ForceRate(s) => positive(n, "max_rate", Some(s.max_rate)),
            TaskSpec::Cop(s) => finite(n, "target", &s.target),
            TaskSpec::NormalForce(s) => finite(n, "target", &[s.target]),
            TaskSpec::SelfCollision(s) => s.validate(),
        }
    }

    /// Validates and builds the task. `start` is the state it starts from; it is needed when
    /// [`needs_start`](Self::needs_start) says so (an error naming the task otherwise).
    pub fn build(&self, model: &Model, start: Option<Start<'_>>) -> Result<Box<dyn Task>, TaskError> {
        self.validate()?;
        let mut st = match start {
            Some(s) => Some(StartState::new(model, s)?),
            None if self.needs_start() => {
                return Err(TaskError::InvalidTask {
                    task: self.name().into(),
                    reason: "its target (or duration) is relative to the start state: give the state it starts from".into(),
                });
            }
            None => None,
        };
        let n = self.name();
        Ok(match self {
            TaskSpec::Se3(s) => s.build(model, st.as_ref())?,
            TaskSpec::Com(s) => {
                let c0 = match st.as_mut() {
                    Some(st) => st.com()?,
                    None => Vector3::zeros(),
                };
                Box::new(tk::Com::new(n, target3(s.position, s.offset, c0), gains(s.kp, s.kv)).with_mask(mask(n, &s.mask, XYZ)?))
            }
            TaskSpec::AngularMomentum(s) => Box::new(tk::AngularMomentum::new(n, Vector3::from(s.target), s.kp).with_mask(mask(n, &s.mask, XYZ)?)),
            TaskSpec::Posture(s) => s.build(model, st.as_ref())?,
            TaskSpec::Gaze(s) => s.build(model, st.as_ref())?,
            TaskSpec::Interpolation(s) => {
                let st = st.as_ref().expect("needs_start");
                let p0 = st.placement(&s.frame)?.translation;
                let mut t = tk::Interpolation::new(n, &s.frame, target3(s.position, s.offset, p0), st.t + s.duration);
                t.target_vel = s.target_velocity.map(Vector3::from).unwrap_or_default();
                t.threshold = s.threshold;
                Box::new(t)
            }
            TaskSpec::CapturePoint(s) => s.build(n),
            TaskSpec::JointPositionLimits(s) => {
                let mut l = tk::JointPositionLimits::new(n);
                l.margin = s.margin;
                l.preview = s.preview;
                l.damping_ratio = s.damping_ratio;
                Box::new(l)
            }
            TaskSpec::JointVelocityLimits(s) => {
                let mut l = tk::JointVelocityLimits::new(n);
                l.horizon = s.horizon;
                l.scale = s.scale;
                Box::new(l)
            }
            TaskSpec::TorqueLimits(s) => {
                let mut l = tk::TorqueLimits::new(n);
                l.scale = s.scale;
                Box::new(l)
            }
            TaskSpec::TorqueRegularization(s) => {
                let mut r = tk::TorqueRegularization::new(n);
                r.reference = s.reference.clone().unwrap_or_default();
                Box::new(r)
            }
            TaskSpec::ForceRegularization(s) => {
                let mut r = tk::ForceRegularization::new(n);
                r.contacts = s.contacts.clone();
                Box::new(r)
            }
            TaskSpec::ForceRate(s) => {
                let mut r = tk::ForceRate::new(n, s.max_rate);
                r.contacts = s.contacts.clone();
                Box::new(r)
            }
            TaskSpec::Cop(s) => Box::new(tk::CopTask::new(n, &s.contact, Vector3::from(s.target))),
            TaskSpec::NormalForce(s) => Box::new(tk::NormalForceShare::new(n, &s.contact, s.target)),
            TaskSpec::SelfCollision(s) => s.build(model, st.as_ref().expect("needs_start").q)?,
        })
    }
}

impl Se3Spec {
    fn validate(&self) -> Result<(), TaskError> {
        let n = &self.name;
        mask(n, &self.mask, SE3_AXES)?;
        check_gains(n, self.kp, self.kv)?;
        if self.rpy.is_some() && self.rotation.is_some() {
            return Err(invalid(n, "rotation", "give `rpy` or `rotation`, not both"));
        }
        for (field, v) in [("position", self.position), ("offset", self.offset), ("rpy", self.rpy)] {
            finite(n, field, v.as_ref().map_or(&[][..], |a| &a[..]))?;
        }
        if let Some(r) = self.rotation {
            let m = Matrix3::from_fn(|i, j| r[i][j]);
            if !((m.transpose() * m - Matrix3::identity()).norm() < 1e-6 && (m.determinant() - 1.0).abs() < 1e-6) {
                return Err(invalid(n, "rotation", "not a rotation matrix (orthonormal, det +1, to 1e-6)"));
            }
        }
        positive(n, "duration", self.duration)
    }

    fn build(&self, model: &Model, st: Option<&StartState<'_>>) -> Result<Box<dyn Task>, TaskError> {
        let n = &self.name;
        model.frame_id(&self.frame).map_err(|_| TaskError::UnknownFrame(self.frame.clone()))?;
        let start = match st {
            Some(st) => st.placement(&self.frame)?,
            None => SE3::identity(),
        };
        let pos = target3(self.position, self.offset, start.translation);
        let rot = match (self.rpy, self.rotation) {
            (Some(rpy), _) => rpy_matrix(rpy),
            (None, Some(r)) => Matrix3::from_fn(|i, j| r[i][j]),
            (None, None) => start.rotation,
        };
        let axes = if self.local { tk::Se3Frame::Local } else { tk::Se3Frame::World };
        let task = tk::Se3::new(n, &self.frame, SE3::new(rot, pos), gains(self.kp, self.kv)).with_mask(mask(n, &self.mask, SE3_AXES)?).with_axes(axes);
        // With `duration`: a minimum-jerk path from the start pose, so that the reference starts
        // at the frame's pose with zero velocity and acceleration (no force step at the start).
        Ok(match (self.duration, st) {
            (Some(d), Some(st)) => Box::new(task.with_reference(min_jerk_pose(start, SE3::new(rot, pos), st.t, d))),
            _ => Box::new(task),
        })
    }
}

impl PostureSpec {
    fn validate(&self) -> Result<(), TaskError> {
        let n = &self.name;
        let gains = |field: &str, g: &PerJoint| -> Result<(), TaskError> {
            let v: &[f64] = match g {
                PerJoint::All(x) => std::slice::from_ref(x),
                PerJoint::Each(v) => v,
            };
            match v.iter().all(|x| x.is_finite() && *x >= 0.0) {
                true => Ok(()),
                false => Err(invalid(n, field, "gains must be finite and ≥ 0")),
            }
        };
        gains("kp", &self.kp)?;
        if let Some(kv) = &self.kv {
            gains("kv", kv)?;
        }
        match &self.target {
            Some(JointValues::Vector(v)) => finite(n, "target", v),
            Some(JointValues::ByName(m)) => finite(n, "target", &m.values().copied().collect::<Vec<_>>()),
            None => Ok(()),
        }
    }

    /// The held joints' indices among the actuated ones (patterns matched in the model's order).
    fn joint_indices(&self, names: &[String]) -> Result<Vec<usize>, TaskError> {
        let Some(pats) = &self.joints else { return Ok((0..names.len()).collect()) };
        let mut keep = vec![false; names.len()];
        for pat in pats {
            let hit: Vec<usize> = match pat.strip_suffix('*') {
                Some(pre) => (0..names.len()).filter(|&k| names[k].starts_with(pre)).collect(),
                None => (0..names.len()).filter(|&k| names[k] == *pat).collect(),
            };
            if hit.is_empty() {
                return Err(invalid(&self.name, "joints", format!("`{pat}` matches no actuated joint")));
            }
            hit.into_iter().for_each(|k| keep[k] = true);
        }
        Ok((0..names.len()).filter(|&k| keep[k]).collect())
    }

    fn expand(&self, field: &str, g: &PerJoint, n: usize) -> Result<Vec<f64>, TaskError> {
        match g {
            PerJoint::All(x) => Ok(vec![*x; n]),
            PerJoint::Each(v) if v.len() == n => Ok(v.clone()),
            PerJoint::Each(v) => Err(invalid(&self.name, field, format!("has {} values for {n} joints", v.len()))),
        }
    }

    fn build(&self, model: &Model, st: Option<&StartState<'_>>) -> Result<Box<dyn Task>, TaskError> {
        let names = model.actuated_joint_names();
        let idx = self.joint_indices(&names)?;
        let start_value = |k: usize| st.map_or(0.0, |st| st.q[model.idx_q[model.joint_id(&names[k]).unwrap_or(0)]]);
        let target: Vec<f64> = match &self.target {
            Some(JointValues::Vector(v)) if v.len() != idx.len() => {
                return Err(invalid(&self.name, "target", format!("has {} values for {} joints", v.len(), idx.len())));
            }
            Some(JointValues::Vector(v)) => v.clone(),
            Some(JointValues::ByName(m)) => {
                let mut t: Vec<f64> = idx.iter().map(|&k| start_value(k)).collect();
                for (jn, v) in m {
                    let k = idx.iter().position(|&k| names[k] == *jn).ok_or_else(|| invalid(&self.name, "target", format!("unknown joint `{jn}` (not among the task's actuated joints)")))?;
                    t[k] = *v;
                }
                t
            }
            None => idx.iter().map(|&k| start_value(k)).collect(),
        };
        let kp = self.expand("kp", &self.kp, idx.len())?;
        let kv = match &self.kv {
            Some(kv) => self.expand("kv", kv, idx.len())?,
            None => kp.iter().map(|k| 2.0 * k.sqrt()).collect(),
        };
        let joints = idx.iter().map(|&k| names[k].clone()).collect();
        Ok(Box::new(tk::Posture::new(&self.name, joints, target, kp, kv)))
    }
}

impl GazeSpec {
    fn validate(&self) -> Result<(), TaskError> {
        let n = &self.name;
        check_gains(n, self.kp, self.kv)?;
        match (&self.point, &self.follow) {
            (None, None) => return Err(invalid(n, "point", "a gaze task needs `point` or `follow`")),
            (Some(_), Some(_)) => return Err(invalid(n, "follow", "give `point` or `follow`, not both")),
            (Some(p), None) => finite(n, "point", p)?,
            (None, Some(_)) => {}
        }
        if self.duration.is_some() && self.point.is_none() {
            return Err(invalid(n, "duration", "a gaze `duration` moves a `point` target (not a `follow` frame)"));
        }
        finite(n, "image_target", self.image_target.as_ref().map_or(&[][..], |a| &a[..]))?;
        positive(n, "duration", self.duration)
    }

    fn build(&self, model: &Model, st: Option<&StartState<'_>>) -> Result<Box<dyn Task>, TaskError> {
        model.frame_id(&self.frame).map_err(|_| TaskError::UnknownFrame(self.frame.clone()))?;
        let g = gains(self.kp, self.kv);
        let mut task = match (&self.follow, self.point) {
            (Some(f), _) => {
                model.frame_id(f).map_err(|_| TaskError::UnknownFrame(f.clone()))?;
                tk::Gaze::following(&self.name, &self.frame, f, g)
            }
            (None, p) => tk::Gaze::new(&self.name, &self.frame, Vector3::from(p.unwrap_or_default()), g),
        };
        if let Some(it) = self.image_target {
            task.image_target = Vector2::from(it);
        }
        if let (Some(d), Some(p), Some(st)) = (self.duration, self.point, st) {
            task.turn_to(tk::GazeTurn::new(&st.placement(&self.frame)?, Vector3::from(p), st.t, d));
        }
        Ok(Box::new(task))
    }
}

/// The vertices turn counter-clockwise (positive area) with distinct consecutive vertices.
fn counter_clockwise(task: &str, v: &[[f64; 2]]) -> Result<(), TaskError> {
    let p: Vec<Vector2<f64>> = v.iter().map(|x| Vector2::from(*x)).collect();
    let n = p.len();
    let area2: f64 = (0..n).map(|i| p[i].perp(&p[(i + 1) % n])).sum();
    let scale = p.iter().map(|x| (x - p[0]).norm()).fold(0.0, f64::max);
    let distinct = (0..n).all(|i| (p[(i + 1) % n] - p[i]).norm() > 1e-12 * scale);
    match area2 > 1e-12 * scale * scale && distinct {
        true => Ok(()),
        false => Err(invalid(task, "vertices", "must turn counter-clockwise, with distinct consecutive vertices")),
    }
}

impl SelfCollisionSpec {
    fn validate(&self) -> Result<(), TaskError> {
        let n = &self.name;
        positive(n, "min_distance", Some(self.min_distance))?;
        positive(n, "kp", Some(self.kp))?;
        positive(n, "damping_ratio", Some(self.damping_ratio))?;
        if !(self.influence.is_finite() && self.influence > self.min_distance) {
            return Err(invalid(n, "influence", format!("must be finite and above min_distance ({}), got {}", self.min_distance, self.influence)));
        }
        if self.max_rows == 0 {
            return Err(invalid(n, "max_rows", "must be at least 1"));
        }
        Ok(())
    }

    /// The task, its pairs taken at `q0` (pairs touching there are left out); an `exclude`
    /// entry that matches no pair is an error naming it.
    fn build(&self, model: &Model, q0: &[f64]) -> Result<Box<dyn Task>, TaskError> {
        let n = &self.name;
        let mut t = tk::SelfCollision::new(n, model, q0, self.hops, self.min_distance, self.influence)?;
        t.kp = self.kp;
        t.damping_ratio = self.damping_ratio;
        t.max_rows = self.max_rows;
        for [a, b] in &self.exclude {
            if t.exclude(a, b) == 0 {
                return Err(invalid(n, "exclude", format!("[{a}, {b}] matches no pair of the task")));
            }
        }
        Ok(Box::new(t))
    }
}

impl CapturePointSpec {
    fn validate(&self) -> Result<(), TaskError> {
        let n = &self.name;
        match (self.lo, self.hi, &self.vertices) {
            (Some(lo), Some(hi), None) => {
                finite(n, "lo", &lo)?;
                finite(n, "hi", &hi)?;
                if !(lo[0] <= hi[0] && lo[1] <= hi[1]) {
                    return Err(invalid(n, "hi", format!("empty box lo = {lo:?}, hi = {hi:?}")));
                }
            }
            (None, None, Some(v)) if v.len() >= 3 => {
                finite(n, "vertices", &v.iter().flatten().copied().collect::<Vec<_>>())?;
                counter_clockwise(n, v)?;
            }
            (None, None, Some(_)) => return Err(invalid(n, "vertices", "a polygon needs at least 3 vertices")),
            _ => return Err(invalid(n, "lo", "a capture_point task needs `lo` and `hi`, or `vertices`")),
        }
        positive(n, "preview", self.preview)?;
        positive(n, "gravity", Some(self.gravity))
    }

    fn build(&self, name: &str) -> Box<dyn Task> {
        let mut t = match &self.vertices {
            Some(v) => tk::CapturePoint::from_vertices(name, &v.iter().map(|p| Vector2::from(*p)).collect::<Vec<_>>()),
            None => tk::CapturePoint::boxed(name, Vector2::from(self.lo.unwrap_or_default()), Vector2::from(self.hi.unwrap_or_default())),
        };
        t.preview = self.preview;
        t.gravity = self.gravity;
        t.bounded = match self.point {
            BoundedPoint::CapturePoint => tk::Bounded::CapturePoint,
            BoundedPoint::Com => tk::Bounded::Com,
        };
        Box::new(t)
    }
}
