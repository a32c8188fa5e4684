//! The retargeted clip `q*(t)`: the geometric retargeting (4.1)–(4.2) of a recording's window,
//! sampled at run time by interpolation (the base's placement on its Lie group, by
//! `q_k ⊕ s (q_{k+1} ⊖ q_k)`).
use super::spec::ImitationSpec;
use crate::error::ScenarioError;
use crate::spec::Scenario;
use osid_imitation::{BodyError, Calibration, RetargetOptions, hrp2c_cmu_links, retarget, standing};
use osid_mocap::{NodeMap, ReadOptions, Up};
use osid_rbd::Model;
use std::sync::Arc;

pub(super) struct Clip {
    /// Clip times (s) and configurations of the retargeted frames.
    times: Vec<f64>,
    q: Vec<Vec<f64>>,
    /// The initial configuration the reference blends from.
    q0: Vec<f64>,
    pub blend: f64,
    /// Clip seconds per run second.
    pub rate: f64,
    pub bodies: Vec<BodyError>,
    /// Workspace: a tangent vector.
    dv: Vec<f64>,
}

impl Clip {
    /// Reads the clip, calibrates it (4.4) at the robot standing on `spec.sole` and retargets
    /// the window `[start, end]` every `stride` frames.
    pub fn retarget(sc: &Scenario, spec: &ImitationSpec, model: &Arc<Model>, q0: &[f64]) -> Result<Clip, ScenarioError> {
        let path = osid_mocap::data_dir().join(spec.clip.get_ref());
        let at = |m: String| sc.err_at(&spec.clip, m);
        let up: Up = spec.up.get_ref().parse().map_err(|m| sc.err_at(&spec.up, format!("imitation.{m}")))?;
        let nodes = spec.nodes.as_ref().map(|n| NodeMap { nodes: n.iter().map(|(k, v)| (k.clone(), v.clone())).collect(), bones: vec![] });
        let rec = osid_mocap::open(&path, &ReadOptions { nodes, up, max_gap: spec.max_gap, ..Default::default() })
            .map_err(|e| at(format!("imitation.clip: {e} (the recordings folder is ${}, else ../shared/data/mocap)", osid_mocap::DATA_DIR_VAR)))?;
        let fps = 1.0 / rec.frame_time();
        let first = (*spec.start.get_ref() * fps).round() as usize;
        let end = (*spec.end.get_ref() * fps).round() as usize + 1;
        if end > rec.frames() {
            return Err(sc.err_at(&spec.end, format!("imitation.end: the clip lasts {:.2} s", rec.time(rec.frames().saturating_sub(1)))));
        }
        let q_ref = standing(model, &spec.sole).map_err(|e| at(format!("imitation: {e}")))?;
        let calib = Calibration::new(rec.as_ref(), model, hrp2c_cmu_links(), spec.calibration_frame, &q_ref).map_err(|e| at(format!("imitation calibration: {e}")))?;
        let opts = RetargetOptions { first: first.max(1), end: Some(end), stride: spec.stride, ..Default::default() };
        let r = retarget(rec.as_ref(), model, &calib, &q_ref, &opts).map_err(|e| at(format!("imitation retargeting: {e}")))?;
        Ok(Clip { times: r.times, q: r.q, q0: q0.to_vec(), blend: spec.blend, rate: spec.rate, bodies: r.bodies, dv: vec![0.0; model.nv] })
    }

    pub fn len(&self) -> usize {
        self.q.len()
    }

    /// The run time at which the window ends (the last frame is held after it).
    pub fn end(&self) -> f64 {
        self.blend + (self.times[self.times.len() - 1] - self.times[0]) / self.rate
    }

    /// `q*(t)` into `out`: during the blend, from the initial configuration to the first frame
    /// (minimum jerk); then the frames interpolated at the clip time `start + rate (t − blend)`;
    /// the last frame after the window.
    pub fn sample(&mut self, model: &Model, t: f64, out: &mut [f64]) -> Result<(), ScenarioError> {
        if t < self.blend {
            let (w, _, _) = osid_tasks::min_jerk(t, 0.0, self.blend);
            return between(model, &self.q0, &self.q[0], w, &mut self.dv, out);
        }
        let tc = self.times[0] + (t - self.blend) * self.rate;
        let k = self.times.partition_point(|&x| x <= tc).max(1);
        if k >= self.times.len() {
            out.copy_from_slice(&self.q[self.q.len() - 1]);
            return Ok(());
        }
        let s = ((tc - self.times[k - 1]) / (self.times[k] - self.times[k - 1])).clamp(0.0, 1.0);
        between(model, &self.q[k - 1], &self.q[k], s, &mut self.dv, out)
    }
}

/// `a ⊕ s (b ⊖ a)` into `out`.
fn between(model: &Model, a: &[f64], b: &[f64], s: f64, dv: &mut [f64], out: &mut [f64]) -> Result<(), ScenarioError> {
    osid_rbd::difference(model, a, b, dv)?;
    dv.iter_mut().for_each(|x| *x *= s);
    osid_rbd::integrate(model, a, dv, out)?;
    Ok(())
}
