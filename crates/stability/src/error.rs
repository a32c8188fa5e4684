//! Why a stability quantity could not be computed.
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum StabilityError {
    /// Fewer than three support points, all points collinear, or a zero-area hull.
    #[error("degenerate support polygon: {0}")]
    DegeneratePolygon(String),
    /// A NaN or infinite input.
    #[error("non-finite input: {0}")]
    NonFinite(&'static str),
    /// An input out of its domain (a negative height, a non-positive length or step...).
    #[error("invalid input: {0}")]
    Invalid(String),
    /// An unknown frame name.
    #[error("unknown frame {0:?}")]
    UnknownFrame(String),
    /// The hierarchical solver failed.
    #[error("solver: {0}")]
    Solver(String),
    /// The posture change's feasibility cost did not reach its tolerance.
    #[error("posture infeasible at step {step}: cost {cost:.3e} after {iterations} iterations")]
    Infeasible { step: usize, cost: f64, iterations: usize },
}

pub type Result<T> = std::result::Result<T, StabilityError>;

pub(crate) fn finite(what: &'static str, xs: &[f64]) -> Result<()> {
    if xs.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(StabilityError::NonFinite(what)) }
}
