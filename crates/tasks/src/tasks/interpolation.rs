//! Interpolation task (3.62)–(3.65): reach a frame position `x_f` with velocity `ẋ_f` at the hard
//! time `t_f`, by the receding-horizon linear-acceleration profile
//! `ë* = (6/T²)(x_f − x₀) − (2/T)(ẋ_f + 2ẋ₀)`, `T = t_f − t`; below `T < threshold` the previous
//! `ë*` is kept (the formula blows up as `T → 0`). Rows: `J_v q̈ = ë* − J̇_v q̇` (3 rows, LWA).
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use crate::tasks::{lwa_jacobian, resolve_frame};
use nalgebra::{DMatrix, Vector3};
use osid_rbd::{Model, ReferenceFrame};

pub struct Interpolation {
    name: String,
    frame: String,
    frame_id: usize,
    pub target: Vector3<f64>,
    pub target_vel: Vector3<f64>,
    pub t_final: f64,
    pub threshold: f64,
    last: Vector3<f64>,
    err: Vec<f64>,
    j: DMatrix<f64>,
}

impl Interpolation {
    pub fn new(name: &str, frame: &str, target: Vector3<f64>, t_final: f64) -> Self {
        Interpolation {
            name: name.into(),
            frame: frame.into(),
            frame_id: usize::MAX,
            target,
            target_vel: Vector3::zeros(),
            t_final,
            threshold: 0.02,
            last: Vector3::zeros(),
            err: vec![0.0; 3],
            j: DMatrix::zeros(0, 0),
        }
    }
}

impl Task for Interpolation {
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
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let f = self.frame_id;
        let x0 = osid_rbd::frame_placement(ctx.model, ctx.data, f).translation;
        let v0 = osid_rbd::frame_velocity(ctx.model, ctx.data, f, ReferenceFrame::LocalWorldAligned).linear;
        let drift = osid_rbd::frame_classical_acceleration(ctx.model, ctx.data, f, ReferenceFrame::LocalWorldAligned).linear;
        let tr = self.t_final - ctx.t;
        let acc = if tr > self.threshold {
            (self.target - x0) * (6.0 / (tr * tr)) - (self.target_vel + v0 * 2.0) * (2.0 / tr)
        } else {
            self.last
        };
        self.last = acc;
        lwa_jacobian(ctx, f, &mut self.j);
        rows.reset(3, ctx.model.nv);
        for r in 0..3 {
            rows.a.row_mut(r).copy_from(&self.j.row(r));
            rows.set_eq(r, acc[r] - drift[r]);
            self.err[r] = x0[r] - self.target[r];
        }
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
}
