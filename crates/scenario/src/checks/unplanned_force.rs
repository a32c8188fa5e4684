//! `max_unplanned_force`: no body other than a declared contact's body (any of `[[contacts]]`,
//! active or not) takes more than this force (sensed, norm of the sum over the body's contact
//! points). The largest such force is reported on every run.
use super::{Monitor, Peak, RunEnd, TickView};
use crate::build;
use crate::error::ScenarioError;
use crate::session::RunSummary;
use crate::spec::Scenario;
use nalgebra::Vector3;
use osid_rbd::Model;

pub struct UnplannedForce {
    /// Joints (bodies) of the declared contact frames.
    declared: Vec<usize>,
    /// Reused per-body force sums of a tick.
    body_force: Vec<(usize, Vector3<f64>)>,
    /// The largest force, on which body (joint name) and when.
    peak: Peak,
    limit: Option<f64>,
}

impl UnplannedForce {
    pub fn new(sc: &Scenario, model: &Model) -> Result<UnplannedForce, ScenarioError> {
        let mut declared: Vec<usize> = vec![];
        for c in &sc.spec.contacts {
            let j = model.frames[build::frame_id(sc, model, &c.frame)?].parent_joint;
            if !declared.contains(&j) {
                declared.push(j);
            }
        }
        let limit = sc.spec.checks.max_unplanned_force.as_ref().map(|f| *f.get_ref());
        Ok(UnplannedForce { declared, body_force: Vec::with_capacity(16), peak: Peak::default(), limit })
    }
}

impl Monitor for UnplannedForce {
    fn observe(&mut self, k: &TickView<'_>) {
        self.body_force.clear();
        for c in k.sensed.iter().filter(|c| !self.declared.contains(&c.joint)) {
            match self.body_force.iter_mut().find(|(j, _)| *j == c.joint) {
                Some((_, s)) => *s += c.force,
                None => self.body_force.push((c.joint, c.force)),
            }
        }
        for (j, f) in &self.body_force {
            let n = f.norm();
            let n = if n.is_finite() { n } else { f64::INFINITY };
            self.peak.raise(&k.model.names[*j], n, k.t);
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        let what = |b: &str, t: f64, max: f64| format!("max {max:.1} N on {b} at t = {t:.3} s");
        let check = self.peak.report(&mut s.max_unplanned_force, &mut s.unplanned_contact, self.limit, "no unplanned contact", what);
        s.checks.extend(check);
        Ok(())
    }
}
