//! Typed errors of osid-vision: bad cameras, grids and frames are errors, never panics.
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum VisionError {
    /// The camera mount names a frame the robot model does not have.
    #[error("camera frame '{frame}' does not exist in model '{model}'")]
    UnknownFrame { frame: String, model: String },
    /// The TSDF grid would need more memory than the stated cap.
    #[error("TSDF grid of {nx} x {ny} x {nz} voxels needs {bytes} bytes, more than the cap of {cap} bytes")]
    GridTooLarge { nx: usize, ny: usize, nz: usize, bytes: usize, cap: usize },
    #[error("invalid grid: {0}")]
    InvalidGrid(String),
    #[error("invalid camera intrinsics: {0}")]
    InvalidIntrinsics(String),
    #[error("invalid noise model: {0}")]
    InvalidNoise(String),
    /// A depth image whose size does not match the intrinsics it is fused with.
    #[error("depth image is {got_w} x {got_h} pixels, the intrinsics say {want_w} x {want_h}")]
    ImageSize { got_w: usize, got_h: usize, want_w: usize, want_h: usize },
    #[error("non-finite camera pose")]
    NonFinitePose,
    /// The fusion worker thread could not be started, ended, or was asked too much.
    #[error("fusion worker: {0}")]
    Worker(String),
    #[error("scene: {0}")]
    Scene(#[from] osid_sim::SimError),
    #[error("kinematics: {0}")]
    Kinematics(#[from] osid_rbd::RbdError),
}

pub type Result<T> = std::result::Result<T, VisionError>;
