//! `[checks.load_sharing]`: at the end, at least `min_contacts` contacts each carry `min_share`
//! of the weight (sensed vertical force on the contact's body, averaged over the last `window`
//! seconds, / m·g).
use super::{Monitor, RunEnd, TickView};
use crate::build;
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};
use crate::spec::Scenario;
use osid_rbd::Model;

pub struct LoadSharing {
    min_contacts: usize,
    min_share: f64,
    /// (contact name, frame id) and a ring buffer of the last ticks' vertical forces
    /// (row-major, one row per tick).
    contacts: Vec<(String, usize)>,
    ring: Vec<f64>,
    rows: usize,
    next: usize,
    filled: usize,
}

impl LoadSharing {
    pub fn new(sc: &Scenario, model: &Model, dt: f64) -> Result<Option<LoadSharing>, ScenarioError> {
        let Some(ls) = &sc.spec.checks.load_sharing else { return Ok(None) };
        let ls = ls.get_ref();
        let mut contacts = vec![];
        for c in &sc.spec.contacts {
            if ls.contacts.is_empty() || ls.contacts.iter().any(|n| n.get_ref() == c.name.get_ref()) {
                contacts.push((c.name.get_ref().clone(), build::frame_id(sc, model, &c.frame)?));
            }
        }
        let rows = ((ls.window / dt).round() as usize).max(1);
        let ring = vec![0.0; rows * contacts.len()];
        Ok(Some(LoadSharing { min_contacts: ls.min_contacts, min_share: ls.min_share, contacts, ring, rows, next: 0, filled: 0 }))
    }
}

impl Monitor for LoadSharing {
    fn observe(&mut self, k: &TickView<'_>) {
        let n = self.contacts.len();
        let row = self.next;
        for (j, (_, f)) in self.contacts.iter().enumerate() {
            self.ring[row * n + j] = k.touching.frame_fz(k.model, *f);
        }
        self.next = (row + 1) % self.rows;
        self.filled = (self.filled + 1).min(self.rows);
    }
    fn report(&mut self, end: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        if self.filled > 0 {
            let n = self.contacts.len();
            let w = end.model.total_mass() * end.model.gravity.linear.z.abs();
            for k in 0..n {
                let mut sum = 0.0;
                for r in 0..self.filled {
                    sum += self.ring[r * n + k];
                }
                s.load_share.insert(self.contacts[k].0.clone(), sum / self.filled as f64 / w);
            }
        }
        // A share above 1.5 m·g is no static sharing (a diverged or impacting run).
        let carrying = s.load_share.values().filter(|v| **v >= self.min_share && **v <= 1.5).count();
        let parts: Vec<_> = s.load_share.iter().map(|(k, v)| format!("{k} {:.1} %", v * 100.0)).collect();
        s.checks.push(CheckResult {
            name: "weight shared at the end".into(),
            passed: carrying >= self.min_contacts,
            detail: format!("{carrying} contacts carry ≥ {:.0} % (need {}): {}", self.min_share * 100.0, self.min_contacts, parts.join(", ")),
        });
        Ok(())
    }
}
