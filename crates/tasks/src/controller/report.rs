//! What a solve reports: each contact's forces and resultant, each task's slack and error, and
//! the levels that were infeasible.
use super::{ContactForce, TaskEntry, TaskReport};
use crate::task::ContactSlot;
use nalgebra::Vector3;
use osid_hqp::ActiveRow;

impl ContactForce {
    pub(super) fn empty() -> ContactForce {
        ContactForce { name: String::new(), points: vec![], forces: vec![], normal_forces: vec![], force: Vector3::zeros(), moment: Vector3::zeros(), cap: None }
    }
    /// This contact's forces from the stacked `f` (starting at its first component) and what
    /// follows from them, about the frame origin `origin`, reusing the storage.
    pub(super) fn write(&mut self, slot: &ContactSlot, f: &[f64], origin: Vector3<f64>, cap: Option<f64>) {
        if self.name != slot.name {
            self.name.clone_from(&slot.name);
        }
        self.forces.clear();
        self.forces.extend((0..slot.num_points).map(|k| Vector3::new(f[3 * k], f[3 * k + 1], f[3 * k + 2])));
        self.force = self.forces.iter().sum::<Vector3<f64>>();
        self.moment = slot.points.iter().zip(&self.forces).map(|(p, f)| (p - origin).cross(f)).sum::<Vector3<f64>>();
        self.normal_forces.clear();
        self.normal_forces.extend(self.forces.iter().map(|f| f.dot(&slot.normal)));
        self.points.clear();
        self.points.extend_from_slice(&slot.points);
        self.cap = cap;
    }
}

impl TaskReport {
    pub(super) fn empty() -> TaskReport {
        TaskReport { name: String::new(), priority: 0, slack: vec![], slack_norm: 0.0, active_rows: 0, error: vec![] }
    }
    /// The report of task `te` at priority `p`: `slack` its rows' slack, `active` the active rows
    /// of its level (its rows from `r0`), reusing the storage.
    pub(super) fn write(&mut self, te: &TaskEntry, p: i32, slack: &[f64], active: &[ActiveRow], r0: usize) {
        if self.name != te.task.name() {
            self.name.clear();
            self.name.push_str(te.task.name());
        }
        let nr = slack.len();
        self.priority = p;
        self.slack.clear();
        self.slack.extend_from_slice(slack);
        self.slack_norm = norm(&self.slack);
        self.active_rows = active.iter().filter(|a| a.row >= r0 && a.row < r0 + nr).count();
        self.error.clear();
        self.error.extend_from_slice(te.task.error());
    }
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Largest finite bound magnitude of a level.
pub(super) fn bound_scale(l: &osid_hqp::Level) -> f64 {
    l.lo().iter().chain(l.hi()).filter(|v| v.is_finite()).fold(0.0f64, |a, b| a.max(b.abs()))
}

/// Writes entry `*count` of an infeasibility list in place (reusing its strings) and bumps `count`.
pub(super) fn set_infeasible<'a>(list: &mut Vec<(i32, Vec<String>, f64)>, count: &mut usize, priority: i32, names: impl Iterator<Item = &'a str>, slack: f64) {
    if *count == list.len() {
        list.push((priority, Vec::new(), slack));
    }
    let e = &mut list[*count];
    *count += 1;
    e.0 = priority;
    e.2 = slack;
    let mut k = 0;
    for nm in names {
        match e.1.get_mut(k) {
            Some(s) if s == nm => {}
            Some(s) => {
                s.clear();
                s.push_str(nm);
            }
            None => e.1.push(nm.to_string()),
        }
        k += 1;
    }
    e.1.truncate(k);
}
