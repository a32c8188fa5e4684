//! The data the session hands to the recorder: the run layout (static) and one frame per tick.

use serde::Serialize;

use crate::log_writer::Compression;

/// A rigid placement: translation and unit quaternion `[x, y, z, w]` (the Pinocchio / Foxglove
/// order), expressed in the parent frame (the world for link poses).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position, metres.
    pub translation: [f64; 3],
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub rotation: [f64; 4],
}

impl Default for Pose {
    fn default() -> Self {
        Pose::IDENTITY
    }
}

impl Pose {
    /// The identity placement.
    pub const IDENTITY: Pose = Pose {
        translation: [0.0; 3],
        rotation: [0.0, 0.0, 0.0, 1.0],
    };

    /// A pose from a translation and a quaternion `[x, y, z, w]`.
    pub fn new(translation: [f64; 3], rotation: [f64; 4]) -> Pose {
        Pose {
            translation,
            rotation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: [f64; 3]) -> Pose {
        Pose {
            translation,
            ..Pose::IDENTITY
        }
    }

    /// Rotates `v` by this pose's (normalised) quaternion.
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let [x, y, z, w] = self.rotation;
        let n = (x * x + y * y + z * z + w * w).sqrt();
        if n.is_nan() || n <= 0.0 || !n.is_finite() {
            return v;
        }
        let (x, y, z, w) = (x / n, y / n, z / n, w / n);
        // v' = v + 2 w (u × v) + 2 u × (u × v), u = (x, y, z)
        let u = [x, y, z];
        let c1 = cross(u, v);
        let c2 = cross(u, c1);
        [
            v[0] + 2.0 * (w * c1[0] + c2[0]),
            v[1] + 2.0 * (w * c1[1] + c2[1]),
            v[2] + 2.0 * (w * c1[2] + c2[2]),
        ]
    }

    /// Maps a point given in this pose's frame to the parent frame.
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        let r = self.rotate(p);
        [
            r[0] + self.translation[0],
            r[1] + self.translation[1],
            r[2] + self.translation[2],
        ]
    }
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A geometric primitive of the robot or of the scene, in its [`Geometry::pose`].
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box with the given full side lengths, centred on the pose.
    Box {
        /// Full sizes along x, y, z (m).
        size: [f64; 3],
    },
    /// A sphere centred on the pose.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along the pose's z axis, centred on the pose.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m).
        length: f64,
    },
    /// A capsule along the pose's z axis: a cylinder of `length` plus two hemispheres
    /// (drawn as a cylinder and two spheres).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part along z (m).
        length: f64,
    },
    /// A mesh file. A bare absolute path gets a `file://` prefix; URLs (`scheme://…`) are kept.
    Mesh {
        /// Path or URL of the mesh (STL, DAE, glTF); a local file (absolute path or `file://`)
        /// is what gets embedded.
        url: String,
        /// The URI the robot description names the mesh with when it is package-relative
        /// (`package://pkg/meshes/x.stl`): written instead of `url` when the meshes are not
        /// embedded, so that a viewer resolves it through its own package path (Foxglove's
        /// `ROS_PACKAGE_PATH` setting) on any machine.
        package_url: Option<String>,
        /// Scale along x, y, z.
        scale: [f64; 3],
    },
    /// An infinite plane (the pose's xy plane), drawn as a thin square of half side
    /// `half_extent` whose top face is at z = 0 of the pose.
    Plane {
        /// Half side of the drawn square (m).
        half_extent: f64,
    },
    /// A triangle mesh given inline (heightfields, terrain patches). Triangles whose indices are
    /// out of range are skipped.
    Triangles {
        /// Vertices in the pose's frame.
        vertices: Vec<[f64; 3]>,
        /// Vertex indices of each triangle.
        triangles: Vec<[u32; 3]>,
    },
}

/// One visual/collision primitive attached to a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Link name, or `"world"` for scene objects fixed in the world.
    pub frame: String,
    /// Name of the object (used in entity ids of the environment: `env/<name>`).
    pub name: String,
    /// The primitive.
    pub shape: Shape,
    /// Placement of the primitive in `frame`.
    pub pose: Pose,
    /// RGBA colour, components in [0, 1].
    pub color: [f32; 4],
}

/// Limits of one actuated joint (as in the URDF).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct JointLimits {
    /// Joint name.
    pub name: String,
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Velocity limit.
    pub velocity: f64,
    /// Effort limit.
    pub effort: f64,
}

