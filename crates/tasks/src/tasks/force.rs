//! Contact-force tasks, on the stacked contact forces (3 per point, world axes):
//! * [`ForceRegularization`]: `f = 0` in least squares (minimum-norm force distribution);
//! * [`CopTask`]: a planar contact's centre of pressure at a point `p*` of its plane:
//!   `Σ_k ((p_k − p*) · t_j)(n · f_k) = 0`, `j = 1, 2`;
//! * [`NormalForceShare`]: a contact's total normal force equal to a target (N);
//! * [`ForceRate`]: each contact's resultant force within `r·dt` of the last tick's (force
//!   continuity, an inequality).
use crate::error::TaskError;
use crate::task::{ContactSlot, Space, Task, TaskContext, TaskRows};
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
        let selected = |s: &&ContactSlot| named(&self.contacts, s);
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


/// Whether a force task restricted to `names` (empty: all contacts) bounds the contact of `slot`.
fn named(names: &[String], slot: &ContactSlot) -> bool {
    names.is_empty() || names.contains(&slot.name)
}

/// Contact-force continuity: each contact's resultant force `F_c = Σ_k f_k` stays within
/// `max_rate · dt` of the controller's previous tick, per axis of the contact frame (normal `n`,
/// tangents `t₁`, `t₂`, world axes):
/// ```text
/// F_prev·a − r dt ≤ a · Σ_k f_k ≤ F_prev·a + r dt,    a ∈ {n, t₁, t₂}
/// ```
/// (3 inequality rows per contact; `F_prev` is [`TaskContext::previous`]). A contact that was not
/// in the last tick's set starts from `F_prev = 0`, so its force enters at most `r dt` per tick
/// (the controller's addition ramp caps it as well); a contact that left the set is not
/// constrained here (the removal ramp took its force to zero). Before the first solve there is no
/// previous force and the task has no rows.
///
/// The bound is what keeps a strict hierarchy continuous across a change of the contact set:
/// the levels below the contacts are often nearly singular with several contacts (the CoM and
/// the trunk over four limbs), and a solve of the new shape can otherwise land on another
/// solution of them, with a force spike of one tick. Placed below the limits and above the
/// motion tasks, the rate bound is met unless the levels above it need a faster change, and a
/// violation then shows as this task's slack.
pub struct ForceRate {
    name: String,
    /// Largest change of a contact's resultant force per second, per axis (N/s).
    pub max_rate: f64,
    /// Restrict to these contacts (empty: all).
    pub contacts: Vec<String>,
}

impl ForceRate {
    pub fn new(name: &str, max_rate: f64) -> Self {
        ForceRate { name: name.into(), max_rate, contacts: vec![] }
    }
}

impl Task for ForceRate {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Force
    }
    fn check(&mut self, _model: &osid_rbd::Model) -> Result<(), TaskError> {
        if !(self.max_rate.is_finite() && self.max_rate > 0.0) {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: format!("max_rate must be finite and > 0 (got {})", self.max_rate) });
        }
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let lay = ctx.contacts;
        if ctx.previous.is_empty() {
            rows.reset(0, lay.nf);
            return Ok(());
        }
        let selected = |s: &&ContactSlot| named(&self.contacts, s);
        let m = 3 * lay.slots.iter().filter(selected).count();
        rows.reset(m, lay.nf);
        let step = self.max_rate * ctx.dt;
        let mut i = 0;
        for s in lay.slots.iter().filter(selected) {
            let prev = ctx.previous.iter().find(|c| c.name == s.name).map(|c| c.force).unwrap_or_else(Vector3::zeros);
            for a in [s.normal, s.t1, s.t2] {
                for k in 0..s.num_points {
                    for c in 0..3 {
                        rows.a[(i, s.offset + 3 * k + c)] = a[c];
                    }
                }
                let p = prev.dot(&a);
                rows.lo[i] = p - step;
                rows.hi[i] = p + step;
                i += 1;
            }
        }
        Ok(())
    }
}
