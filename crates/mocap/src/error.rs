//! Why a recording could not be read or used.
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum MocapError {
    /// A malformed BVH file: the line (1-based) and what was expected there.
    #[error("BVH line {line}: {message}")]
    Parse { line: usize, message: String },
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    /// A joint or node name the skeleton does not have.
    #[error("unknown joint {0:?}")]
    UnknownJoint(String),
    /// A frame index past the recording's end.
    #[error("frame {frame} out of range (the recording has {frames})")]
    FrameOutOfRange { frame: usize, frames: usize },
    /// A C3D file that could not be parsed or used (its path, then why).
    #[error("C3D {0}")]
    C3d(String),
    /// A marker label the C3D file does not have.
    #[error("unknown marker {0:?}")]
    UnknownMarker(String),
    /// A node whose markers are missing for longer than the gap that may be filled.
    #[error("node {node:?}: marker {marker:?} not seen from frame {first} to {last} (longer than the {max} frames a gap may be filled over)")]
    Gap { node: String, marker: String, first: usize, last: usize, max: usize },
    #[error("invalid input: {0}")]
    Invalid(String),
}

pub type Result<T> = std::result::Result<T, MocapError>;
