#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod active_set;
#[cfg(feature = "oracle")]
pub mod cascade;
pub mod compare;
pub mod dual;
pub mod error;
mod hcod;
pub mod kernels;
pub mod hierarchy;
pub mod random;
pub mod record;

pub use active_set::{ActiveRow, ActiveSet, ActiveSetSolver, BoundSide, DampingAnchor, Options, Solution, Status};
#[cfg(feature = "oracle")]
pub use cascade::CascadeOptions;
pub use dual::DualActiveSet;
pub use compare::{lexicographic_compare, slacks, LexOrdering};
pub use error::HqpError;
pub use hierarchy::{Hierarchy, Level, LevelMut, Regularization};

/// Re-export of the linear-algebra crate used in the API (so dependents need not pin it).
pub use faer;

/// Solves `h` once with a fresh [`ActiveSetSolver`] (allocates; for repeated solves keep
/// a solver).
pub fn solve(h: &Hierarchy) -> Result<Solution, HqpError> {
    let mut s = ActiveSetSolver::new(h, Options::default());
    s.solve(h).cloned()
}