/// Everything static about a run: written once to `/model`, and used to lay out `/tf`,
/// `/joint_states`, `/scene/robot` and `/scene/environment`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunLayout {
    /// Robot name.
    pub robot: String,
    /// Scene name.
    pub scene: String,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size.
    pub nv: usize,
    /// Total mass (kg).
    pub mass: f64,
    /// Control period (s).
    pub dt: f64,
    /// The actuated joints, in the order of the `/joint_states` arrays.
    pub joints: Vec<JointLimits>,
    /// Link (frame) names, in the order of [`TickFrame::link_poses`].
    pub links: Vec<String>,
    /// Names of the frames that can be in contact.
    pub contact_frames: Vec<String>,
    /// Robot primitives; `frame` is a link name.
    pub robot_geometry: Vec<Geometry>,
    /// Scene objects; `frame` is usually `"world"`.
    pub environment: Vec<Geometry>,
    /// Metres of arrow shaft per newton in `/scene/markers`, e.g. 1/500.
    pub force_scale: f64,
    /// Extra keys merged into `/model` (must be a JSON object to be merged; the standard keys
    /// win on a clash; any other non-null value is stored under `"extra"`).
    pub extra: serde_json::Value,
}

impl Default for RunLayout {
    fn default() -> Self {
        RunLayout {
            robot: String::new(),
            scene: String::new(),
            nq: 0,
            nv: 0,
            mass: 0.0,
            dt: 0.0,
            joints: Vec::new(),
            links: Vec::new(),
            contact_frames: Vec::new(),
            robot_geometry: Vec::new(),
            environment: Vec::new(),
            force_scale: 1.0 / 500.0,
            extra: serde_json::Value::Null,
        }
    }
}

/// A controller contact at one tick: its points and the forces the controller computed
/// (environment's reaction on the robot, world axes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactRecord {
    /// Contact name (usually its frame).
    pub name: String,
    /// Contact points in the world (m).
    pub points: Vec<[f64; 3]>,
    /// Force at each point (N), same length as `points`, or empty.
    pub forces: Vec<[f64; 3]>,
    /// Normal force at each point (N).
    pub normal_forces: Vec<f64>,
    /// Resultant force (N).
    pub force: [f64; 3],
    /// Resultant moment (N·m), about the contact frame origin.
    pub moment: [f64; 3],
    /// Upper bound on the normal force, if ramped (N).
    pub cap: Option<f64>,
}

/// One contact point of the simulator; `/contacts.sim` aggregates them by body.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimContactRecord {
    /// Robot body (link) in contact.
    pub body: String,
    /// Contact point in the world (m).
    pub point: [f64; 3],
    /// Contact normal (unit, world, pointing into the robot).
    pub normal: [f64; 3],
    /// Force on the robot (N, world).
    pub force: [f64; 3],
}

/// One task of the hierarchy at one tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TaskRecord {
    /// Task name (key of `/controller.tasks`).
    pub name: String,
    /// Priority level (0 = highest).
    pub priority: i32,
    /// Task error vector.
    pub error: Vec<f64>,
    /// Norm of the task's slack in the solution.
    pub slack_norm: f64,
    /// Rows of the task active in the solution (inequalities) or all rows (equalities).
    pub active_rows: usize,
}

/// One priority level of the hierarchy at one tick.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct LevelRecord {
    /// Priority of the level.
    pub priority: i32,
    /// Norm of the level's slack.
    pub slack_norm: f64,
    /// Names of the tasks of the level.
    pub tasks: Vec<String>,
}

/// Per-tick timings of the controller (microseconds).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Timings {
    /// Rigid-body dynamics.
    pub rbd_us: f64,
    /// Formulation (tasks, contacts, assembly).
    pub formulation_us: f64,
    /// HQP solve.
    pub solve_us: f64,
    /// Whole tick.
    pub total_us: f64,
}

/// Spare records kept by a [`TickFrame`] so that refilling a recycled frame does not allocate.
#[derive(Debug, Clone, Default)]
struct Spares {
    contacts: Vec<ContactRecord>,
    sim_contacts: Vec<SimContactRecord>,
    tasks: Vec<TaskRecord>,
    levels: Vec<LevelRecord>,
    strings: Vec<String>,
}

