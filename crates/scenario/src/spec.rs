//! The scenario file (TOML): robot, scene, initial posture, controller, contacts, the initial
//! stack of tasks and a timeline of steps. Every semantic error names the file and line of the
//! offending value (values are kept [`Spanned`]).
//!
//! ```toml
//! name = "reach"
//! duration = 4.0                      # s of simulated time
//! [robot]
//! urdf = "../robots/hrp2c/hrp2c.urdf" # relative to this file
//! [scene]
//! file = "../crates/sim/scenes/flat.toml"
//! seed = 3                             # optional: reseeds the scene's random generators
//! [initial]
//! base_position = [0.0, 0.0, 0.705]
//! joints = { RARM_JOINT3 = -0.3 }     # rad, by joint name; others 0
//! [[contacts]]
//! name = "right_foot"
//! frame = "r_sole"
//! shape = "rectangle"
//! size = [0.24, 0.136]
//! mu = 0.7
//! [[tasks]]
//! name = "hand"
//! type = "se3"
//! level = 3
//! frame = "r_gripper"
//! position = [0.35, -0.25, 0.9]
//! mask = ["x", "y", "z"]
//! kp = 10.0
//! [[timeline]]
//! when = { task = "hand", error_below = 0.01 }
//! timeout = 3.0
//! phase = "reached"
//! stop = true
//! ```
//!
//! Timeline steps run **in order**: step k is armed once step k − 1 has fired. A step fires when
//! its condition holds: `at` (absolute time), `after` (seconds after the previous step fired) or
//! `when` (a task error below ε, a contact detected by the simulator, a base height below a
//! value). With `when`, `timeout` bounds the wait: the run then ends with a report of the task
//! that stayed infeasible (its slack, by name).
//!
//! A `set_target` with `duration` moves the target smoothly (minimum jerk) instead of stepping it.
//! `[checks]` are evaluated at the end of the run; besides the simple ones (`min_base_height`,
//! `max_slip`, `joint_limits`, …) there are `[[checks.final_frame]]` (a frame's final height and
//! place, e.g. the waist on a seat), `load_sharing` (how many contacts carry the weight at the
//! end), `com_in_support` (the CoM over the support polygon on every tick) and
//! `max_unplanned_force` (no collision of a body that is not a declared contact's). Their names
//! and values are checked with line numbers like every other field.
//!
//! `[walking]` makes the robot walk ([`crate::walk::WalkingSpec`]); `[stepping]` bounds a
//! `capture_point` task by the extended polygon and takes one step when the capture point leaves
//! the support polygon (§4.5.2, [`crate::stepping::SteppingSpec`]).
//! `[imitation]` retargets a recording and tracks it with the stack (§4.2,
//! [`crate::imitation::ImitationSpec`]).
//! `[[pushes]]` (impulses on a body, [`crate::session::PushSpec`]) and `[sim] mass_scale`,
//! `inertia_scale` (the plant's model errors, [`crate::plant::plant_model`]) perturb the plant
//! only (thesis §4.5).
use crate::choice::{self, Backend, DampingAnchor, Formulation, Mode};
use crate::error::{ScenarioError, SourceFile};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
pub use toml::Spanned;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    pub name: Option<String>,
    #[serde(default)]
    pub description: String,
    pub duration: Spanned<f64>,
    #[serde(default = "default_dt")]
    pub dt: Spanned<f64>,
    pub robot: RobotSpec,
    #[serde(default)]
    pub scene: SceneSpec,
    #[serde(default)]
    pub initial: InitialSpec,
    #[serde(default)]
    pub controller: ControllerSpec,
    #[serde(default)]
    pub sim: SimSpec,
    #[serde(default)]
    pub contacts: Vec<ContactSpec>,
    #[serde(default, rename = "tasks")]
    pub tasks_raw: Vec<RawTask>,
    /// The tasks (read from `tasks_raw` once the text is known).
    #[serde(skip)]
    pub tasks: Vec<TaskEntry>,
    #[serde(default)]
    pub timeline: Vec<StepSpec>,
    /// External impulses on the plant ([`crate::session::PushSpec`]).
    #[serde(default)]
    pub pushes: Vec<crate::session::PushSpec>,
    /// Walking: the pattern generator and the walking stack ([`crate::walk::WalkingSpec`]).
    #[serde(default)]
    pub walking: Option<Spanned<crate::walk::WalkingSpec>>,
    /// Capture-point stepping (§4.5.2, [`crate::stepping::SteppingSpec`]).
    #[serde(default)]
    pub stepping: Option<Spanned<crate::stepping::SteppingSpec>>,
    /// Dynamic retargeting of a recording (§4.2, [`crate::imitation::ImitationSpec`]).
    #[serde(default)]
    pub imitation: Option<Spanned<crate::imitation::ImitationSpec>>,
    /// Success checks evaluated at the end of the run (see [`crate::RunSummary::checks`]).
    #[serde(default)]
    pub checks: ChecksSpec,
}

