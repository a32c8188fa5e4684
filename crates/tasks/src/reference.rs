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
}

impl<S: Clone + std::fmt::Debug> std::fmt::Debug for Reference<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reference::Constant(s) => write!(f, "Constant({s:?})"),
            Reference::Function(_) => write!(f, "Function(..)"),
        }
    }
}
