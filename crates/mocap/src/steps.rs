//! Step detection from the feet's trajectories (§4.2.6, (4.6)): per foot point, the "motion
//! amount" `f_p(t) = α_x |ẋ|/max|ẋ| + α_y |ẏ|/max|ẏ| + α_z |ż|/max|ż| + α_h z_s/max z_s`, `z_s` the
//! height above the floor smoothed by a mean filter, is smoothed again by a mean filter and
//! thresholded: above it the point is moving. A foot tracked by several points (the ankle and the
//! toe) is on the ground while any of them is. The thesis's weights `α_x = α_y = α_z = 1`,
//! `α_h = 0.5` are the defaults.
//!
//! The choices the thesis leaves open or that its numbers do not survive on these recordings,
//! stated here (each measured on the six CMU clips, `tests/cmu.rs`):
//!
//! * the mean filters span 0.1 s; each normalizer has a floor (1 m/s for the speeds, about a
//!   swing foot's, and 10 cm for the height) so that a foot that never moves does not have its
//!   capture noise scaled up to a step;
//! * the floor under a point is the plane under its trajectory's lower envelope (a capture floor
//!   need not be level: 08_07's rises about 5 cm over its walk);
//! * the threshold is 0.25, not the thesis's 0.1 ([`StepDetector::thesis`]): on 08_07's
//!   exaggerated stride a standing toe rolls at 0.08–0.16 and a swinging one reads above 0.8;
//! * a moving phase that neither lifts the foot by `min_lift` (5 cm) nor moves it by
//!   `min_travel` (5 cm) is a shuffle on the spot, not a step (02_05's boxing feet, which rise
//!   up to 4 cm), a foot higher than `air` (8 cm) is in the air however still it is held, and
//!   phases shorter than `min_phase` (0.15 s) join the one before.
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

/// The weights, threshold and filters of (4.6), and what makes a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepDetector {
    pub alpha: [f64; 4],
    pub threshold: f64,
    /// Mean-filter span (s).
    pub window: f64,
    /// Floors under the speed (m/s) and height (m) normalizers.
    pub min_speed: f64,
    pub min_height: f64,
    /// A step lifts the foot by at least this (m) above its floor or moves it by at least
    /// `min_travel` (m, horizontally); phases shorter than `min_phase` (s) join the one before.
    pub min_lift: f64,
    pub min_travel: f64,
    pub min_phase: f64,
    /// A foot whose lowest point is this high (m) above its floor is in the air, whatever its
    /// motion amount: a foot held up and still (05_04's, 0.2 m up, reads 0.1 against a
    /// height normalizer set by the recording's 1 m arabesque).
    pub air: f64,
}

impl Default for StepDetector {
    fn default() -> Self {
        StepDetector { alpha: [1.0, 1.0, 1.0, 0.5], threshold: 0.25, window: 0.1, min_speed: 1.0, min_height: 0.1, min_lift: 0.05, min_travel: 0.05, min_phase: 0.15, air: 0.08 }
    }
}

impl StepDetector {
    /// The thesis's (4.6) as printed: threshold 0.1, every moving phase a step.
    pub fn thesis() -> StepDetector {
        StepDetector { threshold: 0.1, min_lift: 0.0, min_travel: 0.0, min_phase: 0.0, air: f64::INFINITY, ..StepDetector::default() }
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
        let points: Vec<[&[Vector3<f64>]; 1]> = feet.iter().map(|f| [*f]).collect();
        let points: Vec<&[&[Vector3<f64>]]> = points.iter().map(|p| p.as_slice()).collect();
        self.phases_of_points(&points, dt)
    }

    /// The phases of each foot tracked by several points (`feet[i][0]` the one whose mean
    /// position is the footprint, e.g. the ankle, then e.g. the toe): the foot is on the ground
    /// while any of its points is, its motion amount the least of theirs. A foot rolling over its
    /// toe (heel off) or landing on its heel still stands.
    pub fn phases_of_points(&self, feet: &[&[&[Vector3<f64>]]], dt: f64) -> Result<Vec<Vec<StepPhase>>> {
        let all: Vec<&[Vector3<f64>]> = feet.iter().flat_map(|f| f.iter().copied()).collect();
        self.validate(&all, dt)?;
        if feet.iter().any(|f| f.is_empty()) {
            return Err(MocapError::Invalid("each foot needs at least one point".into()));
        }
        Ok(feet
            .iter()
            .map(|points| {
                let floors: Vec<Vec<f64>> = points.iter().map(|p| self.plane_floor(p)).collect();
                let amounts: Vec<Vec<f64>> = points.iter().zip(&floors).map(|(p, f)| self.motion_amount(p, dt, f)).collect();
                let least: Vec<f64> = (0..points[0].len()).map(|i| amounts.iter().map(|a| a[i]).fold(f64::INFINITY, f64::min)).collect();
                let lift: Vec<f64> = (0..points[0].len()).map(|i| points.iter().zip(&floors).map(|(p, f)| p[i].z - f[i]).fold(f64::INFINITY, f64::min)).collect();
                self.segment(points[0], &least, &lift, dt)
            })
            .collect())
    }

