//! Step detection from the feet's trajectories (§4.2.6, (4.6)): per foot, the "motion amount"
//! `f_p(t) = α_x |ẋ|/max|ẋ| + α_y |ẏ|/max|ẏ| + α_z |ż|/max|ż| + α_h z_s/max z_s`, `z_s` the
//! height above the floor smoothed by a mean filter, is smoothed again by a mean filter and
//! thresholded: above it the foot is stepping. The thesis's weights `α_x = α_y = α_z = 1`,
//! `α_h = 0.5` and threshold 0.1 are the defaults.
//!
//! Two choices the thesis leaves open, stated here: the mean filters span 0.1 s; each
//! normalizer has a floor (1 m/s for the speeds, about a swing foot's, and 10 cm for the height) so that a foot that never
//! moves does not have its capture noise scaled up to a step. A foot's height is taken above its
//! own lowest point within `±floor_window` (1.5 s): the ground under it, which follows a
//! recording's slow floor drift and ignores the two ankles' different heights.
use crate::error::{MocapError, Result};
use nalgebra::Vector3;

/// A phase of one foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepPhase {
    /// `true` while the foot is stepping (in the air or sliding), `false` on the ground.
    pub stepping: bool,
    pub start: f64,
    pub end: f64,
    /// The foot's mean position over the phase (a footprint for a ground phase).
    pub mean_position: Vector3<f64>,
}

/// The weights, threshold and filters of (4.6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepDetector {
    pub alpha: [f64; 4],
    pub threshold: f64,
    /// Mean-filter span (s).
    pub window: f64,
    pub min_speed: f64,
    pub min_height: f64,
    /// Half-span of the rolling floor (s).
    pub floor_window: f64,
}

impl Default for StepDetector {
    fn default() -> Self {
        StepDetector { alpha: [1.0, 1.0, 1.0, 0.5], threshold: 0.1, window: 0.1, min_speed: 1.0, min_height: 0.1, floor_window: 1.5 }
    }
}

fn mean_filter(x: &[f64], half: usize) -> Vec<f64> {
    (0..x.len())
        .map(|i| {
            let (a, b) = (i.saturating_sub(half), (i + half + 1).min(x.len()));
            x[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

impl StepDetector {
    /// The smoothed motion amount `f_sp(t)` of one foot, with `floor[i]` the ground height at
    /// sample `i`.
    pub fn motion_amount(&self, foot: &[Vector3<f64>], dt: f64, floor: &[f64]) -> Vec<f64> {
        let n = foot.len();
        let half = ((self.window / dt) / 2.0).round() as usize;
        let vel: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                if b > a { (foot[b] - foot[a]) / ((b - a) as f64 * dt) } else { Vector3::zeros() }
            })
            .collect();
        let zs = mean_filter(&foot.iter().zip(floor).map(|(p, f)| p.z - f).collect::<Vec<_>>(), half);
        let norm = |k: usize| vel.iter().map(|v| v[k].abs()).fold(self.min_speed, f64::max);
        let (nx, ny, nz) = (norm(0), norm(1), norm(2));
        let nh = zs.iter().copied().fold(self.min_height, f64::max);
        let a = self.alpha;
        let fp: Vec<f64> = (0..n).map(|i| a[0] * vel[i].x.abs() / nx + a[1] * vel[i].y.abs() / ny + a[2] * vel[i].z.abs() / nz + a[3] * zs[i].max(0.0) / nh).collect();
        mean_filter(&fp, half)
    }

    /// The phases of each foot (`feet[i]` its trajectory, sampled every `dt`).
    pub fn phases(&self, feet: &[&[Vector3<f64>]], dt: f64) -> Result<Vec<Vec<StepPhase>>> {
        self.validate(feet, dt)?;
        Ok(feet.iter().map(|f| self.segment(f, &self.motion_amount(f, dt, &self.rolling_floor(f, dt)), dt)).collect())
    }

    /// A foot's lowest point within `±floor_window` of each sample.
    pub fn rolling_floor(&self, foot: &[Vector3<f64>], dt: f64) -> Vec<f64> {
        let n = foot.len();
        let half = (self.floor_window / dt).round() as usize;
        (0..n).map(|i| foot[i.saturating_sub(half)..(i + half + 1).min(n)].iter().map(|p| p.z).fold(f64::INFINITY, f64::min)).collect()
    }

    fn segment(&self, foot: &[Vector3<f64>], fsp: &[f64], dt: f64) -> Vec<StepPhase> {
        let mut out = Vec::new();
        let mut start = 0;
        for i in 1..=fsp.len() {
            if i == fsp.len() || (fsp[i] > self.threshold) != (fsp[start] > self.threshold) {
                let mean = foot[start..i].iter().sum::<Vector3<f64>>() / (i - start) as f64;
                out.push(StepPhase { stepping: fsp[start] > self.threshold, start: start as f64 * dt, end: i as f64 * dt, mean_position: mean });
                start = i;
            }
        }
        out
    }

    fn validate(&self, feet: &[&[Vector3<f64>]], dt: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(MocapError::Invalid(format!("sample time {dt}: positive")));
        }
        if feet.is_empty() || feet.iter().any(|f| f.len() < 3 || f.len() != feet[0].len()) {
            return Err(MocapError::Invalid("each foot needs the same number of samples, at least three".into()));
        }
        if feet.iter().any(|f| f.iter().any(|p| !p.iter().all(|x| x.is_finite()))) {
            return Err(MocapError::Invalid("a non-finite foot position".into()));
        }
        if !(self.threshold.is_finite() && self.window > 0.0 && self.min_speed > 0.0 && self.min_height > 0.0 && self.floor_window > 0.0) {
            return Err(MocapError::Invalid(format!("detector {self:?}: positive window and floors, finite threshold")));
        }
        Ok(())
    }
}

/// The phases of the named feet of a recording with the default detector (4.6).
pub fn detect_steps(skeleton: &crate::Skeleton, feet: &[&str]) -> Result<Vec<Vec<StepPhase>>> {
    let trajectories = feet.iter().map(|f| skeleton.trajectory(f)).collect::<Result<Vec<_>>>()?;
    let refs: Vec<&[Vector3<f64>]> = trajectories.iter().map(|t| t.as_slice()).collect();
    StepDetector::default().phases(&refs, skeleton.bvh.frame_time)
}
