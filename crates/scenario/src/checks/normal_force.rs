//! Normal forces ≥ 0 (always checked): the smallest controller normal force over the run.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};

pub struct NormalForce {
    min: f64,
}

impl Default for NormalForce {
    fn default() -> Self {
        NormalForce { min: f64::INFINITY }
    }
}

impl Monitor for NormalForce {
    fn observe(&mut self, k: &TickView<'_>) {
        for c in &k.out.contacts {
            for &f in &c.normal_forces {
                self.min = self.min.min(f);
            }
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.min_normal_force = if self.min.is_finite() { self.min } else { 0.0 };
        s.checks.push(CheckResult { name: "normal forces ≥ 0".into(), passed: s.min_normal_force >= -1e-9, detail: format!("min {:.3e} N", s.min_normal_force) });
        Ok(())
    }
}