fn default_dt() -> Spanned<f64> {
    Spanned::new(0..0, 1e-3)
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub urdf: Spanned<String>,
    #[serde(default = "yes")]
    pub free_flyer: bool,
    /// Directories searched for `package://` URIs (relative to the scenario file). Defaults to
    /// the URDF's grandparent directory.
    #[serde(default)]
    pub package_dirs: Vec<String>,
    /// Joint armature (kg·m²) added to every actuated joint of the controller's model.
    #[serde(default)]
    pub armature: f64,
    /// Accept moving bodies massless with their subtree (`UrdfOptions::allow_massless_bodies`).
    #[serde(default)]
    pub allow_massless: bool,
    /// Accept non-positive-semidefinite link inertias (`UrdfOptions::allow_invalid_inertias`).
    #[serde(default)]
    pub allow_invalid_inertias: bool,
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// A scene file of crates/sim (TOML), relative to the scenario file.
    pub file: Option<Spanned<String>>,
    /// A flat floor with this friction when no file is given (default 0.8).
    pub mu: Option<f64>,
    /// Reseeds the scene file's random generators (generator `k` draws from `seed + k`): one
    /// scenario, many seeded layouts.
    pub seed: Option<u64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    #[serde(default)]
    pub base_position: Option<[f64; 3]>,
    /// Roll, pitch, yaw (rad) of the base.
    #[serde(default)]
    pub base_rpy: Option<[f64; 3]>,
    #[serde(default)]
    pub joints: BTreeMap<String, Spanned<f64>>,
    /// Lower the base until the lowest sole touches the ground (default true).
    #[serde(default = "yes")]
    pub settle_on_ground: bool,
}

impl Default for InitialSpec {
    fn default() -> Self {
        InitialSpec { base_position: None, base_rpy: None, joints: BTreeMap::new(), settle_on_ground: true }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// `reduced` (default), `full` or `reduced_explicit_force`.
    #[serde(default = "default_formulation", deserialize_with = "choice::spanned")]
    pub formulation: Spanned<Formulation>,
    /// Damped least squares per priority, `{ "3" = 0.01 }` (see
    /// `osid_tasks::Controller::set_level_damping`): keys are task priorities, values d ≥ 0.
    #[serde(default = "no_damping")]
    pub level_damping: Spanned<BTreeMap<String, f64>>,
    /// What a damped level is pulled towards (`osid_hqp::DampingAnchor`): `start` (default:
    /// where the levels above left the solution) or `reference` (the final regularization's
    /// target; the damped level's solution is then unique, the same warm or cold).
    #[serde(default, deserialize_with = "choice::spanned_opt")]
    pub damping_anchor: Option<Spanned<DampingAnchor>>,
    /// Warm-start each solve from the last tick's `(q̈, τ, f)` mapped into this tick's variables
    /// (`osid_tasks::ControllerOptions::map_warm_start`; absent = true) or, `false`, from the
    /// last tick's raw decision vector.
    #[serde(default)]
    pub map_warm_start: Option<bool>,
    /// osid-hqp's feasibility and multiplier tolerances (`osid_hqp::Options::tol_feas`,
    /// `tol_mult`), finite and > 0; absent = the solver's defaults (1e-12 both).
    #[serde(default)]
    pub hqp_tol_feas: Option<Spanned<f64>>,
    #[serde(default)]
    pub hqp_tol_mult: Option<Spanned<f64>>,
    /// Contact-motion feedback on every contact (`osid_tasks::MotionFeedback`): the contact rows
    /// ask `−kp e − kd ė` of the contact frame's drift `e` from where it was added, as TSID's
    /// contact tasks. Absent (the default) = off, the rigid-contact rows.
    #[serde(default)]
    pub contact_feedback: Option<Spanned<FeedbackSpec>>,
}

/// `{ kp, kd }` of `[controller] contact_feedback` (1/s², 1/s).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeedbackSpec {
    pub kp: f64,
    pub kd: f64,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec { formulation: default_formulation(), level_damping: no_damping(), damping_anchor: None, map_warm_start: None, hqp_tol_feas: None, hqp_tol_mult: None, contact_feedback: None }
    }
}

