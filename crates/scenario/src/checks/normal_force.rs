//! Normal forces ≥ 0 (always checked): the smallest controller normal force over the run, and
//! the smallest normal force the plant sensed (per contact point, f·n with n from the
//! environment to the robot) where the plant senses contacts. The controller's forces are bounded
//! by its own friction cones; the plant's show whether the environment ever had to pull.
//!
//! The controller's forces are judged relative to their contact's largest point force at that
//! tick (at least 1 N): the reduced formulations recover the forces from their own variables, so
//! a point held at its bound 0 beside corners carrying 200 N comes out at ±5e-8 N, round-off of
//! the recovery (2e-10 of the load), not a pull.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};

/// A plant's normal force may dip this far below zero (N): solver round-off.
const SENSED_TOL: f64 = 1e-6;
/// A controller's point force may dip this fraction of its contact's largest one below zero.
const CONTROLLER_REL_TOL: f64 = 1e-9;

pub struct NormalForce {
    min: f64,
    /// The smallest point force over its contact's largest (at least 1 N), same tick.
    min_rel: f64,
    min_sensed: f64,
}

impl Default for NormalForce {
    fn default() -> Self {
        NormalForce { min: f64::INFINITY, min_rel: f64::INFINITY, min_sensed: f64::INFINITY }
    }
}

impl Monitor for NormalForce {
    fn observe(&mut self, k: &TickView<'_>) {
        for c in &k.out.contacts {
            let scale = c.normal_forces.iter().copied().fold(1.0, f64::max);
            for &f in &c.normal_forces {
                self.min = self.min.min(f);
                self.min_rel = self.min_rel.min(f / scale);
            }
        }
        for c in k.sensed {
            self.min_sensed = self.min_sensed.min(c.force.dot(&c.normal));
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.min_normal_force = if self.min.is_finite() { self.min } else { 0.0 };
        s.min_sensed_normal_force = self.min_sensed.is_finite().then_some(self.min_sensed);
        let ctrl_ok = !(self.min_rel < -CONTROLLER_REL_TOL);
        let rel = if self.min_rel.is_finite() { self.min_rel } else { 0.0 };
        let (passed, detail) = match s.min_sensed_normal_force {
            Some(p) => (ctrl_ok && p >= -SENSED_TOL, format!("min {:.3e} N ({rel:.1e} of its contact's largest), plant min {p:.3e} N", s.min_normal_force)),
            None => (ctrl_ok, format!("min {:.3e} N ({rel:.1e} of its contact's largest)", s.min_normal_force)),
        };
        s.checks.push(CheckResult { name: "normal forces ≥ 0".into(), passed, detail });
        Ok(())
    }
}