/// Everything recorded at one control tick. Get one from [`Recorder::frame`](crate::Recorder::frame)
/// (recycled, capacity kept), fill it, and hand it to [`Recorder::submit`](crate::Recorder::submit).
///
/// To refill a recycled frame without allocating, extend the vectors in place
/// (`frame.q.extend_from_slice(..)`) and add records with the `push_*` methods, which reuse the
/// records (and their strings and vectors) of earlier ticks; pushing new `String`s or records
/// built by hand works too but allocates.
#[derive(Debug, Clone, Default)]
pub struct TickFrame {
    /// Simulation time (s), ≥ 0.
    pub t: f64,
    /// Configuration `[p, quat(x, y, z, w), joints]`.
    pub q: Vec<f64>,
    /// Velocity `[v_lin, ω, joints]`.
    pub v: Vec<f64>,
    /// Actuated joint positions, in the order of [`RunLayout::joints`].
    pub joint_position: Vec<f64>,
    /// Actuated joint velocities.
    pub joint_velocity: Vec<f64>,
    /// Commanded joint torques.
    pub joint_effort: Vec<f64>,
    /// World poses of the links, in the order of [`RunLayout::links`].
    pub link_poses: Vec<Pose>,
    /// Height of the base (m).
    pub base_height: f64,
    /// Centre of mass (m, world).
    pub com: [f64; 3],
    /// Centre-of-mass velocity (m/s).
    pub com_vel: [f64; 3],
    /// Capture point (m, on the ground).
    pub cp: [f64; 3],
    /// Zero-moment point, when defined.
    pub zmp: Option<[f64; 3]>,
    /// Support polygon vertices (m, world, in order).
    pub support_polygon: Vec<[f64; 3]>,
    /// Controller contacts.
    pub contacts: Vec<ContactRecord>,
    /// Simulator contact points.
    pub sim_contacts: Vec<SimContactRecord>,
    /// Tasks of the hierarchy.
    pub tasks: Vec<TaskRecord>,
    /// Levels of the hierarchy.
    pub levels: Vec<LevelRecord>,
    /// Solver status.
    pub status: String,
    /// Solver iterations.
    pub iterations: usize,
    /// Number of decision variables.
    pub n_variables: usize,
    /// Active inequalities at the solution.
    pub active_inequalities: usize,
    /// Slack of the contact level.
    pub contact_slack: f64,
    /// Timings of the tick.
    pub timings: Timings,
    /// The walking pattern generator's plan, when the run walks (`/walking`).
    pub walking: WalkingFrame,
    spares: Spares,
}

/// What a walking run plans at a tick: the references the stack tracks, the planned
/// footsteps (with their soles' corners, for the 3D view) and the ZMP preview over the MPC's
/// horizon. `active` is false for a run that does not walk (nothing is written).
#[derive(Debug, Clone, Default)]
pub struct WalkingFrame {
    /// The run walks: `/walking` and the plan's markers are written.
    pub active: bool,
    /// `standing`, `double` or `single`.
    pub phase: String,
    /// The CoM and ZMP the pattern generator plans for this tick (m, world x-y).
    pub com_ref: [f64; 2],
    /// The planned ZMP.
    pub zmp_ref: [f64; 2],
    /// The feet where they stand (planned) and the planned future footsteps:
    /// `[side (+1 left, −1 right), x, y, yaw]`, and each one's sole corners (world).
    pub footsteps: Vec<[f64; 4]>,
    /// The soles' corners of `footsteps`.
    pub footprints: Vec<[[f64; 3]; 4]>,
    /// The ZMP preview at the MPC's samples (m, world x-y).
    pub zmp_preview: Vec<[f64; 2]>,
    /// The swing sole's planned position on flat ground (the two interpolation stages tracked
    /// exactly), when a foot swings, and where it is (measured).
    pub swing_ref: Option<[f64; 3]>,
    /// The swing sole's measured position.
    pub swing: Option<[f64; 3]>,
    /// The sole's length and width (m).
    pub foot_size: [f64; 2],
}

fn reuse_string(pool: &mut Vec<String>, s: &str) -> String {
    let mut out = pool.pop().unwrap_or_default();
    out.clear();
    out.push_str(s);
    out
}

impl TickFrame {
    /// A new empty frame (allocates as it is filled).
    pub fn new() -> TickFrame {
        TickFrame::default()
    }

