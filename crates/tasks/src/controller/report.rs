//! What a solve reports: each contact's forces and resultant, each task's slack and error, and
//! the levels that were infeasible.
use super::levels::{Levels, Member};
use super::{ContactForce, SolveStatus, TaskEntry, TaskReport};
use crate::task::ContactSlot;
use nalgebra::Vector3;
use osid_hqp::{ActiveRow, Solution};

/// Every task's report, level by level (level `li + 1` holds priority `levels.prios[li]`), into
/// `reports` (storage reused); the priorities with a task whose slack exceeds `tol` (scaled by
/// 1 + the level's largest bound) are appended to the infeasibility list (`*ninf` entries used).
pub(crate) fn task_reports(levels: &Levels, tasks: &[TaskEntry], sol: &Solution, tol: f64, reports: &mut Vec<TaskReport>, infeasible: &mut Vec<(i32, Vec<String>, f64)>, ninf: &mut usize) {
    let mut ntask = 0;
    for (li, (p, members)) in levels.prios.iter().zip(&levels.members).enumerate() {
        let first = ntask;
        for &Member { task, row0, rows } in members {
            if ntask == reports.len() {
                reports.push(TaskReport::empty());
            }
            reports[ntask].write(&tasks[task], *p, &sol.slacks[li + 1][row0..row0 + rows], &sol.active[li + 1], row0);
            ntask += 1;
        }
        let scale = 1.0 + bound_scale(levels.hier.level(li + 1));
        let reps = &reports[first..ntask];
        if reps.iter().any(|r| r.slack_norm > tol * scale) {
            let names = reps.iter().filter(|r| r.slack_norm > tol * scale).map(|r| r.name.as_str());
            set_infeasible(infeasible, ninf, *p, names, sol.slack_norms[li + 1]);
        }
    }
    reports.truncate(ntask);
}

/// The solve's status from the solution and the first `ninf` entries of the infeasibility list
/// (whose storage goes back to `spare` when it is not used).
pub(crate) fn status(sol: &Solution, mut infeasible: Vec<(i32, Vec<String>, f64)>, ninf: usize, spare: &mut Vec<(i32, Vec<String>, f64)>) -> SolveStatus {
    if sol.status == osid_hqp::Status::IterationLimit {
        *spare = infeasible;
        SolveStatus::IterationLimit
    } else if ninf == 0 {
        *spare = infeasible;
        SolveStatus::Optimal
    } else {
        infeasible.truncate(ninf);
        SolveStatus::Infeasible(infeasible)
    }
}

impl ContactForce {
    pub(crate) fn empty() -> ContactForce {
        ContactForce { name: String::new(), points: vec![], forces: vec![], normal_forces: vec![], force: Vector3::zeros(), moment: Vector3::zeros(), cap: None }
    }
    /// This contact's forces from the stacked `f` (starting at its first component) and what
    /// follows from them, about the frame origin `origin`, reusing the storage.
    pub(crate) fn write(&mut self, slot: &ContactSlot, f: &[f64], origin: Vector3<f64>, cap: Option<f64>) {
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
    pub(crate) fn empty() -> TaskReport {
        TaskReport { name: String::new(), priority: 0, slack: vec![], slack_norm: 0.0, active_rows: 0, error: vec![] }
    }
    /// The report of task `te` at priority `p`: `slack` its rows' slack, `active` the active rows
    /// of its level (its rows from `r0`), reusing the storage.
    pub(crate) fn write(&mut self, te: &TaskEntry, p: i32, slack: &[f64], active: &[ActiveRow], r0: usize) {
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
pub(crate) fn bound_scale(l: &osid_hqp::Level) -> f64 {
    l.lo().iter().chain(l.hi()).filter(|v| v.is_finite()).fold(0.0f64, |a, b| a.max(b.abs()))
}

/// Writes entry `*count` of an infeasibility list in place (reusing its strings) and bumps `count`.
pub(crate) fn set_infeasible<'a>(list: &mut Vec<(i32, Vec<String>, f64)>, count: &mut usize, priority: i32, names: impl Iterator<Item = &'a str>, slack: f64) {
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
