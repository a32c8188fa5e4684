//! Why a calibration or a retargeting could not be made.
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum ImitationError {
    /// A human node the recording's skeleton does not have (calibration links, orientation rules).
    #[error("calibration link {link:?}: unknown human node {node:?}")]
    UnknownNode { link: String, node: String },
    /// A robot frame the model does not have.
    #[error("calibration link {link:?}: unknown robot frame {frame:?}")]
    UnknownFrame { link: String, frame: String },
    #[error("calibration: {0}")]
    Invalid(String),
    /// Bad input to the frequency analysis (empty or non-finite signal, bad rate or scales).
    #[error("frequency analysis: {0}")]
    Analysis(String),
    /// Writing the MCAP replay failed (the capture crate's message).
    #[error("replay log: {0}")]
    Log(String),
    #[error(transparent)]
    Mocap(#[from] osid_mocap::MocapError),
    #[error(transparent)]
    Task(#[from] osid_tasks::TaskError),
    #[error(transparent)]
    Rbd(#[from] osid_rbd::RbdError),
}

pub type Result<T> = std::result::Result<T, ImitationError>;