fn no_damping() -> Spanned<BTreeMap<String, f64>> {
    Spanned::new(0..0, BTreeMap::new())
}

fn default_formulation() -> Spanned<Formulation> {
    Spanned::new(0..0, Formulation::Reduced)
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// `native` (default), `rapier` or `external` (a plant the caller pushes the state of).
    #[serde(default = "default_backend", deserialize_with = "choice::spanned")]
    pub backend: Spanned<Backend>,
    /// `torque` (default: torques through the simulator) or `kinematic` (double integration of
    /// the controller's q̈, no physics, the way HRP-2 was driven).
    #[serde(default = "default_mode", deserialize_with = "choice::spanned")]
    pub mode: Spanned<Mode>,
    /// Simulator steps per control period (both backends; default 1).
    #[serde(default = "one")]
    pub substeps: usize,
    /// Model errors of the plant (the controller keeps the nominal model): every link's mass
    /// times `mass_scale`, its rotational inertia about its centre of mass times
    /// `inertia_scale` (finite, > 0; absent = 1). See [`crate::plant::plant_model`].
    #[serde(default)]
    pub mass_scale: Option<Spanned<f64>>,
    #[serde(default)]
    pub inertia_scale: Option<Spanned<f64>>,
}

impl Default for SimSpec {
    fn default() -> Self {
        SimSpec { backend: default_backend(), mode: default_mode(), substeps: 1, mass_scale: None, inertia_scale: None }
    }
}

fn default_backend() -> Spanned<Backend> {
    Spanned::new(0..0, Backend::Native)
}
fn default_mode() -> Spanned<Mode> {
    Spanned::new(0..0, Mode::Torque)
}
fn one() -> usize {
    1
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    pub name: Spanned<String>,
    pub frame: Spanned<String>,
    /// `rectangle` (needs `size`), `point`, or `points` (needs `points`).
    #[serde(default = "default_shape")]
    pub shape: Spanned<String>,
    pub size: Option<[f64; 2]>,
    pub points: Option<Vec<[f64; 3]>>,
    /// Direction of the reaction on the robot in the frame's coordinates (default +z).
    pub normal: Option<[f64; 3]>,
    /// Friction coefficient of a linearized cone; omitted = unbounded tangential force.
    pub mu: Option<f64>,
    #[serde(default = "four")]
    pub generators: usize,
    /// Force-bound ramp (s) used when the contact is added or removed by the timeline.
    #[serde(default = "default_ramp")]
    pub ramp: f64,
    /// Active from t = 0 (default true).
    #[serde(default = "yes")]
    pub active: bool,
    /// A lower bound on each contact point's normal force (N, finite, ≥ 0; absent = 0): the
    /// controller keeps every point loaded, the CoP strictly inside the patch.
    #[serde(default)]
    pub min_normal: Option<f64>,
}

fn default_shape() -> Spanned<String> {
    Spanned::new(0..0, "rectangle".into())
}
fn four() -> usize {
    4
}
fn default_ramp() -> f64 {
    0.1
}

/// One task: `name`, `type` and `level`, and the fields of its type
/// ([`osid_tasks::TaskSpec`], the vocabulary the Python task classes and the Rust API share).
/// A field the type does not have is an error naming its line, so a typo cannot be silently
/// ignored.
#[derive(Debug, Clone)]
pub struct TaskEntry {
    pub name: Spanned<String>,
    /// The `type` name (one of [`osid_tasks::TASK_TYPES`]).
    pub kind: Spanned<String>,
    pub level: i32,
    pub spec: osid_tasks::TaskSpec,
    /// The whole table, to find a field's line.
    pub span: std::ops::Range<usize>,
}

