//! Human motion capture for motion imitation (thesis §4.2): the BVH reader ([`bvh`]), the
//! skeleton's forward kinematics in the robot's world convention ([`skeleton`]: z up, metres),
//! C3D marker files ([`c3d`]) and their markers made nodes, and the [`Recording`] both kinds of
//! file are to the calibration ([`recording`]),
//! the step detection from the feet's trajectories (4.6) ([`steps`]), and where recordings are
//! found ([`data_dir`]).
pub mod bvh;
pub mod c3d;
pub mod error;
pub mod recording;
pub mod skeleton;
pub mod steps;

pub use bvh::{Bvh, Channel, Joint};
pub use c3d::Markers;
pub use recording::{MarkerNodes, NodeMap, ReadOptions, Recording, Up, open};
pub use error::{MocapError, Result};
pub use skeleton::{Pose, Skeleton, WorldConvention};
pub use steps::{StepDetector, StepPhase, detect_steps};

use std::path::PathBuf;

/// The environment variable naming the folder of recordings.
pub const DATA_DIR_VAR: &str = "OSID_MOCAP_DIR";

/// The folder of recordings: `$OSID_MOCAP_DIR`, else `../shared/data/mocap` beside the
/// repository (the team's six CMU recordings). A user points the variable at their own.
pub fn data_dir() -> PathBuf {
    match std::env::var_os(DATA_DIR_VAR) {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/mocap"),
    }
}

/// The README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
