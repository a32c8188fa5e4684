//! Torque limits (3.61) `τ_min ≤ τ ≤ τ_max` and torque regularization `τ = τ_ref` (least squares).
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use osid_rbd::Model;

pub struct TorqueLimits {
    name: String,
    /// Fraction of the URDF effort limit.
    pub scale: f64,
    lim: Vec<f64>,
}

impl TorqueLimits {
    pub fn new(name: &str) -> Self {
        TorqueLimits { name: name.into(), scale: 1.0, lim: vec![] }
    }
}

impl Task for TorqueLimits {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Torque
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        let first = if model.has_free_flyer { 6 } else { 0 };
        self.lim = model.effort_limit[first..].iter().map(|e| if *e > 0.0 { *e } else { f64::INFINITY }).collect();
        Ok(())
    }
    fn compute(&mut self, _ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let n = self.lim.len();
        rows.reset(n, n);
        for i in 0..n {
            rows.a[(i, i)] = 1.0;
            rows.lo[i] = -self.scale * self.lim[i];
            rows.hi[i] = self.scale * self.lim[i];
        }
        Ok(())
    }
}

pub struct TorqueRegularization {
    name: String,
    /// Reference torque (empty = zero).
    pub reference: Vec<f64>,
    n: usize,
}

impl TorqueRegularization {
    pub fn new(name: &str) -> Self {
        TorqueRegularization { name: name.into(), reference: vec![], n: 0 }
    }
}

impl Task for TorqueRegularization {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Torque
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        self.n = model.n_actuated();
        if !self.reference.is_empty() && self.reference.len() != self.n {
            return Err(TaskError::WrongDimension { task: self.name.clone(), what: "reference", expected: self.n, got: self.reference.len() });
        }
        Ok(())
    }
    fn compute(&mut self, _ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        rows.reset(self.n, self.n);
        for i in 0..self.n {
            rows.a[(i, i)] = 1.0;
            rows.set_eq(i, self.reference.get(i).copied().unwrap_or(0.0));
        }
        Ok(())
    }
}