/// A task table as written (`[[tasks]]` or inline), read into a [`TaskEntry`] once the source
/// text is known (so that errors can name the line of a field).
pub type RawTask = Spanned<toml::Table>;

impl TaskEntry {
    /// Reads a task table; `text` is the scenario's source.
    fn read(sc: &SourceFile, raw: &RawTask) -> Result<TaskEntry, ScenarioError> {
        let span = table_extent(&sc.text, raw.span());
        let at_key = |k: &str, m: String| sc.error_at(key_span(&sc.text, &span, k), m);
        let mut t = raw.get_ref().clone();
        let level = match t.remove("level") {
            Some(toml::Value::Integer(l)) => i32::try_from(l).map_err(|_| at_key("level", format!("task level {l} is out of range")))?,
            Some(other) => return Err(at_key("level", format!("task `level` must be an integer, got a {}", other.type_str()))),
            None => return Err(sc.error_at(span, "a task needs `level`")),
        };
        let name = t.get("name").and_then(|v| v.as_str()).unwrap_or_default().to_string();
        let kind = t.get("type").and_then(|v| v.as_str()).unwrap_or_default().to_string();
        if kind.is_empty() {
            return Err(sc.error_at(span, "a task needs `type`"));
        }
        let spec: osid_tasks::TaskSpec = toml::Value::Table(t).try_into().map_err(|e: toml::de::Error| {
            let m = e.message().trim();
            let (key, m) = match m.strip_prefix("unknown field `") {
                Some(r) => (r.split('`').next().unwrap_or(""), format!("task `{name}` ({kind}): {m}")),
                None if m.starts_with("unknown variant") => ("type", format!("unknown task type `{kind}` (expected one of: {})", TASK_TYPES.join(", "))),
                None => ("type", format!("task `{name}` ({kind}): {m}")),
            };
            let at = key_span(&sc.text, &span, key);
            if key == "type" {
                return sc.error_at(at, m); // a semantic error, as an unknown frame is
            }
            let (line, col) = sc.line_col(at.start);
            ScenarioError::Parse { file: sc.path.clone(), line, col, message: m }
        })?;
        Ok(TaskEntry { name: Spanned::new(key_span(&sc.text, &span, "name"), name), kind: Spanned::new(key_span(&sc.text, &span, "type"), kind), level, spec, span })
    }
}

/// The text a table's span stands for: an inline table is its span; a `[[…]]` header's table
/// runs to the next header (or the end).
fn table_extent(text: &str, span: std::ops::Range<usize>) -> std::ops::Range<usize> {
    if !text[span.clone()].starts_with("[[") {
        return span;
    }
    let rest = &text[span.end..];
    let mut off = 0;
    for line in rest.split_inclusive('\n') {
        if off > 0 && line.trim_start().starts_with('[') {
            break;
        }
        off += line.len();
    }
    span.start..span.end + off
}

/// The span of the string value `"value"` inside `span` of `text`.
pub(crate) fn value_span(text: &str, span: &std::ops::Range<usize>, value: &str) -> Option<std::ops::Range<usize>> {
    let body = &text[span.start.min(text.len())..span.end.min(text.len())];
    body.find(&format!("\"{value}\"")).map(|i| span.start + i..span.start + i + value.len() + 2)
}

