//! Normal forces ≥ 0 (always checked): the smallest controller normal force over the run, and
//! the smallest normal force the plant sensed (per contact point, f·n with n from the
//! environment to the robot) where the plant senses contacts. The controller's forces are bounded
//! by its own friction cones; the plant's show whether the environment ever had to pull.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};

/// A plant's normal force may dip this far below zero (N): solver round-off.
const SENSED_TOL: f64 = 1e-6;

pub struct NormalForce {
    min: f64,
    min_sensed: f64,
}

impl Default for NormalForce {
    fn default() -> Self {
        NormalForce { min: f64::INFINITY, min_sensed: f64::INFINITY }
    }
}

impl Monitor for NormalForce {
    fn observe(&mut self, k: &TickView<'_>) {
        for c in &k.out.contacts {
            for &f in &c.normal_forces {
                self.min = self.min.min(f);
            }
        }
        for c in k.sensed {
            self.min_sensed = self.min_sensed.min(c.force.dot(&c.normal));
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.min_normal_force = if self.min.is_finite() { self.min } else { 0.0 };
        s.min_sensed_normal_force = self.min_sensed.is_finite().then_some(self.min_sensed);
        let (passed, detail) = match s.min_sensed_normal_force {
            Some(p) => (s.min_normal_force >= -1e-9 && p >= -SENSED_TOL, format!("min {:.3e} N, plant min {p:.3e} N", s.min_normal_force)),
            None => (s.min_normal_force >= -1e-9, format!("min {:.3e} N", s.min_normal_force)),
        };
        s.checks.push(CheckResult { name: "normal forces ≥ 0".into(), passed, detail });
        Ok(())
    }
}
