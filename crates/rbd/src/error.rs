//! Typed errors of osid-rbd. Every public entry point that takes user input returns these instead
//! of panicking.
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum RbdError {
    #[error("cannot read URDF file {path}: {reason}")]
    Io { path: String, reason: String },
    #[error("malformed URDF: {0}")]
    MalformedUrdf(String),
    #[error("URDF joint '{joint}' names a missing {role} link '{link}'")]
    MissingLink { joint: String, role: &'static str, link: String },
    #[error("URDF kinematic structure is not a tree: {0}")]
    NotATree(String),
    #[error("URDF joint '{joint}' has type '{kind}', which osid does not support (revolute, continuous, prismatic, fixed)")]
    UnsupportedJoint { joint: String, kind: String },
    #[error("URDF joint '{joint}' has an invalid axis {axis:?}: {reason}")]
    InvalidAxis { joint: String, axis: [f64; 3], reason: &'static str },
    #[error("URDF joint '{joint}' has invalid limits: {reason}")]
    InvalidLimits { joint: String, reason: String },
    #[error("body of joint '{joint}' (link '{link}') has invalid inertia: {reason}")]
    InvalidInertia { joint: String, link: String, reason: String },
    #[error("URDF link '{link}' has a non-finite value in {field}")]
    NonFinite { link: String, field: &'static str },
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
    #[error("unknown joint '{0}'")]
    UnknownJoint(String),
    #[error("{what} has length {got}, expected {expected}")]
    WrongLength { what: &'static str, expected: usize, got: usize },
    #[error("{what} contains a non-finite value at index {index}")]
    NonFiniteInput { what: &'static str, index: usize },
    #[error("{what}: free-flyer quaternion has norm {norm}, expected 1 (normalise it)")]
    BadQuaternion { what: &'static str, norm: f64 },
    #[error("mass matrix is not positive definite (pivot {index} = {pivot})")]
    NotPositiveDefinite { index: usize, pivot: f64 },
    #[error("unknown example-robot-data robot '{name}' (known: {known})")]
    UnknownRobot { name: String, known: String },
    #[error("example-robot-data not found: set OSID_EXAMPLE_ROBOT_DATA to its robots/ directory, or `pip install example-robot-data` into .venv")]
    RobotDataNotFound,
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
}

pub type Result<T> = std::result::Result<T, RbdError>;
