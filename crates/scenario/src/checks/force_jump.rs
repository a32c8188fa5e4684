//! `max_force_jump`: no contact's total normal force (controller, Σ over its points) changes by
//! more than this in one tick, through every contact switch (a contact added by the timeline
//! starts from zero, one removed drops to zero). The largest jump is reported on every run.
use super::{Monitor, Peak, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::RunSummary;
use crate::spec::ChecksSpec;
use std::collections::BTreeMap;

pub struct ForceJump {
    /// Last tick's total normal force per contact.
    last: BTreeMap<String, f64>,
    peak: Peak,
    limit: Option<f64>,
}

impl ForceJump {
    pub fn new(c: &ChecksSpec) -> ForceJump {
        ForceJump { last: BTreeMap::new(), peak: Peak::default(), limit: c.max_force_jump.as_ref().map(|f| *f.get_ref()) }
    }
}

impl Monitor for ForceJump {
    fn observe(&mut self, k: &TickView<'_>) {
        for c in &k.out.contacts {
            let fz: f64 = c.normal_forces.iter().sum();
            match self.last.get_mut(&c.name) {
                Some(prev) => {
                    self.peak.raise(&c.name, (fz - *prev).abs(), k.t);
                    *prev = fz;
                }
                None => {
                    // The initial contacts at tick 0 do not jump.
                    if k.tick > 0 {
                        self.peak.raise(&c.name, fz.abs(), k.t);
                    }
                    self.last.insert(c.name.clone(), fz);
                }
            }
        }
        // A contact that left the set drops to zero force.
        for (n, prev) in &self.last {
            if !k.out.contacts.iter().any(|c| &c.name == n) {
                self.peak.raise(n, prev.abs(), k.t);
            }
        }
        self.last.retain(|n, _| k.out.contacts.iter().any(|c| &c.name == n));
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        let what = |n: &str, t: f64, max: f64| format!("max {max:.2} N/tick on {n} at t = {t:.3} s");
        let check = self.peak.report(&mut s.max_force_jump, &mut s.force_jump_at, self.limit, "no contact force jump", what);
        s.checks.extend(check);
        Ok(())
    }
}
