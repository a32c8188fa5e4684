//! `max_contact_transient`: when the timeline adds a contact, the plant's normal force on the
//! contact's body (sensed, Σ f·n over the body's contact points) stays within this much (N) of
//! the controller's normal force on that body (Σ over its active contacts' points), from
//! [`LOOKBACK`] before the addition (the touchdown that a `when = { contact }` step waits for
//! comes a tick or more before the contact is added) to [`WINDOW`] after it. A soft landing keeps
//! the two together (the controller's force ramps, the plant's follows); an impact shows as a
//! sensed peak far above the ramp. The largest excess, the peak sensed force and where they
//! occurred are reported on every run whose plant senses contacts.
use super::{Monitor, Peak, RunEnd, TickView};
use crate::build;
use crate::error::ScenarioError;
use crate::session::RunSummary;
use crate::spec::Scenario;
use osid_rbd::Model;
use std::collections::VecDeque;

/// Seconds after a contact's addition over which its transient is measured.
pub const WINDOW: f64 = 1.0;
/// Seconds before the addition included in the measure.
pub const LOOKBACK: f64 = 0.1;

/// One declared contact's state.
struct Tracked {
    name: String,
    /// The joint of the contact frame's body.
    joint: usize,
    active: bool,
    /// Time of the last addition, while in its window.
    added: Option<f64>,
    /// The last [`LOOKBACK`] s of (t, sensed, sensed − planned) on the body.
    recent: VecDeque<(f64, f64, f64)>,
}

pub struct ContactTransient {
    tracked: Vec<Tracked>,
    excess: Peak,
    sensed: Peak,
    limit: Option<f64>,
}

impl ContactTransient {
    pub fn new(sc: &Scenario, model: &Model, dt: f64) -> Result<ContactTransient, ScenarioError> {
        let cap = (LOOKBACK / dt).ceil() as usize + 2;
        let mut tracked = vec![];
        for c in &sc.spec.contacts {
            let joint = model.frames[build::frame_id(sc, model, &c.frame)?].parent_joint;
            tracked.push(Tracked { name: c.name.get_ref().clone(), joint, active: false, added: None, recent: VecDeque::with_capacity(cap) });
        }
        let limit = sc.spec.checks.max_contact_transient.as_ref().map(|f| *f.get_ref());
        Ok(ContactTransient { tracked, excess: Peak::default(), sensed: Peak::default(), limit })
    }

    /// The controller's total normal force on the body of `joint` (N).
    fn planned(&self, k: &TickView<'_>, joint: usize) -> f64 {
        let on_body = |name: &str| self.tracked.iter().any(|c| c.name == name && c.joint == joint);
        k.out.contacts.iter().filter(|c| on_body(&c.name)).flat_map(|c| c.normal_forces.iter()).sum()
    }

    /// Raises the peaks with contact `i`'s recent samples (its touchdown before the addition).
    fn raise_recent(&mut self, i: usize) {
        let c = &self.tracked[i];
        for &(t, sensed, excess) in &c.recent {
            self.sensed.raise(&c.name, sensed, t);
            self.excess.raise(&c.name, excess, t);
        }
    }
}

impl Monitor for ContactTransient {
    fn observe(&mut self, k: &TickView<'_>) {
        for i in 0..self.tracked.len() {
            let joint = self.tracked[i].joint;
            let sensed: f64 = k.sensed.iter().filter(|c| c.joint == joint).map(|c| c.force.dot(&c.normal)).sum();
            let excess = sensed - self.planned(k, joint);
            let active = k.out.contacts.iter().any(|c| c.name == self.tracked[i].name);
            let c = &mut self.tracked[i];
            let added = active && !c.active && k.tick > 0;
            c.active = active;
            if c.recent.len() == c.recent.capacity() {
                c.recent.pop_front();
            }
            c.recent.push_back((k.t, sensed, excess));
            while c.recent.front().is_some_and(|(t, _, _)| k.t - t > LOOKBACK) {
                c.recent.pop_front();
            }
            if added {
                c.added = Some(k.t);
                self.raise_recent(i);
            }
            let c = &mut self.tracked[i];
            c.added = c.added.filter(|t0| k.t - t0 <= WINDOW);
            if c.added.is_some() {
                self.sensed.raise(&c.name, sensed, k.t);
                self.excess.raise(&c.name, excess, k.t);
            }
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
