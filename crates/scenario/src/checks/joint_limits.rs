//! `joint_limits = true`: no actuated joint crossed its position limit (tolerance 1e-6 rad).
//! The largest violation is reported on every run.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};
use crate::spec::ChecksSpec;
use osid_rbd::Model;

pub struct JointLimits {
    /// `idx_q` of the bounded (not continuous) actuated joints.
    joints: Vec<usize>,
    max_violation: f64,
    check: bool,
}

impl JointLimits {
    pub fn new(c: &ChecksSpec, model: &Model) -> JointLimits {
        let first = if model.has_free_flyer { 2 } else { 1 };
        let joints = (first..model.njoints).filter(|&j| model.nvs[j] == 1 && model.nqs[j] != 2).map(|j| model.idx_q[j]).collect();
        JointLimits { joints, max_violation: 0.0, check: c.joint_limits }
    }
}

impl Monitor for JointLimits {
    fn observe(&mut self, k: &TickView<'_>) {
        for &iq in &self.joints {
            let (lo, hi) = (k.model.lower_position_limit[iq], k.model.upper_position_limit[iq]);
            let x = k.q[iq];
            self.max_violation = self.max_violation.max(lo - x).max(x - hi);
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.max_limit_violation = self.max_violation;
        if self.check {
            s.checks.push(CheckResult {
                name: "joint limits respected".into(),
                passed: s.max_limit_violation <= 1e-6,
                detail: format!("max violation {:.2e} rad", s.max_limit_violation.max(0.0)),
            });
        }
        Ok(())
    }
}
