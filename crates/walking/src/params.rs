//! The pattern generator's parameters and the gait timing in MPC samples (§4.4, Appendix B).
use crate::error::WalkingError;

/// Parameters of the walking pattern generator (SI units). The defaults suit a robot of the
/// size of HRP-2 (CoM at 0.8 m, 0.24 × 0.14 m soles).
#[derive(Debug, Clone, PartialEq)]
pub struct WalkingParams {
    /// Constant CoM height `h` of the linear inverted pendulum (m).
    pub com_height: f64,
    /// Gravity `g` (m/s²).
    pub gravity: f64,
    /// MPC sampling period `T` (s).
    pub mpc_period: f64,
    /// Number of samples `N` of the preview.
    pub horizon: usize,
    /// Single-support duration (s), a multiple of `T`.
    pub single_support: f64,
    /// Double-support duration before each lift-off (s), a multiple of `T` (may be 0).
    pub double_support: f64,
    /// Double support before the first lift-off from standing (s), a multiple of `T`.
    pub initial_double_support: f64,
    /// Sole length (m).
    pub foot_length: f64,
    /// Sole width (m).
    pub foot_width: f64,
    /// Security margin of the ZMP inside the sole (m).
    pub zmp_margin: f64,
    /// Largest step forward, relative to the other foot in its frame (m).
    pub step_max_forward: f64,
    /// Largest step backward (m, ≥ 0).
    pub step_max_backward: f64,
    /// Smallest lateral distance between the feet (m, ≥ 0: the legs never cross).
    pub step_min_width: f64,
    /// Largest lateral distance between the feet (m).
    pub step_max_width: f64,
    /// Lateral distance of a stop step (m).
    pub step_nominal_width: f64,
    /// Largest yaw of a foot relative to the other one (rad).
    pub step_max_yaw: f64,
    /// Weight `α` of the jerks (Herdt's `r`).
    pub weight_jerk: f64,
    /// Weight `β` of the velocity tracking (Herdt's `p`).
    pub weight_velocity: f64,
    /// Weight `γ` of the ZMP centring (Herdt's `q`).
    pub weight_zmp: f64,
}

impl Default for WalkingParams {
    fn default() -> Self {
        WalkingParams {
            com_height: 0.8,
            gravity: 9.81,
            mpc_period: 0.1,
            horizon: 16,
            single_support: 0.7,
            double_support: 0.1,
            initial_double_support: 0.8,
            foot_length: 0.24,
            foot_width: 0.14,
            zmp_margin: 0.01,
            step_max_forward: 0.3,
            step_max_backward: 0.15,
            step_min_width: 0.16,
            step_max_width: 0.3,
            step_nominal_width: 0.2,
            step_max_yaw: 0.3,
            weight_jerk: 1e-5,
            weight_velocity: 1.0,
            weight_zmp: 1e-1,
        }
    }
}

/// The largest horizon accepted (samples): the QP is dense in the jerks.
pub const MAX_HORIZON: usize = 200;
/// The longest phase accepted, in samples.
const MAX_PHASE_SAMPLES: f64 = 1e6;

fn invalid(name: &'static str, reason: impl Into<String>) -> WalkingError {
    WalkingError::InvalidParameter { name, reason: reason.into() }
}

fn positive(name: &'static str, v: f64) -> Result<(), WalkingError> {
    if !v.is_finite() || v <= 0.0 {
        return Err(invalid(name, format!("must be finite and > 0, got {v}")));
    }
    Ok(())
}

fn non_negative(name: &'static str, v: f64) -> Result<(), WalkingError> {
    if !v.is_finite() || v < 0.0 {
        return Err(invalid(name, format!("must be finite and ≥ 0, got {v}")));
    }
    Ok(())
}

/// `d / t` as a whole number of samples (relative tolerance 1e-9), else an error.
fn samples(name: &'static str, d: f64, t: f64) -> Result<u64, WalkingError> {
    let r = d / t;
    let n = r.round();
    if !(r - n).abs().le(&(1e-9 * r.max(1.0))) || n > MAX_PHASE_SAMPLES {
        return Err(invalid(name, format!("{d} s is not a multiple of the MPC period {t} s (up to {MAX_PHASE_SAMPLES} samples)")));
    }
    Ok(n as u64)
}

impl WalkingParams {
    /// Checks every parameter: finite, in its domain, durations multiples of the period.
    pub fn validate(&self) -> Result<(), WalkingError> {
        self.timing().map(|_| ())
    }

    fn check_scalars(&self) -> Result<(), WalkingError> {
        positive("com_height", self.com_height)?;
        positive("gravity", self.gravity)?;
        positive("mpc_period", self.mpc_period)?;
        if self.horizon < 2 || self.horizon > MAX_HORIZON {
            return Err(invalid("horizon", format!("must be in 2..={MAX_HORIZON}, got {}", self.horizon)));
        }
        positive("foot_length", self.foot_length)?;
        positive("foot_width", self.foot_width)?;
        non_negative("zmp_margin", self.zmp_margin)?;
        if 2.0 * self.zmp_margin >= self.foot_length.min(self.foot_width) {
            return Err(invalid("zmp_margin", "leaves an empty ZMP polygon (must be < half the sole's width)"));
        }
        non_negative("step_max_forward", self.step_max_forward)?;
        non_negative("step_max_backward", self.step_max_backward)?;
        non_negative("step_min_width", self.step_min_width)?;
        non_negative("step_max_width", self.step_max_width)?;
        non_negative("step_nominal_width", self.step_nominal_width)?;
        if !(self.step_min_width <= self.step_nominal_width && self.step_nominal_width <= self.step_max_width) {
            return Err(invalid("step_nominal_width", "must lie in [step_min_width, step_max_width]"));
        }
        non_negative("step_max_yaw", self.step_max_yaw)?;
        positive("weight_jerk", self.weight_jerk)?;
        positive("weight_velocity", self.weight_velocity)?;
        positive("weight_zmp", self.weight_zmp)
    }

    /// The gait timing in samples (validates everything).
    pub(crate) fn timing(&self) -> Result<Timing, WalkingError> {
        self.check_scalars()?;
        let t = self.mpc_period;
        non_negative("single_support", self.single_support)?;
        non_negative("double_support", self.double_support)?;
        non_negative("initial_double_support", self.initial_double_support)?;
        let ss = samples("single_support", self.single_support, t)?;
        if ss == 0 {
            return Err(invalid("single_support", "must be at least one MPC period"));
        }
        let ds = samples("double_support", self.double_support, t)?;
        let ids = samples("initial_double_support", self.initial_double_support, t)?;
        Ok(Timing { period: t, horizon: self.horizon, ss, ds, ids })
    }
}

/// Phase durations in MPC samples (Herdt's `ns`, §4.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Timing {
    pub period: f64,
    pub horizon: usize,
    /// Single support.
    pub ss: u64,
    /// Double support before a lift-off.
    pub ds: u64,
    /// Double support before the first lift-off from standing.
    pub ids: u64,
}

impl Timing {
    /// Samples of a regular step (double then single support).
    pub fn step(&self) -> u64 {
        self.ds + self.ss
    }
    /// The most footsteps that can land in a window of `N` samples `(k, k + N]`.
    pub fn max_footsteps(&self) -> usize {
        let shortest = self.ds.min(self.ids) + self.ss;
        ((self.horizon as u64 - 1) / shortest) as usize + 1
    }
}