/// The span of `key = ` inside `span` of `text` (a table written with `[[…]]` or inline), or
/// `span` itself when the key is not found there.
pub(crate) fn key_span(text: &str, span: &std::ops::Range<usize>, key: &str) -> std::ops::Range<usize> {
    if key.is_empty() {
        return span.clone();
    }
    let body = &text[span.start.min(text.len())..span.end.min(text.len())];
    let mut from = 0;
    while let Some(i) = body[from..].find(key) {
        let at = from + i;
        let before = body[..at].trim_end_matches([' ', '\t']).chars().last();
        let after = body[at + key.len()..].trim_start_matches([' ', '\t']).chars().next();
        if matches!(before, None | Some('\n' | '{' | ',')) && after == Some('=') {
            return span.start + at..span.start + at + key.len();
        }
        from = at + key.len();
    }
    span.clone()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConditionSpec {
    /// A task whose error norm must fall below `error_below`.
    pub task: Option<Spanned<String>>,
    pub error_below: Option<f64>,
    /// A frame (of the robot) the simulator must report in contact with the environment.
    pub contact: Option<Spanned<String>>,
    /// Minimum normal force (N) for `contact` to count (default 1 N).
    pub min_force: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    pub task: Spanned<String>,
    pub position: Option<[f64; 3]>,
    pub offset: Option<[f64; 3]>,
    pub rpy: Option<[f64; 3]>,
    pub point: Option<[f64; 3]>,
    pub follow: Option<Spanned<String>>,
    /// Move to the new target along a minimum-jerk path over this many seconds, from the current
    /// pose (SE3), from the current CoM (com), or turning from the optical axis (gaze with
    /// `point`), instead of a step.
    pub duration: Option<Spanned<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepSpec {
    pub at: Option<Spanned<f64>>,
    pub after: Option<Spanned<f64>>,
    pub when: Option<Spanned<ConditionSpec>>,
    pub timeout: Option<f64>,
    pub phase: Option<String>,
    #[serde(default, rename = "add_task")]
    pub add_task_raw: Vec<RawTask>,
    #[serde(skip)]
    pub add_task: Vec<TaskEntry>,
    #[serde(default)]
    pub remove_task: Vec<Spanned<String>>,
    #[serde(default)]
    pub set_target: Vec<TargetSpec>,
    #[serde(default)]
    pub add_contact: Vec<Spanned<String>>,
    #[serde(default)]
    pub remove_contact: Vec<Spanned<String>>,
    /// End the run successfully when this step fires.
    #[serde(default)]
    pub stop: bool,
}

/// End-of-run success checks. Each is optional; a failed check makes `osid run` exit non-zero.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChecksSpec {
    /// Final error norm of these tasks below the value.
    #[serde(default)]
    pub final_task_error: BTreeMap<String, f64>,
    /// Base height never below this (m): the robot did not fall.
    pub min_base_height: Option<f64>,
    /// These contact frames stay in contact (simulator) on every tick.
    #[serde(default)]
    pub always_in_contact: Vec<String>,
    /// Horizontal slip of these frames over the run below this (m).
    pub max_slip: Option<f64>,
    #[serde(default)]
    pub slip_frames: Vec<String>,
    /// Every timeline step fired.
    #[serde(default)]
    pub timeline_completed: bool,
    /// No joint crossed its position limit (tolerance 1e-6 rad).
    #[serde(default)]
    pub joint_limits: bool,
    /// Frames that must end at a height, e.g. the waist on a seat: `[[checks.final_frame]]`.
    #[serde(default)]
    pub final_frame: Vec<FinalFrameCheck>,
    /// At the end, at least `min_contacts` contacts each carry `min_share` of the weight.
    pub load_sharing: Option<Spanned<LoadSharingCheck>>,
    /// The CoM's ground projection stays inside the support polygon on every tick.
    pub com_in_support: Option<Spanned<ComSupportCheck>>,
    /// Bodies that are not the body of a declared contact (any of `[[contacts]]`, active or not)
    /// never take more than this force (N, simulator, norm of the sum over the body's contact
    /// points): no unplanned collision, e.g. a thigh on the seat edge or a fall into the chair.
    pub max_unplanned_force: Option<Spanned<f64>>,
    /// No contact's total normal force (controller, Σ over its points) changes by more than this
    /// in one tick (N), through every contact switch: e.g. 0.01·m·g, the tasks issue's bound.
    pub max_force_jump: Option<Spanned<f64>>,
    /// When the timeline adds a contact, the plant's normal force on its body stays within this
    /// (N) of the controller's during the next second: a soft landing, no impact.
    pub max_contact_transient: Option<Spanned<f64>>,
    /// Walking: at least this many steps landed.
    pub min_steps: Option<usize>,
    /// Walking: no stance sole moves more than this (m, horizontal) between its landing and its
    /// next lift-off (the plant's state).
    pub max_stance_slip: Option<f64>,
    /// Walking: the walker ended standing in double support.
    #[serde(default)]
    pub walking_stopped: bool,
    /// Walking: the ZMP of the plant's contact forces inside the support polygon (the hull of
    /// the soles carrying force) by `margin` on at least `min_fraction` of the ticks.
    pub zmp_in_support: Option<Spanned<ZmpSupportCheck>>,
    /// The two legs' collision shapes never closer than this (m). The legs end at the walking
    /// feet's frames, or at the two frames of `legs`.
    pub min_leg_distance: Option<Spanned<f64>>,
    /// With `min_leg_distance` and no `[walking]` section: the frames the two legs end at
    /// (e.g. `["l_sole", "r_sole"]`).
    pub legs: Option<Spanned<[String; 2]>>,
}

/// `zmp_in_support = { min_fraction = 0.99, margin = 0.0 }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZmpSupportCheck {
    #[serde(default = "d_fraction")]
    pub min_fraction: f64,
    #[serde(default)]
    pub margin: f64,
}

