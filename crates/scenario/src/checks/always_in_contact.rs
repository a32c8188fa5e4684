//! `always_in_contact = [frames]`: each frame's body carries at least 1 N (sensed, vertical) on
//! every tick.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};
use crate::spec::ChecksSpec;
use osid_rbd::Model;
use std::collections::BTreeMap;

pub struct AlwaysInContact {
    frames: Vec<(String, usize)>,
    /// Ticks without contact, by frame name.
    missed: BTreeMap<String, usize>,
}

impl AlwaysInContact {
    pub fn new(c: &ChecksSpec, model: &Model) -> Result<Option<AlwaysInContact>, ScenarioError> {
        let mut frames = vec![];
        for n in &c.always_in_contact {
            let f = model.frame_id(n).map_err(|_| ScenarioError::Other(format!("[checks] always_in_contact: unknown frame `{n}`")))?;
            frames.push((n.clone(), f));
        }
        let missed = frames.iter().map(|(n, _)| (n.clone(), 0)).collect();
        Ok((!frames.is_empty()).then_some(AlwaysInContact { frames, missed }))
    }
}

impl Monitor for AlwaysInContact {
    fn observe(&mut self, k: &TickView<'_>) {
        for (n, f) in &self.frames {
            if k.touching.frame_fz(k.model, *f) < 1.0
                && let Some(m) = self.missed.get_mut(n)
            {
                *m += 1;
            }
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        for (n, missed) in &self.missed {
            s.checks.push(CheckResult { name: format!("{n} always in contact"), passed: *missed == 0, detail: format!("{missed} ticks without contact") });
        }
        Ok(())
    }
}
