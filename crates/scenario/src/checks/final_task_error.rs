//! `final_task_error = { task = ε }`: each task's error norm on the last tick at most ε.
use super::{Monitor, RunEnd};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary, norm};
use crate::spec::ChecksSpec;
use std::collections::BTreeMap;

pub struct FinalTaskError {
    limits: BTreeMap<String, f64>,
}

impl FinalTaskError {
    pub fn new(c: &ChecksSpec) -> FinalTaskError {
        FinalTaskError { limits: c.final_task_error.clone() }
    }
}

impl Monitor for FinalTaskError {
    fn report(&mut self, end: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        for r in &end.out.tasks {
            if !r.error.is_empty() {
                s.final_task_error.insert(r.name.clone(), norm(&r.error));
            }
        }
        for (task, eps) in &self.limits {
            let e = s.final_task_error.get(task).copied();
            s.checks.push(CheckResult {
                name: format!("final error of {task}"),
                passed: e.is_some_and(|e| e <= *eps),
                detail: match e {
                    Some(e) => format!("{e:.3e} (≤ {eps})"),
                    None => "task absent at the end".into(),
                },
            });
        }
        Ok(())
    }
}