fn d_fraction() -> f64 {
    0.99
}

/// A frame's final placement: its height within `tol` of `z`, optionally its (x, y) inside a
/// box and its body carrying at least `min_force` (simulator contacts, vertical, N).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinalFrameCheck {
    pub frame: Spanned<String>,
    /// Target height (world, m).
    pub z: Spanned<f64>,
    #[serde(default = "default_tol")]
    pub tol: Spanned<f64>,
    /// (x, y) box the frame's origin must end in.
    pub xy_lo: Option<[f64; 2]>,
    pub xy_hi: Option<[f64; 2]>,
    pub min_force: Option<Spanned<f64>>,
}

fn default_tol() -> Spanned<f64> {
    Spanned::new(0..0, 0.01)
}

/// Weight sharing at the end of the run, measured on the simulator's contact forces (vertical
/// force on each contact's body, averaged over the last `window` seconds, as a fraction of m·g).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSharingCheck {
    pub min_contacts: usize,
    /// Fraction of the robot's weight each of those contacts carries at least (e.g. 0.05).
    pub min_share: f64,
    #[serde(default = "default_window")]
    pub window: f64,
    /// Contacts considered (names under `[[contacts]]`); default all.
    #[serde(default)]
    pub contacts: Vec<Spanned<String>>,
}

fn default_window() -> f64 {
    0.2
}

/// The CoM's ground projection inside the convex hull of the ground projections of the points of
/// the named controller contacts (those active at the tick; default all active ones), with a
/// margin (m, > 0 = strictly inside). The run reports the smallest margin and when it was lost.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComSupportCheck {
    #[serde(default)]
    pub contacts: Vec<Spanned<String>>,
    #[serde(default)]
    pub margin: f64,
}

/// A parsed scenario with its source (for error lines) and directory (for relative paths).
#[derive(Debug, Clone)]
pub struct Scenario {
    pub spec: ScenarioSpec,
    pub source: SourceFile,
    pub dir: PathBuf,
}

