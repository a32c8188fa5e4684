//! SE(3) placement task (3.51) with a 6-axis selection mask (4.3), and its kinematic form
//! `J q̇ = ṡ* − k e` ([`Task::compute_velocity`]).
//!
//! Error in world axes, `e = [p − p*; log(R R*ᵀ)∨]` (the sign of
//! `e = s − s*`), `ė = [ṗ − ṗ*; ω − ω*]`, reference `ë* = ë_ref − k_p e − k_v ė`, and rows
//! `J_LWA q̈ = ë* − J̇ q̇`. With [`Se3Frame::Local`] all six rows (and the mask) are expressed in the
//! frame's own axes (premultiplied by `diag(Rᵀ, Rᵀ)`), e.g. "waist height and pitch only".
use crate::error::TaskError;
use crate::reference::{Gains, Reference, Se3Sample};
use crate::task::{Space, Task, TaskContext, TaskRows};
use crate::tasks::{lwa_jacobian, resolve_frame};
use nalgebra::{DMatrix, Matrix3, Vector3};
use osid_rbd::spatial::log3;
use osid_rbd::{Model, ReferenceFrame, SE3};

/// Axes in which the mask and the rows are expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Se3Frame {
    World,
    Local,
}

pub struct Se3 {
    name: String,
    frame: String,
    frame_id: usize,
    pub reference: Reference<Se3Sample>,
    pub gains: Gains,
    /// Selected axes `[x, y, z, rx, ry, rz]`.
    pub mask: [bool; 6],
    pub axes: Se3Frame,
    /// The final target (the constant reference, or the end of a min-jerk line).
    goal: SE3,
    err: Vec<f64>,
    j: DMatrix<f64>,
}

impl Se3 {
    pub fn new(name: &str, frame: &str, target: SE3, gains: Gains) -> Se3 {
        Se3 {
            name: name.into(),
            frame: frame.into(),
            frame_id: usize::MAX,
            reference: Reference::Constant(Se3Sample::constant(target)),
            gains,
            mask: [true; 6],
            axes: Se3Frame::World,
            goal: target,
            err: Vec::with_capacity(6),
            j: DMatrix::zeros(0, 0),
        }
    }
    pub fn with_mask(mut self, mask: [bool; 6]) -> Self {
        self.mask = mask;
        self
    }
    pub fn with_axes(mut self, axes: Se3Frame) -> Self {
        self.axes = axes;
        self
    }
    pub fn with_reference(mut self, r: Reference<Se3Sample>) -> Self {
        self.reference = r;
        self
    }
    pub fn set_target(&mut self, target: SE3) {
        self.goal = target;
        self.reference = Reference::Constant(Se3Sample::constant(target));
    }
    pub fn frame(&self) -> &str {
        &self.frame
    }
    /// The current reference pose (sampled at t = 0 for a time-varying reference).
    pub fn target(&self) -> SE3 {
        self.goal
    }
    /// Moves to `target` along a straight minimum-jerk line from the position `from`, over
    /// `[t0, t0 + duration]` ([`Reference::min_jerk_line`]).
    pub fn with_min_jerk(mut self, from: nalgebra::Vector3<f64>, t0: f64, duration: f64) -> Self {
        self.reference = Reference::min_jerk_line(from, self.goal, t0, duration);
        self
    }
    fn dim(&self) -> usize {
        self.mask.iter().filter(|m| **m).count()
    }
}

impl Task for Se3 {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        self.frame_id = resolve_frame(model, &self.frame)?;
        if !self.gains.is_valid() {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "invalid gains".into() });
        }
        if self.dim() == 0 {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "empty mask".into() });
        }
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let PoseError { r, ep, eo, rot } = self.pose_error(ctx)?;
        let f = self.frame_id;
        let vel = osid_rbd::frame_velocity(ctx.model, ctx.data, f, ReferenceFrame::LocalWorldAligned);
        let drift = osid_rbd::frame_classical_acceleration(ctx.model, ctx.data, f, ReferenceFrame::LocalWorldAligned);
        let dep = vel.linear - r.vel.linear;
        let deo = vel.angular - r.vel.angular;
        let (kp, kv) = self.gains.at(self.err_norm());
        let acc_lin = r.acc.linear - ep * kp - dep * kv - drift.linear;
        let acc_ang = r.acc.angular - eo * kp - deo * kv - drift.angular;
        self.write_rows(ctx, &rot, [rot * acc_lin, rot * acc_ang], rows);
        Ok(())
    }
    /// `J_LWA q̇ = ṡ* − k e` (first order of (3.51)), in the same axes and mask.
    fn compute_velocity(&mut self, ctx: &TaskContext<'_>, rate: f64, rows: &mut TaskRows) -> Result<(), TaskError> {
        let PoseError { r, ep, eo, rot } = self.pose_error(ctx)?;
        let lin = r.vel.linear - ep * rate;
        let ang = r.vel.angular - eo * rate;
        self.write_rows(ctx, &rot, [rot * lin, rot * ang], rows);
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
}

/// The reference sample, the world-axes errors and the rows' axes of a tick.
struct PoseError {
    r: Se3Sample,
    ep: Vector3<f64>,
    eo: Vector3<f64>,
    rot: Matrix3<f64>,
}

/// The rows shared by the acceleration and velocity forms.
impl Se3 {
    fn err_norm(&self) -> f64 {
        self.err.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// The reference sample, the world-axes errors `p − p*`, `log(R R*ᵀ)∨`, and the rotation of
    /// the rows' axes (identity, or `Rᵀ` for [`Se3Frame::Local`]); the selected components of the
    /// rotated error are stored as the task error.
    fn pose_error(&mut self, ctx: &TaskContext<'_>) -> Result<PoseError, TaskError> {
        let omf = osid_rbd::frame_placement(ctx.model, ctx.data, self.frame_id);
        let r = self.reference.sample(ctx.t);
        if !r.pos.is_finite() {
            return Err(TaskError::NonFinite("SE3 task reference"));
        }
        let ep = omf.translation - r.pos.translation;
        let eo = log3(&(omf.rotation * r.pos.rotation.transpose()));
        let rot = match self.axes {
            Se3Frame::World => Matrix3::identity(),
            Se3Frame::Local => omf.rotation.transpose(),
        };
        let e6 = [rot * ep, rot * eo];
        // The error (and the adaptive gain's argument) covers the selected components only.
        self.err.clear();
        for k in 0..6 {
            if self.mask[k] {
                self.err.push(e6[k / 3][k % 3]);
            }
        }
        Ok(PoseError { r, ep, eo, rot })
    }

    /// The selected rows `(rot J_LWA)_k y = b6_k` (`y` = q̈ or q̇).
    fn write_rows(&mut self, ctx: &TaskContext<'_>, rot: &Matrix3<f64>, b6: [Vector3<f64>; 2], rows: &mut TaskRows) {
        lwa_jacobian(ctx, self.frame_id, &mut self.j);
        rows.reset(self.dim(), ctx.model.nv);
        let mut i = 0;
        for k in 0..6 {
            if !self.mask[k] {
                continue;
            }
            let (blk, ax) = (k / 3, k % 3);
            // Row = (rot row ax) · J_block.
            for c in 0..ctx.model.nv {
                let mut s = 0.0;
                for l in 0..3 {
                    s += rot[(ax, l)] * self.j[(3 * blk + l, c)];
                }
                rows.a[(i, c)] = s;
            }
            rows.set_eq(i, b6[blk][ax]);
            i += 1;
        }
    }
}
