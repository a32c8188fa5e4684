//! # osid-tasks — the inverse-dynamics stack of tasks
//!
//! Each tick the [`Controller`] takes the state `(q, v)`, the contact set and a stack of
//! prioritized tasks, and returns `q̈`, `τ` and the contact forces that satisfy the dynamics and
//! the contact conditions exactly and the tasks lexicographically (thesis §3.3–§3.4).
//!
//! * [`contact`]: point, planar and sliding contacts, friction pyramids, force-continuous ramps.
//! * [`formulation`]: the full `(q̈, τ, f)` (solved over `(q̈, f)`, `τ` eliminated), the reduced `(u, ψ)` and the explicit-force `(u, f)`
//!   formulations (Mansard 2012), all from the same task rows.
//! * [`kinematic`]: the kinematic (velocity-level) mode: the same motion tasks over `q̇`, joint
//!   bounds on top, for inverse kinematics and geometric retargeting.
//! * [`tasks`]: SE(3) with selection, CoM, posture, gaze, joint position/velocity limits, torque
//!   limits and regularization, interpolation, capture point, contact-force tasks.
//! * Tasks yield rows over their natural quantities ([`task::Space`]) and never see the decision
//!   vector; the formulation maps them.
//!
//! Sign convention: `f` is the environment's reaction on the robot,
//! `M q̈ + b = Sᵀτ + Σ J_kᵀ f_k`, normal components `≥ 0`.
pub mod contact;
pub mod contact_rows;
pub mod controller;
pub mod error;
pub mod formulation;
pub mod kinematic;
pub mod qr;
pub mod reference;
pub mod spec;
pub mod task;
pub mod tasks;

pub use contact::{Contact, ContactGeometry, Friction, MotionFeedback, Ramp};
pub use controller::{ContactForce, ControlOutput, Controller, ControllerOptions, SolveStatus, TaskReport, Timings};
pub use error::TaskError;
pub use formulation::Formulation;
pub use kinematic::{Kinematic, KinematicOptions, KinematicOutput};
/// What a damped level is pulled towards; set through `ControllerOptions::hqp`.
pub use osid_hqp::DampingAnchor;
pub use reference::{Gains, Reference, Sample, Se3Sample, min_jerk};
pub use spec::{Start, TASK_TYPES, TaskSpec};
pub use task::{ContactLayout, Space, Task, TaskContext, TaskRows};

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