impl Scenario {
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io { path: path.into(), source: e })?;
        Scenario::from_str(&text, path, path.parent().unwrap_or(Path::new(".")))
    }

    /// `path` names the source in messages; relative paths in the file resolve against `dir`.
    pub fn from_str(text: &str, path: &Path, dir: &Path) -> Result<Scenario, ScenarioError> {
        let source = SourceFile { path: path.into(), text: text.into() };
        let spec: ScenarioSpec = toml::from_str(text).map_err(|e| {
            let (line, col) = e.span().map(|s| source.line_col(s.start)).unwrap_or((0, 0));
            ScenarioError::Parse { file: path.into(), line, col, message: e.message().trim().to_string() }
        })?;
        let mut sc = Scenario { spec, source, dir: dir.into() };
        sc.read_tasks()?;
        sc.validate()?;
        Ok(sc)
    }

    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            self.source.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scenario".into())
        })
    }

    pub fn resolve(&self, rel: &str) -> PathBuf {
        let p = Path::new(rel);
        if p.is_absolute() { p.into() } else { self.dir.join(p) }
    }

    /// An error at a value's span.
    pub fn err_at<T>(&self, v: &Spanned<T>, message: impl Into<String>) -> ScenarioError {
        self.source.error_at(v.span(), message)
    }

    /// Checks that need no model: numbers in range, names unique, references between sections.
    fn validate(&self) -> Result<(), ScenarioError> {
        let s = &self.spec;
        let dur = *s.duration.get_ref();
        if !(dur.is_finite() && dur > 0.0) {
            return Err(self.err_at(&s.duration, format!("duration must be a positive number of seconds, got {dur}")));
        }
        let dt = *s.dt.get_ref();
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.05) {
            return Err(self.err_at(&s.dt, format!("dt must be in (0, 0.05] s, got {dt}")));
        }
        let mut contact_names: Vec<&str> = vec![];
        for c in &s.contacts {
            let n = c.name.get_ref().as_str();
            if contact_names.contains(&n) {
                return Err(self.err_at(&c.name, format!("duplicate contact name `{n}`")));
            }
            contact_names.push(n);
            let sh = c.shape.get_ref().as_str();
            match sh {
                "rectangle" if c.size.is_none() => return Err(self.err_at(&c.shape, "a rectangle contact needs `size = [lx, ly]`")),
                "points" if c.points.as_ref().is_none_or(|p| p.is_empty()) => {
                    return Err(self.err_at(&c.shape, "a `points` contact needs `points = [[x, y, z], ...]`"));
                }
                "rectangle" | "point" | "points" => {}
                _ => return Err(self.err_at(&c.shape, format!("unknown contact shape `{sh}` (expected rectangle, point or points)"))),
            }
        }
        self.validate_checks(&contact_names)?;
        crate::session::pushes::validate(self)?;
        crate::plant::validate_model_errors(self)?;
        let mut task_names: Vec<String> = vec![];
        for t in &s.tasks {
            self.validate_task(t, &contact_names)?;
            let n = t.name.get_ref();
            if task_names.contains(n) {
                return Err(self.err_at(&t.name, format!("duplicate task name `{n}`")));
            }
            task_names.push(n.clone());
        }
        for st in &s.timeline {
            let n_cond = st.at.is_some() as u8 + st.after.is_some() as u8 + st.when.is_some() as u8;
            if n_cond > 1 {
                let span = st.at.as_ref().map(|x| x.span()).or(st.after.as_ref().map(|x| x.span())).unwrap_or(0..0);
                return Err(self.source.error_at(span, "a timeline step takes one of `at`, `after` or `when`"));
            }
            if let Some(at) = &st.at {
                let v = *at.get_ref();
                if !(v.is_finite() && v >= 0.0 && v <= dur) {
                    return Err(self.err_at(at, format!("time {v} s is out of range [0, duration = {dur} s]")));
                }
            }
            if let Some(a) = &st.after {
                let v = *a.get_ref();
                if !(v.is_finite() && v >= 0.0 && v <= dur) {
                    return Err(self.err_at(a, format!("delay {v} s is out of range [0, duration = {dur} s]")));
                }
            }
            if let Some(w) = &st.when {
                let c = w.get_ref();
                let ok = (c.task.is_some() && c.error_below.is_some() && c.contact.is_none())
                    || (c.contact.is_some() && c.task.is_none() && c.error_below.is_none());
                if !ok {
                    return Err(self.err_at(w, "`when` takes either { task, error_below } or { contact [, min_force] }"));
                }
                if let Some(tn) = &c.task
                    && !task_names.contains(tn.get_ref())
                {
                    return Err(self.err_at(tn, format!("`when` refers to unknown task `{}`", tn.get_ref())));
                }
            }
            for t in &st.add_task {
                self.validate_task(t, &contact_names)?;
                task_names.push(t.name.get_ref().clone());
            }
            for r in &st.remove_task {
                if !task_names.contains(r.get_ref()) {
                    return Err(self.err_at(r, format!("remove_task: unknown task `{}`", r.get_ref())));
                }
            }
            for tg in &st.set_target {
                if !task_names.contains(tg.task.get_ref()) {
                    return Err(self.err_at(&tg.task, format!("set_target: unknown task `{}`", tg.task.get_ref())));
                }
                if let Some(d) = &tg.duration
                    && !(d.get_ref().is_finite() && *d.get_ref() > 0.0)
                {
                    return Err(self.err_at(d, format!("set_target: duration must be a positive number of seconds, got {}", d.get_ref())));
                }
            }
            for c in st.add_contact.iter().chain(st.remove_contact.iter()) {
                if !contact_names.contains(&c.get_ref().as_str()) {
                    return Err(self.err_at(c, format!("unknown contact `{}` (declare it under [[contacts]])", c.get_ref())));
                }
            }
        }
        Ok(())
    }

    fn validate_checks(&self, contact_names: &[&str]) -> Result<(), ScenarioError> {
        let c = &self.spec.checks;
        for f in &c.final_frame {
            let tol = *f.tol.get_ref();
            if !(tol.is_finite() && tol > 0.0) {
                return Err(self.err_at(&f.tol, format!("final_frame: tol must be positive, got {tol}")));
            }
            if !f.z.get_ref().is_finite() {
                return Err(self.err_at(&f.z, "final_frame: z must be finite"));
            }
            if f.xy_lo.is_some() != f.xy_hi.is_some() {
                return Err(self.err_at(&f.frame, "final_frame: give both `xy_lo` and `xy_hi` or neither"));
            }
            if let (Some(lo), Some(hi)) = (f.xy_lo, f.xy_hi)
                && !(lo[0] <= hi[0] && lo[1] <= hi[1])
            {
                return Err(self.err_at(&f.frame, format!("final_frame: empty box xy_lo = {lo:?}, xy_hi = {hi:?}")));
            }
        }
        let known = |n: &Spanned<String>, what: &str| -> Result<(), ScenarioError> {
            if contact_names.contains(&n.get_ref().as_str()) {
                Ok(())
            } else {
                Err(self.err_at(n, format!("{what}: unknown contact `{}` (declare it under [[contacts]])", n.get_ref())))
            }
        };
        if let Some(ls) = &c.load_sharing {
            let l = ls.get_ref();
            if l.min_contacts == 0 || !(l.min_share > 0.0 && l.min_share <= 1.0) || !(l.window >= 0.0) {
                return Err(self.err_at(ls, "load_sharing needs min_contacts ≥ 1, 0 < min_share ≤ 1 and window ≥ 0"));
            }
            for n in &l.contacts {
                known(n, "load_sharing")?;
            }
            let n = if l.contacts.is_empty() { contact_names.len() } else { l.contacts.len() };
            if l.min_contacts > n {
                return Err(self.err_at(ls, format!("load_sharing: min_contacts = {} but only {n} contacts are considered", l.min_contacts)));
            }
        }
        if let Some(f) = &c.max_unplanned_force
            && !(f.get_ref().is_finite() && *f.get_ref() >= 0.0)
        {
            return Err(self.err_at(f, format!("max_unplanned_force must be ≥ 0 N, got {}", f.get_ref())));
        }
        if let Some(cs) = &c.com_in_support {
            if !cs.get_ref().margin.is_finite() {
                return Err(self.err_at(cs, "com_in_support: margin must be finite"));
            }
            for n in &cs.get_ref().contacts {
                known(n, "com_in_support")?;
            }
        }
        Ok(())
    }

    fn validate_task(&self, t: &TaskEntry, contact_names: &[&str]) -> Result<(), ScenarioError> {
        t.spec.validate().map_err(|e| self.task_error(t, e))?;
        for c in t.spec.contacts() {
            if !contact_names.contains(&c) {
                let field = if matches!(t.spec, osid_tasks::TaskSpec::Cop(_) | osid_tasks::TaskSpec::NormalForce(_)) { "contact" } else { "contacts" };
                let span = key_span(&self.source.text, &t.span, field);
                return Err(self.source.error_at(span, format!("{}: unknown contact `{c}` (declare it under [[contacts]])", t.kind.get_ref())));
            }
        }
        Ok(())
    }

    /// A task's error at the line of the field it names (else at the task's `type`).
    pub fn task_error(&self, t: &TaskEntry, e: osid_tasks::TaskError) -> ScenarioError {
        let span = match &e {
            osid_tasks::TaskError::InvalidField { field, .. } => key_span(&self.source.text, &t.span, field),
            osid_tasks::TaskError::UnknownFrame(f) => value_span(&self.source.text, &t.span, f).unwrap_or(t.kind.span()),
            _ => t.kind.span(),
        };
        self.source.error_at(span, format!("{e}"))
    }

    /// Reads the task tables (top level and timeline).
    fn read_tasks(&mut self) -> Result<(), ScenarioError> {
        let src = &self.source;
        self.spec.tasks = self.spec.tasks_raw.iter().map(|r| TaskEntry::read(src, r)).collect::<Result<_, _>>()?;
        for st in &mut self.spec.timeline {
            st.add_task = st.add_task_raw.iter().map(|r| TaskEntry::read(src, r)).collect::<Result<_, _>>()?;
        }
        Ok(())
    }
}

/// Task types a scenario can name.
pub use osid_tasks::TASK_TYPES;
