//! PD references (3.50) and reference trajectories.
//!
//! `ë* = ë_ref − k_p e − k_v ė`, with fixed gains, or the adaptive gain
//! `k_p(‖e‖) = (k_min − k_max) e^{−β‖e‖} + k_max` (and `k_v = 2√k_p`, critical damping).
use nalgebra::DVector;
use osid_rbd::{Motion, SE3};
use std::sync::Arc;

/// Task gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gains {
    /// Fixed `k_p`, `k_v`.
    Fixed { kp: f64, kv: f64 },
    /// Adaptive `k_p(‖e‖)`, `k_v = 2√k_p`.
    Adaptive { kmin: f64, kmax: f64, beta: f64 },
}

impl Gains {
    /// Critically damped fixed gains: `k_v = 2√k_p`.
    pub fn critical(kp: f64) -> Gains {
        Gains::Fixed { kp, kv: 2.0 * kp.sqrt() }
    }
    /// `(k_p, k_v)` for the error norm `‖e‖`.
    pub fn at(&self, err_norm: f64) -> (f64, f64) {
        match *self {
            Gains::Fixed { kp, kv } => (kp, kv),
            Gains::Adaptive { kmin, kmax, beta } => {
                let kp = (kmin - kmax) * (-beta * err_norm).exp() + kmax;
                (kp, 2.0 * kp.sqrt())
            }
        }
    }
    pub fn is_valid(&self) -> bool {
        match *self {
            Gains::Fixed { kp, kv } => kp >= 0.0 && kv >= 0.0 && kp.is_finite() && kv.is_finite(),
            Gains::Adaptive { kmin, kmax, beta } => kmin >= 0.0 && kmax >= kmin && beta >= 0.0 && kmax.is_finite(),
        }
    }
}

/// A Euclidean reference sample (value, velocity, acceleration).
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub pos: DVector<f64>,
    pub vel: DVector<f64>,
    pub acc: DVector<f64>,
}

impl Sample {
    pub fn constant(pos: DVector<f64>) -> Sample {
        let n = pos.len();
        Sample { pos, vel: DVector::zeros(n), acc: DVector::zeros(n) }
    }
}

/// An SE(3) reference sample: placement, and velocity / acceleration as LOCAL_WORLD_ALIGNED
/// `(ṗ, ω)` / `(p̈, ω̇)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3Sample {
    pub pos: SE3,
    pub vel: Motion,
    pub acc: Motion,
}

impl Se3Sample {
    pub fn constant(pos: SE3) -> Se3Sample {
        Se3Sample { pos, vel: Motion::zero(), acc: Motion::zero() }
    }
}

/// Minimum-jerk profile `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = (t − t0)/T` clamped to [0, 1]:
/// returns `(s, ṡ, s̈)`. Position, velocity and acceleration are continuous at both ends, so a
/// task that starts on it asks for no acceleration step.
pub fn min_jerk(t: f64, t0: f64, duration: f64) -> (f64, f64, f64) {
    if !(duration > 0.0) || t >= t0 + duration {
        return (1.0, 0.0, 0.0);
    }
    if t <= t0 {
        return (0.0, 0.0, 0.0);
    }
    let x = (t - t0) / duration;
    let (x2, x3) = (x * x, x * x * x);
    let s = 10.0 * x3 - 15.0 * x3 * x + 6.0 * x3 * x2;
    let ds = (30.0 * x2 - 60.0 * x3 + 30.0 * x2 * x2) / duration;
    let dds = (60.0 * x - 180.0 * x2 + 120.0 * x3) / (duration * duration);
    (s, ds, dds)
}

impl Reference<Se3Sample> {
    /// A straight-line minimum-jerk motion of the position from `from` to `to.translation`
    /// over `[t0, t0 + duration]`, orientation `to.rotation` throughout.
    pub fn min_jerk_line(from: nalgebra::Vector3<f64>, to: SE3, t0: f64, duration: f64) -> Reference<Se3Sample> {
        Reference::Function(Arc::new(move |t| {
            let (s, ds, dds) = min_jerk(t, t0, duration);
            let d = to.translation - from;
            Se3Sample {
                pos: SE3::new(to.rotation, from + d * s),
                vel: Motion::new(d * ds, nalgebra::Vector3::zeros()),
                acc: Motion::new(d * dds, nalgebra::Vector3::zeros()),
            }
        }))
    }
}

/// A reference: constant, a sample set by the user each tick, or a function of time.
#[derive(Clone)]
pub enum Reference<S: Clone> {
    Constant(S),
    Function(Arc<dyn Fn(f64) -> S + Send + Sync>),
}

impl<S: Clone> Reference<S> {
    pub fn sample(&self, t: f64) -> S {
        match self {
            Reference::Constant(s) => s.clone(),
            Reference::Function(f) => f(t),
        }
    }
    /// Like [`sample`](Self::sample) without copying a constant reference (no allocation for a
    /// constant [`Sample`]).
    pub fn sample_cow(&self, t: f64) -> std::borrow::Cow<'_, S> {
        match self {
            Reference::Constant(s) => std::borrow::Cow::Borrowed(s),
            Reference::Function(f) => std::borrow::Cow::Owned(f(t)),
        }
    }
}

impl<S: Clone + std::fmt::Debug> std::fmt::Debug for Reference<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reference::Constant(s) => write!(f, "Constant({s:?})"),
            Reference::Function(_) => write!(f, "Function(..)"),
        }
    }
}
