//! Contact-force tasks, on the stacked contact forces (3 per point, world axes):
//! * [`ForceRegularization`]: `f = 0` in least squares (minimum-norm force distribution);
//! * [`CopTask`]: a planar contact's centre of pressure at a point `p*` of its plane:
//!   `Σ_k ((p_k − p*) · t_j)(n · f_k) = 0`, `j = 1, 2`;
//! * [`NormalForceShare`]: a contact's total normal force equal to a target (N).
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use nalgebra::Vector3;

pub struct ForceRegularization {
    name: String,
    /// Restrict to these contacts (empty: all).
    pub contacts: Vec<String>,
}

impl ForceRegularization {
    pub fn new(name: &str) -> Self {
        ForceRegularization { name: name.into(), contacts: vec![] }
    }
}

impl Task for ForceRegularization {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Force
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let lay = ctx.contacts;
        let selected = |s: &&crate::task::ContactSlot| self.contacts.is_empty() || self.contacts.contains(&s.name);
        let m: usize = lay.slots.iter().filter(selected).map(|s| 3 * s.num_points).sum();
        rows.reset(m, lay.nf);
        let mut i = 0;
        for s in lay.slots.iter().filter(selected) {
            for k in 0..3 * s.num_points {
                rows.a[(i, s.offset + k)] = 1.0;
                rows.set_eq(i, 0.0);
                i += 1;
            }
        }
        Ok(())
    }
}

pub struct CopTask {
    name: String,
    pub contact: String,
    /// Desired CoP in world coordinates (projected on the contact plane).
    pub target: Vector3<f64>,
}

impl CopTask {
    pub fn new(name: &str, contact: &str, target: Vector3<f64>) -> Self {
        CopTask { name: name.into(), contact: contact.into(), target }
    }
}

impl Task for CopTask {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Force
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let s = ctx.contacts.slot(&self.contact).ok_or_else(|| TaskError::UnknownContact(self.contact.clone()))?;
        rows.reset(2, ctx.contacts.nf);
        for (j, t) in [s.t1, s.t2].iter().enumerate() {
            for (k, p) in s.points.iter().enumerate() {
                let w = (p - self.target).dot(t);
                for c in 0..3 {
                    rows.a[(j, s.offset + 3 * k + c)] = w * s.normal[c];
                }
            }
            rows.set_eq(j, 0.0);
        }
        Ok(())
    }
}

pub struct NormalForceShare {
    name: String,
    pub contact: String,
    pub target: f64,
}

impl NormalForceShare {
    pub fn new(name: &str, contact: &str, target: f64) -> Self {
        NormalForceShare { name: name.into(), contact: contact.into(), target }
    }
}

impl Task for NormalForceShare {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Force
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let s = ctx.contacts.slot(&self.contact).ok_or_else(|| TaskError::UnknownContact(self.contact.clone()))?;
        rows.reset(1, ctx.contacts.nf);
        for k in 0..s.num_points {
            for c in 0..3 {
                rows.a[(0, s.offset + 3 * k + c)] = s.normal[c];
            }
        }
        rows.set_eq(0, self.target);
        Ok(())
    }
}
