//! `timeline_completed`: every timeline step fired.
use super::{Monitor, RunEnd};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};

pub struct TimelineCompleted;

impl Monitor for TimelineCompleted {
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.checks.push(CheckResult {
            name: "timeline completed".into(),
            passed: s.steps_fired == s.steps_total,
            detail: format!("{}/{} steps", s.steps_fired, s.steps_total),
        });
        Ok(())
    }
}
