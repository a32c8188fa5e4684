//! CoM task (3.52): `J_com q̈ = c̈* − J̇_com q̇`, any subset of the axes; kinematic form
//! `J_com q̇ = ċ* − k e`.
use crate::error::TaskError;
use crate::reference::{Gains, Reference, Sample};
use crate::task::{Space, Task, TaskContext, TaskRows};
use nalgebra::{DVector, Vector3};
use osid_rbd::Model;

pub struct Com {
    name: String,
    pub reference: Reference<Sample>,
    pub gains: Gains,
    pub mask: [bool; 3],
    err: Vec<f64>,
}

impl Com {
    pub fn new(name: &str, target: Vector3<f64>, gains: Gains) -> Com {
        Com {
            name: name.into(),
            reference: Reference::Constant(Sample::constant(DVector::from_column_slice(target.as_slice()))),
            gains,
            mask: [true; 3],
            err: Vec::with_capacity(3),
        }
    }
    pub fn with_mask(mut self, mask: [bool; 3]) -> Self {
        self.mask = mask;
        self
    }
    pub fn set_target(&mut self, target: Vector3<f64>) {
        self.reference = Reference::Constant(Sample::constant(DVector::from_column_slice(target.as_slice())));
    }


    /// The selected rows `J_com,k y = rhs(k)`.
    fn write_rows(&self, ctx: &TaskContext<'_>, rows: &mut TaskRows, rhs: impl Fn(usize) -> f64) {
        rows.reset(self.err.len(), ctx.model.nv);
        let mut i = 0;
        for k in 0..3 {
            if !self.mask[k] {
                continue;
            }
            rows.a.row_mut(i).copy_from(&ctx.data.Jcom.row(k));
            rows.set_eq(i, rhs(k));
            i += 1;
        }
    }
}

impl Task for Com {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn check(&mut self, _model: &Model) -> Result<(), TaskError> {
        if !self.mask.iter().any(|m| *m) {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "empty mask".into() });
        }
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let d = ctx.data;
        let r = self.reference.sample_cow(ctx.t);
        let e = com_error(&self.name, &self.mask, &mut self.err, ctx, &r)?;
        let de = d.vcom - Vector3::new(r.vel[0], r.vel[1], r.vel[2]);
        let (kp, kv) = self.gains.at(self.err.iter().map(|x| x * x).sum::<f64>().sqrt());
        self.write_rows(ctx, rows, |k| r.acc[k] - kp * e[k] - kv * de[k] - d.acom[k]);
        Ok(())
    }
    /// `J_com q̇ = ċ* − k e` (first order of (3.52)).
    fn compute_velocity(&mut self, ctx: &TaskContext<'_>, rate: f64, rows: &mut TaskRows) -> Result<(), TaskError> {
        let r = self.reference.sample_cow(ctx.t);
        let e = com_error(&self.name, &self.mask, &mut self.err, ctx, &r)?;
        self.write_rows(ctx, rows, |k| r.vel[k] - rate * e[k]);
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
}

/// `e = c − c*` (all three axes; the selected ones are stored in `err`, the task error).
fn com_error(name: &str, mask: &[bool; 3], err: &mut Vec<f64>, ctx: &TaskContext<'_>, r: &Sample) -> Result<Vector3<f64>, TaskError> {
    if r.pos.len() != 3 || r.vel.len() != 3 || r.acc.len() != 3 {
        return Err(TaskError::WrongDimension { task: name.to_string(), what: "reference", expected: 3, got: r.pos.len() });
    }
    let e = ctx.data.com[0] - Vector3::new(r.pos[0], r.pos[1], r.pos[2]);
    // The error (and the adaptive gain's argument) covers the selected axes only.
    err.clear();
    for k in 0..3 {
        if mask[k] {
            err.push(e[k]);
        }
    }
    Ok(e)
}
