//! `max_slip` over `slip_frames`: the horizontal displacement of each frame from its initial
//! position, largest over the run (reported whenever `slip_frames` is set). The positions are the
//! plant's: the kinematics of the state the plant measured (simulator, external plant) that the
//! controller saw this tick, not of a state the controller predicted.
use super::{Monitor, RunEnd, TickView};
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};
use crate::spec::ChecksSpec;
use nalgebra::Vector3;
use osid_rbd::{Data, Model};
use std::collections::BTreeMap;

pub struct Slip {
    /// (name, frame, initial world position).
    frames: Vec<(String, usize, Vector3<f64>)>,
    max: BTreeMap<String, f64>,
    limit: Option<f64>,
}

impl Slip {
    pub fn new(c: &ChecksSpec, model: &Model, data: &mut Data, q0: &[f64]) -> Result<Option<Slip>, ScenarioError> {
        let mut frames = vec![];
        for n in &c.slip_frames {
            let f = model.frame_id(n).map_err(|_| ScenarioError::Other(format!("[checks] slip_frames: unknown frame `{n}`")))?;
            osid_rbd::forward_kinematics(model, data, q0).ok();
            frames.push((n.clone(), f, osid_rbd::frame_placement(model, data, f).translation));
        }
        Ok((!frames.is_empty()).then_some(Slip { frames, max: BTreeMap::new(), limit: c.max_slip }))
    }
}

impl Monitor for Slip {
    fn observe(&mut self, k: &TickView<'_>) {
        for (n, f, p0) in &self.frames {
            let p = osid_rbd::frame_placement(k.model, k.data, *f).translation;
            let d = ((p.x - p0.x).powi(2) + (p.y - p0.y).powi(2)).sqrt();
            let e = self.max.entry(n.clone()).or_insert(0.0);
            *e = e.max(d);
        }
    }
    fn report(&mut self, _: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        s.max_slip = self.max.clone();
        if let Some(m) = self.limit {
            for (n, d) in &s.max_slip {
                s.checks.push(CheckResult { name: format!("slip of {n}"), passed: *d <= m, detail: format!("{:.2} mm (≤ {} mm)", d * 1e3, m * 1e3) });
            }
        }
        Ok(())
    }
}
