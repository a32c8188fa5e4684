//! The task interface. A task produces rows over its **natural** quantity and never sees the
//! decision-vector layout; the formulation places them:
//!
//! * [`Space::Motion`]: rows over `q̈` (nv columns): `lo ≤ J q̈ ≤ hi`, i.e. the task relation
//!   (3.37) `ë = J q̈ + J̇ q̇` with the drift already moved to the bounds
//!   (`lo = ë*_lo − J̇q̇`, `hi = ë*_hi − J̇q̇`);
//! * [`Space::Torque`]: rows over the actuated torques `τ` (nv − 6 columns with a free-flyer);
//! * [`Space::Force`]: rows over the stacked contact forces (3 per contact point, in the order of
//!   [`ContactLayout`]).
use crate::error::TaskError;
use nalgebra::{DMatrix, DVector};
use osid_rbd::{Data, Model};

/// Which quantity a task's rows act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    Motion,
    Torque,
    Force,
}

/// Rows `lo ≤ A y ≤ hi` over a task's natural variable `y` (an equality has `lo == hi`).
#[derive(Clone, Debug, Default)]
pub struct TaskRows {
    pub a: DMatrix<f64>,
    pub lo: DVector<f64>,
    pub hi: DVector<f64>,
}

impl TaskRows {
    /// Resizes to `m × n` (allocates only when the shape changes) and zeroes `a`.
    pub fn reset(&mut self, m: usize, n: usize) {
        if self.a.nrows() != m || self.a.ncols() != n {
            self.a = DMatrix::zeros(m, n);
            self.lo = DVector::zeros(m);
            self.hi = DVector::zeros(m);
        } else {
            self.a.as_mut_slice().fill(0.0);
        }
    }
    pub fn rows(&self) -> usize {
        self.a.nrows()
    }
    /// Sets row `i` as an equality `a_i y = b`.
    pub fn set_eq(&mut self, i: usize, b: f64) {
        self.lo[i] = b;
        self.hi[i] = b;
    }
}

/// One contact's slice of the stacked force vector.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactSlot {
    pub name: String,
    /// Offset of its first force component.
    pub offset: usize,
    pub num_points: usize,
    /// World positions of its points.
    pub points: Vec<nalgebra::Vector3<f64>>,
    /// World normal (direction of the reaction on the robot).
    pub normal: nalgebra::Vector3<f64>,
    /// World tangents.
    pub t1: nalgebra::Vector3<f64>,
    pub t2: nalgebra::Vector3<f64>,
}

/// The active contacts' force layout, handed to force tasks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactLayout {
    pub slots: Vec<ContactSlot>,
    /// Total number of force components (3 per point).
    pub nf: usize,
}

impl ContactLayout {
    pub fn slot(&self, name: &str) -> Option<&ContactSlot> {
        self.slots.iter().find(|s| s.name == name)
    }
}

/// What a task may read each tick. `data` holds placements, velocities and the bias
/// accelerations (`q̈ = 0`), so frame drifts are `frame_classical_acceleration`; `data.acom` is
/// the CoM drift and `data.Jcom` the CoM Jacobian.
pub struct TaskContext<'a> {
    pub model: &'a Model,
    pub data: &'a Data,
    pub q: &'a [f64],
    pub v: &'a [f64],
    pub t: f64,
    /// Control period (s).
    pub dt: f64,
    pub contacts: &'a ContactLayout,
    /// The controller's contact forces of the last solved tick, by contact name (empty before
    /// the first solve). [`crate::tasks::ForceRate`] bounds the change from these.
    pub previous: &'a [crate::controller::ContactForce],
}

/// A task: an equality or inequality on `(J, ë*)` or on torques or forces, at any level.
pub trait Task: Send {
    fn name(&self) -> &str;
    fn space(&self) -> Space;
    /// Fills `rows` for the current state (see [`Space`] for the columns).
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError>;
    /// The kinematic (velocity-level) form of a motion task, for [`crate::Kinematic`]: rows
    /// `lo ≤ J q̇ ≤ hi` over `q̇` (nv columns), the same `J` as [`compute`](Self::compute) at the
    /// first order `ė = J q̇`, with the reference `ė* = ṡ* − k e` (`k` = `rate`, 1/s) in place of
    /// the PD (3.50). `ctx.v` is zero and `ctx.dt` is the kinematic step. Tasks without a
    /// velocity form (forces, torques, the dynamic previews) refuse.
    fn compute_velocity(&mut self, _ctx: &TaskContext<'_>, _rate: f64, _rows: &mut TaskRows) -> Result<(), TaskError> {
        Err(TaskError::InvalidTask { task: self.name().to_string(), reason: "no kinematic (velocity-level) form".into() })
    }
    /// The current task error `e` (empty for inequality tasks without a single error).
    fn error(&self) -> &[f64] {
        &[]
    }
    /// Checks the task against the model once when it is pushed (frames exist, dimensions).
    fn check(&mut self, _model: &Model) -> Result<(), TaskError> {
        Ok(())
    }
    /// Downcasting hook, so a pushed task's parameters can be changed between ticks:
    /// `ctrl.task_mut("hand")?.as_any_mut().and_then(|a| a.downcast_mut::<Se3>())`.
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        None
    }
}
