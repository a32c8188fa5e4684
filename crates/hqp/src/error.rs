//! Typed errors of `osid-hqp`. Bad input is always reported through [`HqpError`];
//! an infeasible level is *not* an error (it is a normal result with a nonzero slack).
use thiserror::Error;

/// Errors returned by hierarchy construction, validation and the solvers.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum HqpError {
    /// A vector or matrix does not have the size the hierarchy expects.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length / count.
        expected: usize,
        /// Given length / count.
        got: usize,
    },
    /// NaN (anywhere) or ±inf in a matrix, a target, a weight or a reference.
    #[error("non-finite value in {what} (level {level:?}, row {row}, column {col:?}): {value}")]
    NonFinite {
        /// Which array.
        what: &'static str,
        /// Level index (`None` for bounds / regularization).
        level: Option<usize>,
        /// Row (or entry) index.
        row: usize,
        /// Column index for matrices.
        col: Option<usize>,
        /// The offending value.
        value: f64,
    },
    /// `lo > hi`, `lo = +inf` or `hi = -inf` for a row or a bound.
    #[error("empty interval (level {level:?}, row {row}): lo = {lo} > hi = {hi} or an infinite bound on the wrong side")]
    EmptyInterval {
        /// Level index (`None` for the hard bounds).
        level: Option<usize>,
        /// Row index.
        row: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// A level index that does not exist.
    #[error("level {index} out of range (hierarchy has {count} levels)")]
    LevelOutOfRange {
        /// Requested index.
        index: usize,
        /// Number of levels.
        count: usize,
    },
    /// A parameter (damping, weight, tolerance) outside its domain.
    #[error("invalid parameter {what}: {value}")]
    InvalidParameter {
        /// Parameter name.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The reference cascade's QP solver (Clarabel) failed at a level.
    #[error("cascade QP at stage {stage} failed: {status}")]
    CascadeFailed {
        /// Stage index (level index, or `levels` for the final regularization).
        stage: usize,
        /// Clarabel status, as text.
        status: String,
    },
    /// The hierarchy is not of the shape a dedicated solver takes
    /// ([`crate::dual::DualActiveSet`]).
    #[error("unsupported hierarchy: {what}")]
    Unsupported {
        /// What the solver expected.
        what: &'static str,
    },
    /// A dedicated solver that holds a level as hard constraints found it infeasible
    /// ([`crate::dual::DualActiveSet`]: level 0).
    #[error("level {level} is infeasible (row {row} cannot be satisfied with the rows held)")]
    Infeasible {
        /// Level index.
        level: usize,
        /// The row that could not enter.
        row: usize,
    },
}