    /// Empties the frame, keeping the capacity of every vector and string, and the removed
    /// records for reuse by the `push_*` methods.
    pub fn clear(&mut self) {
        self.t = 0.0;
        self.q.clear();
        self.v.clear();
        self.joint_position.clear();
        self.joint_velocity.clear();
        self.joint_effort.clear();
        self.link_poses.clear();
        self.base_height = 0.0;
        self.com = [0.0; 3];
        self.com_vel = [0.0; 3];
        self.cp = [0.0; 3];
        self.zmp = None;
        self.support_polygon.clear();
        let w = &mut self.walking;
        w.active = false;
        w.phase.clear();
        w.footsteps.clear();
        w.footprints.clear();
        w.zmp_preview.clear();
        w.swing_ref = None;
        w.swing = None;
        // Records go to the spares in reverse order, so that refilling the frame the same way
        // pops each record (and its string / vector capacities) back into the same slot.
        let sp = &mut self.spares;
        for mut c in self.contacts.drain(..).rev() {
            c.name.clear();
            c.points.clear();
            c.forces.clear();
            c.normal_forces.clear();
            c.force = [0.0; 3];
            c.moment = [0.0; 3];
            c.cap = None;
            sp.contacts.push(c);
        }
        for mut c in self.sim_contacts.drain(..).rev() {
            c.body.clear();
            sp.sim_contacts.push(c);
        }
        for mut task in self.tasks.drain(..).rev() {
            task.name.clear();
            task.error.clear();
            sp.tasks.push(task);
        }
        for mut level in self.levels.drain(..).rev() {
            for mut s in level.tasks.drain(..).rev() {
                s.clear();
                sp.strings.push(s);
            }
            sp.levels.push(level);
        }
        self.status.clear();
        self.iterations = 0;
        self.n_variables = 0;
        self.active_inequalities = 0;
        self.contact_slack = 0.0;
        self.timings = Timings::default();
    }

    /// Appends a controller contact named `name` (other fields empty / zero) and returns it for
    /// filling; reuses a record of an earlier tick when there is one.
    pub fn push_contact(&mut self, name: &str) -> &mut ContactRecord {
        let mut c = self.spares.contacts.pop().unwrap_or_default();
        c.name.clear();
        c.name.push_str(name);
        c.points.clear();
        c.forces.clear();
        c.normal_forces.clear();
        c.force = [0.0; 3];
        c.moment = [0.0; 3];
        c.cap = None;
        self.contacts.push(c);
        let last = self.contacts.len() - 1;
        &mut self.contacts[last]
    }

    /// Appends a simulator contact point.
    pub fn push_sim_contact(
        &mut self,
        body: &str,
        point: [f64; 3],
        normal: [f64; 3],
        force: [f64; 3],
    ) {
        let mut c = self.spares.sim_contacts.pop().unwrap_or_default();
        c.body.clear();
        c.body.push_str(body);
        c.point = point;
        c.normal = normal;
        c.force = force;
        self.sim_contacts.push(c);
    }

    /// Appends a task record.
    pub fn push_task(
        &mut self,
        name: &str,
        priority: i32,
        error: &[f64],
        slack_norm: f64,
        active_rows: usize,
    ) {
        let mut task = self.spares.tasks.pop().unwrap_or_default();
        task.name.clear();
        task.name.push_str(name);
        task.priority = priority;
        task.error.clear();
        task.error.extend_from_slice(error);
        task.slack_norm = slack_norm;
        task.active_rows = active_rows;
        self.tasks.push(task);
    }

    /// Appends a level record with the given task names.
    pub fn push_level<I, S>(&mut self, priority: i32, slack_norm: f64, tasks: I)
    where
        I: IntoIterator<Item = S>,
        S: AsRef<str>,
    {
        let mut level = self.spares.levels.pop().unwrap_or_default();
        level.priority = priority;
        level.slack_norm = slack_norm;
        for mut s in level.tasks.drain(..).rev() {
            s.clear();
            self.spares.strings.push(s);
        }
        for name in tasks {
            level
                .tasks
                .push(reuse_string(&mut self.spares.strings, name.as_ref()));
        }
        self.levels.push(level);
    }

    /// Sets the solver status (reusing the string's capacity).
    pub fn set_status(&mut self, status: &str) {
        self.status.clear();
        self.status.push_str(status);
    }
}

