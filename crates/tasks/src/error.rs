//! Typed errors of osid-tasks.
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum TaskError {
    #[error(transparent)]
    Rbd(#[from] osid_rbd::RbdError),
    #[error(transparent)]
    Hqp(#[from] osid_hqp::HqpError),
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
    #[error("unknown joint '{0}'")]
    UnknownJoint(String),
    #[error("unknown task '{0}'")]
    UnknownTask(String),
    #[error("unknown contact '{0}'")]
    UnknownContact(String),
    #[error("a task named '{0}' already exists")]
    DuplicateTask(String),
    #[error("a contact named '{0}' already exists")]
    DuplicateContact(String),
    #[error("task '{task}': {what} has length {got}, expected {expected}")]
    WrongDimension { task: String, what: &'static str, expected: usize, got: usize },
    #[error("task '{task}', field `{field}`: {reason}")]
    InvalidField { task: String, field: String, reason: String },
    #[error("task '{task}': {reason}")]
    InvalidTask { task: String, reason: String },
    #[error("contact '{contact}': {reason}")]
    InvalidContact { contact: String, reason: String },
    #[error("the reduced (u, ψ) formulation needs the contact set to span the 6 free-flyer force directions (rank(S̄ J_cᵀ) = {rank} < 6: fewer than 3 non-collinear points); use the explicit-force variant or the full formulation")]
    RankDeficientContacts { rank: usize },
    #[error("non-finite value in {0}")]
    NonFinite(&'static str),
}