    /// The ground under a foot point at each sample: the plane `z = a + b x + c y` under its
    /// trajectory's lower envelope (least squares, refitted four times on the samples at or
    /// below the last plane), so that a capture floor that is not level (08_07's rises about
    /// 5 cm over its 4 m walk) is followed, and a foot held up for seconds is not taken for
    /// the ground.
    pub fn plane_floor(&self, foot: &[Vector3<f64>]) -> Vec<f64> {
        let mut keep: Vec<bool> = vec![true; foot.len()];
        let mut plane = nalgebra::Vector3::new(foot.iter().map(|p| p.z).fold(f64::INFINITY, f64::min), 0.0, 0.0);
        for _ in 0..5 {
            let (mut ata, mut atb) = (nalgebra::Matrix3::<f64>::zeros(), nalgebra::Vector3::<f64>::zeros());
            for (p, _) in foot.iter().zip(&keep).filter(|(_, k)| **k) {
                let r = nalgebra::Vector3::new(1.0, p.x, p.y);
                ata += r * r.transpose();
                atb += r * p.z;
            }
            // A foot that stays put leaves x and y singular: damp the tilt towards level.
            ata[(1, 1)] += 1e-6 * keep.len() as f64;
            ata[(2, 2)] += 1e-6 * keep.len() as f64;
            let Some(x) = ata.lu().solve(&atb) else { break };
            plane = x;
            for (k, p) in keep.iter_mut().zip(foot) {
                *k = p.z <= plane[0] + plane[1] * p.x + plane[2] * p.y;
            }
            if keep.iter().filter(|k| **k).count() < 3 {
                break;
            }
        }
        foot.iter().map(|p| plane[0] + plane[1] * p.x + plane[2] * p.y).collect()
    }

    /// The phases of a foot from its motion amount and its height above the floor (the least
    /// of its points'): thresholded (or in the air); a moving phase that lifts less than `min_lift` and travels
    /// less than `min_travel` is ground; a phase shorter than `min_phase` joins the one before.
    fn segment(&self, foot: &[Vector3<f64>], fsp: &[f64], lift: &[f64], dt: f64) -> Vec<StepPhase> {
        let mut runs: Vec<(bool, usize, usize)> = vec![];
        for (i, f) in fsp.iter().enumerate() {
            let moving = *f > self.threshold || lift[i] > self.air;
            match runs.last_mut() {
                Some(r) if r.0 == moving => r.2 = i + 1,
                _ => runs.push((moving, i, i + 1)),
            }
        }
        for r in &mut runs {
            let lifted = lift[r.1..r.2].iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let travel = (foot[r.2 - 1] - foot[r.1]).xy().norm();
            if r.0 && lifted < self.min_lift && travel < self.min_travel {
                r.0 = false;
            }
        }
        let mut merged: Vec<(bool, usize, usize)> = vec![];
        for r in runs {
            match merged.last_mut() {
                Some(m) if m.0 == r.0 || (r.2 - r.1) as f64 * dt < self.min_phase => m.2 = r.2,
                _ => merged.push(r),
            }
        }
        merged
            .into_iter()
            .map(|(stepping, a, b)| StepPhase { stepping, start: a as f64 * dt, end: b as f64 * dt, mean_position: foot[a..b].iter().sum::<Vector3<f64>>() / (b - a) as f64 })
            .collect()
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
        let nonneg = [self.min_lift, self.min_travel, self.min_phase].iter().all(|x| x.is_finite() && *x >= 0.0);
        if !(self.threshold.is_finite() && self.window > 0.0 && self.min_speed > 0.0 && self.min_height > 0.0 && nonneg && self.air > 0.0) {
            return Err(MocapError::Invalid(format!("detector {self:?}: positive window and floors, finite threshold, step sizes ≥ 0")));
        }
        Ok(())
    }
}

/// The phases of a recording's feet with the default detector (4.6), each foot named by its
/// nodes (the first one's mean position is the footprint), e.g. `&[&["LeftFoot",
/// "LeftToeBase"], &["RightFoot", "RightToeBase"]]`.
pub fn detect_steps(recording: &dyn crate::Recording, feet: &[&[&str]]) -> Result<Vec<Vec<StepPhase>>> {
    let trajectories = feet.iter().map(|f| f.iter().map(|n| recording.trajectory(n)).collect::<Result<Vec<_>>>()).collect::<Result<Vec<_>>>()?;
    let points: Vec<Vec<&[Vector3<f64>]>> = trajectories.iter().map(|f| f.iter().map(|t| t.as_slice()).collect()).collect();
    let feet: Vec<&[&[Vector3<f64>]]> = points.iter().map(|p| p.as_slice()).collect();
    StepDetector::default().phases_of_points(&feet, recording.frame_time())
}
