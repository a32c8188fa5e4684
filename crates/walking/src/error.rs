//! Typed errors of the pattern generator: bad input never panics.
use thiserror::Error;

/// Errors of [`crate::Walker`] and [`crate::WalkingParams::validate`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WalkingError {
    /// A parameter outside its domain (negative length, a duration that is not a multiple of
    /// the MPC period, an empty ZMP polygon, …).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// The parameter's field name.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// NaN or ±inf in an input (command, footprint, CoM state, time step).
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Which input.
        what: String,
    },
    /// The QP solver failed (iteration cap or invalid data).
    #[error("MPC solver: {0}")]
    Solver(String),
}

impl From<osid_hqp::HqpError> for WalkingError {
    fn from(e: osid_hqp::HqpError) -> Self {
        WalkingError::Solver(e.to_string())
    }
}
