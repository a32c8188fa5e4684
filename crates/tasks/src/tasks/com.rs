//! CoM task (3.52): `J_com q̈ = c̈* − J̇_com q̇`, any subset of the axes.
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
        let r = self.reference.sample_cow(ctx.t);
        if r.pos.len() != 3 || r.vel.len() != 3 || r.acc.len() != 3 {
            return Err(TaskError::WrongDimension { task: self.name.clone(), what: "reference", expected: 3, got: r.pos.len() });
        }
        let d = ctx.data;
        let e = d.com[0] - Vector3::new(r.pos[0], r.pos[1], r.pos[2]);
        let de = d.vcom - Vector3::new(r.vel[0], r.vel[1], r.vel[2]);
        // The error (and the adaptive gain's argument) covers the selected axes only.
        self.err.clear();
        for k in 0..3 {
            if self.mask[k] {
                self.err.push(e[k]);
            }
        }
        let (kp, kv) = self.gains.at(self.err.iter().map(|x| x * x).sum::<f64>().sqrt());
        let m = self.err.len();
        rows.reset(m, ctx.model.nv);
        let mut i = 0;
        for k in 0..3 {
            if !self.mask[k] {
                continue;
            }
            rows.a.row_mut(i).copy_from(&d.Jcom.row(k));
            rows.set_eq(i, r.acc[k] - kp * e[k] - kv * de[k] - d.acom[k]);
            i += 1;
        }
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
}
