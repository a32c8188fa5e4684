//! `min_base_height`: the floating base never went below this height (the robot did not fall).
//! The smallest height is reported on every run.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};
use crate::spec::ChecksSpec;

pub struct BaseHeight {
    min: f64,
    limit: Option<f64>,
}

impl BaseHeight {
    pub fn new(c: &ChecksSpec) -> BaseHeight {
        BaseHeight { min: f64::INFINITY, limit: c.min_base_height }
    }
}

impl Monitor for BaseHeight {
    fn observe(&mut self, k: &TickView<'_>) {
        let h = if k.model.has_free_flyer { k.q[2] } else { 0.0 };
        self.min = self.min.min(h);
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.min_base_height = self.min;
        if let Some(h) = self.limit {
            s.checks.push(CheckResult {
                name: "did not fall".into(),
                passed: s.min_base_height >= h,
                detail: format!("min base height {:.4} m (≥ {h})", s.min_base_height),
            });
        }
        Ok(())
    }
}