/// Kinds of [`Event`]s (serialized `snake_case`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A task was pushed on the hierarchy.
    TaskAdded,
    /// A task was removed.
    TaskRemoved,
    /// A contact was added.
    ContactAdded,
    /// A contact was removed.
    ContactRemoved,
    /// A new phase of the scenario started.
    Phase,
    /// A limit was reached (joint, torque, friction…).
    Limit,
    /// An external push on the plant started (a scenario's `[[pushes]]`).
    Push,
    /// Something suspicious.
    Warning,
    /// Something failed.
    Error,
    /// The run ended.
    End,
}

impl EventKind {
    /// The serialized name (`"task_added"`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::TaskAdded => "task_added",
            EventKind::TaskRemoved => "task_removed",
            EventKind::ContactAdded => "contact_added",
            EventKind::ContactRemoved => "contact_removed",
            EventKind::Phase => "phase",
            EventKind::Limit => "limit",
            EventKind::Push => "push",
            EventKind::Warning => "warning",
            EventKind::Error => "error",
            EventKind::End => "end",
        }
    }
}

impl std::fmt::Display for EventKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Something that happened during the run (`/events` and `/log`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// Simulation time (s), ≥ 0.
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// What it happened to (task, contact, phase name…).
    pub name: String,
    /// Free text.
    pub detail: String,
}

impl Event {
    /// A new event.
    pub fn new(
        t: f64,
        kind: EventKind,
        name: impl Into<String>,
        detail: impl Into<String>,
    ) -> Event {
        Event {
            t,
            kind,
            name: name.into(),
            detail: detail.into(),
        }
    }
}

/// Options of a [`Recorder`](crate::Recorder) (and of a [`RunWriter`](crate::RunWriter)).
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderOptions {
    /// Replace an existing file (false: an existing file is [`CaptureError::Exists`](crate::CaptureError::Exists)).
    pub overwrite: bool,
    /// Chunk compression.
    pub compression: Compression,
    /// Close the chunk and flush to the OS whenever sim time crosses a multiple of this (s);
    /// must be in (0, 1].
    pub flush_interval: f64,
    /// Period of `/scene/robot` and `/scene/environment` (s, sim time), > 0; default 10 s. The
    /// scenes do not change during a run: the repeats are for readers that start mid-file
    /// (Foxglove's seek backfills the latest message of each topic, however old), and each
    /// repeat carries the embedded meshes (TALOS: 1.3 MB before compression).
    pub scene_interval: f64,
    /// Period of the per-tick 3D topics `/tf` and `/scene/markers` (s, sim time; default 0.01,
    /// 100 Hz; 0: every tick). The plot topics are written every tick.
    pub viz_interval: f64,
    /// Significant digits of the numbers on the JSON plot topics (default 6, relative
    /// precision 5·10⁻⁷; `None`: in full, 17 digits). Sim times (`t`) are always in full.
    pub plot_digits: Option<u8>,
    /// Embed the bytes of the local mesh files (`file://` URLs, absolute paths) in the scene's
    /// models, with an empty URL (Foxglove reads `data` only when `url` is empty), when they add
    /// up to at most this many bytes (default 4 MiB; 0: never), so that the log shows its meshes
    /// on another machine or after the files moved. Each `/scene/robot` message carries them.
    /// Above the limit a model carries its mesh's `package_url` when it has one, else its URL.
    pub embed_meshes_up_to: u64,
    /// Capacity of the queue to the writer thread, in ticks (≥ 1).
    pub queue_capacity: usize,
    /// true (default, offline runs): `submit` blocks while the queue is full, no tick is lost.
    /// false (real-time runs): `submit` drops the tick and counts it.
    pub block_when_full: bool,
}

impl RecorderOptions {
    /// Every topic at every tick and every number in full (17 digits): the log as a bit-exact
    /// record of the run, about 4× the default size.
    pub fn exact() -> Self {
        RecorderOptions { viz_interval: 0.0, plot_digits: None, ..RecorderOptions::default() }
    }
}

impl Default for RecorderOptions {
    fn default() -> Self {
        RecorderOptions {
            overwrite: false,
            compression: Compression::Zstd,
            flush_interval: 1.0,
            scene_interval: 10.0,
            viz_interval: 0.01,
            plot_digits: Some(6),
            embed_meshes_up_to: 4 << 20,
            queue_capacity: 1024,
            block_when_full: true,
        }
    }
}
