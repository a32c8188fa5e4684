//! Typed errors of osid-sim. Every public entry point that takes user input returns these
//! instead of panicking; a simulation that produces a non-finite state reports the step number.
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    #[error("cannot read {path}: {reason}")]
    Io { path: String, reason: String },
    #[error("malformed scene file: {0}")]
    SceneSyntax(String),
    #[error("scene object '{object}': unknown shape type '{shape}' (expected plane, box, sphere, heightfield, trimesh or convex)")]
    UnknownShape { object: String, shape: String },
    #[error("scene object '{object}': missing field '{field}'")]
    MissingField { object: String, field: &'static str },
    #[error("scene object '{object}': invalid value: {reason}")]
    InvalidObject { object: String, reason: String },
    #[error("mesh file '{path}' (for '{what}') does not exist or cannot be resolved")]
    MissingMesh { what: String, path: String },
    #[error("mesh file '{path}': {reason}")]
    BadMesh { path: String, reason: String },
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength { what: &'static str, expected: usize, got: usize },
    #[error("{what} contains a non-finite value at index {index}")]
    NonFiniteInput { what: &'static str, index: usize },
    #[error("simulation diverged at step {step} (t = {time} s): {what} is not finite")]
    Diverged { step: u64, time: f64, what: &'static str },
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
    #[error("invalid option: {0}")]
    InvalidOption(String),
    #[error("backend error: {0}")]
    Backend(String),
    #[error(transparent)]
    Rbd(#[from] osid_rbd::RbdError),
}

pub type Result<T> = std::result::Result<T, SimError>;
