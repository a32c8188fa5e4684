//! `max_contact_transient`: when the timeline adds a contact, the plant's normal force on the
//! contact's body (sensed, Σ f·n over the body's contact points) stays within this much (N) of
//! the controller's normal force on that body (Σ over its active contacts' points) during the
//! [`WINDOW`] after the addition. A soft landing keeps the two together (the controller's force
//! ramps, the plant's follows); an impact shows as a sensed peak far above the ramp. The largest
//! excess, the peak sensed force and where they occurred are reported on every run whose plant
//! senses contacts.
use super::{Monitor, Peak, RunEnd, TickView};
use crate::build;
use crate::error::ScenarioError;
use crate::session::RunSummary;
use crate::spec::Scenario;
use osid_rbd::Model;

/// Seconds after a contact's addition over which its transient is measured.
pub const WINDOW: f64 = 1.0;

pub struct ContactTransient {
    /// (contact name, body joint) of every declared contact.
    bodies: Vec<(String, usize)>,
    /// Contacts active on the last tick.
    active: Vec<String>,
    /// Contacts in their window: (name, body joint, time added).
    open: Vec<(String, usize, f64)>,
    excess: Peak,
    sensed: Peak,
    limit: Option<f64>,
}

impl ContactTransient {
    pub fn new(sc: &Scenario, model: &Model) -> Result<ContactTransient, ScenarioError> {
        let mut bodies = vec![];
        for c in &sc.spec.contacts {
            bodies.push((c.name.get_ref().clone(), model.frames[build::frame_id(sc, model, &c.frame)?].parent_joint));
        }
        let limit = sc.spec.checks.max_contact_transient.as_ref().map(|f| *f.get_ref());
        Ok(ContactTransient { bodies, active: vec![], open: vec![], excess: Peak::default(), sensed: Peak::default(), limit })
    }

    /// Opens a window for each contact that appeared on this tick (not the initial ones).
    fn open_added(&mut self, k: &TickView<'_>) {
        for c in &k.out.contacts {
            let added = k.tick > 0 && !self.active.contains(&c.name);
            if let Some((_, j)) = self.bodies.iter().find(|(n, _)| *n == c.name).filter(|_| added) {
                self.open.push((c.name.clone(), *j, k.t));
            }
        }
        self.active.clear();
        self.active.extend(k.out.contacts.iter().map(|c| c.name.clone()));
    }

    /// The controller's total normal force on the body of `joint` (N).
    fn planned(&self, k: &TickView<'_>, joint: usize) -> f64 {
        let on_body = |name: &str| self.bodies.iter().any(|(n, j)| n == name && *j == joint);
        k.out.contacts.iter().filter(|c| on_body(&c.name)).flat_map(|c| c.normal_forces.iter()).sum()
    }
}

impl Monitor for ContactTransient {
    fn observe(&mut self, k: &TickView<'_>) {
        self.open_added(k);
        self.open.retain(|(_, _, t0)| k.t - t0 <= WINDOW);
        for i in 0..self.open.len() {
            let (name, joint) = (self.open[i].0.clone(), self.open[i].1);
            let sensed: f64 = k.sensed.iter().filter(|c| c.joint == joint).map(|c| c.force.dot(&c.normal)).sum();
            self.sensed.raise(&name, sensed, k.t);
            self.excess.raise(&name, sensed - self.planned(k, joint), k.t);
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.max_contact_sensed_peak = self.sensed.max;
        let what = |n: &str, t: f64, max: f64| format!("max {max:.1} N above the controller's on {n} at t = {t:.3} s");
        let check = self.excess.report(&mut s.max_contact_transient, &mut s.contact_transient_at, self.limit, "soft contact additions", what);
        s.checks.extend(check);
        Ok(())
    }
}
