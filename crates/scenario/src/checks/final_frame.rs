//! `[[checks.final_frame]]`: a frame ends at height `z` (within `tol`), optionally with its
//! (x, y) inside a box and its body carrying at least `min_force` (sensed, vertical).
use super::{Monitor, RunEnd};
use crate::build;
use crate::error::ScenarioError;
use crate::session::{CheckResult, RunSummary};
use crate::spec::{FinalFrameCheck, Scenario};
use osid_rbd::{Data, Model};

pub struct FinalFrame {
    frames: Vec<(FinalFrameCheck, usize)>,
    data: Data,
}

impl FinalFrame {
    pub fn new(sc: &Scenario, model: &Model) -> Result<Option<FinalFrame>, ScenarioError> {
        let mut frames = vec![];
        for f in &sc.spec.checks.final_frame {
            frames.push((f.clone(), build::frame_id(sc, model, &f.frame)?));
        }
        Ok((!frames.is_empty()).then(|| FinalFrame { frames, data: model.create_data() }))
    }
}

/// The check of one frame ending at world position `p` with vertical force `fz` on its body.
fn check(f: &FinalFrameCheck, p: [f64; 3], fz: f64) -> CheckResult {
    let (z, tol) = (*f.z.get_ref(), *f.tol.get_ref());
    let mut ok = (p[2] - z).abs() <= tol;
    let mut detail = format!("z = {:.4} m, {:+.1} mm from {z} (tol {:.0} mm)", p[2], (p[2] - z) * 1e3, tol * 1e3);
    if let (Some(lo), Some(hi)) = (f.xy_lo, f.xy_hi) {
        let inside = p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1];
        ok &= inside;
        detail += &format!(", (x, y) = ({:.3}, {:.3}) {} [{lo:?}, {hi:?}]", p[0], p[1], if inside { "in" } else { "NOT in" });
    }
    if let Some(mf) = &f.min_force {
        ok &= fz >= *mf.get_ref();
        detail += &format!(", contact force {fz:.1} N (≥ {})", mf.get_ref());
    }
    CheckResult { name: format!("{} at the end", f.frame.get_ref()), passed: ok, detail }
}

impl Monitor for FinalFrame {
    fn report(&mut self, end: &RunEnd<'_>, s: &mut RunSummary) -> Result<(), ScenarioError> {
        osid_rbd::forward_kinematics(end.model, &mut self.data, end.q)?;
        for (f, id) in &self.frames {
            let p = osid_rbd::frame_placement(end.model, &self.data, *id).translation;
            s.final_frames.insert(f.frame.get_ref().clone(), ([p.x, p.y, p.z], end.touching.frame_fz(end.model, *id)));
        }
        for (f, _) in &self.frames {
            if let Some((p, fz)) = s.final_frames.get(f.frame.get_ref()).copied() {
                s.checks.push(check(f, p, fz));
            }
        }
        Ok(())
    }
}
