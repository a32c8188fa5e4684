//! # osid-vision — seeing the ground (§4.4.3–4.4.4)
//!
//! The head camera sees the floor ahead; its depth images are fused over frames into a truncated
//! signed distance volume, from which the walking controller reads the height of the ground where
//! a swing foot will land (§4.4.4), so the foot can arrive slowly; real contact still decides.
//!
//! * [`raycast`]: the simulator's scene description ([`osid_sim::Scene`]) as parry shapes;
//!   ray casts and the exact ground height (the ground truth).
//! * [`camera`]: pinhole [`Intrinsics`]; the camera pose from a URDF frame and a fixed mount
//!   ([`CameraMount`]).
//! * [`depth`]: depth images by ray casting; [`noise`]: a stereo-like disparity noise model
//!   (error growing as `z²`).
//! * [`tsdf`]: the voxel grid and the weighted running-average fusion, with a memory cap.
//! * [`surface`]: height `z(x, y)` and normal queries, corridor [`HeightMap`]s, the
//!   [`SurfaceMap`] trait the landing reads.
//! * [`point_cloud`]: a height map as a Foxglove `PointCloud` for the MCAP log.
//! * [`worker`]: the fusion thread the control loop hands camera poses to ([`FusionWorker`]).
//! * [`accuracy`]: RMS and max error against the true scene; [`corridor`]: the rough-walk set-up.
//!
//! Perception runs off the control thread: only [`FusionWorker::request`] and
//! [`FusionWorker::join`] are called from the tick (neither allocates), and the crate
//! depends on osid-rbd (kinematics), osid-sim's scene description and parry only, not on the
//! controller.
pub mod accuracy;
pub mod camera;
pub mod corridor;
pub mod depth;
pub mod error;
pub mod noise;
pub mod point_cloud;
pub mod raycast;
pub mod surface;
pub mod tsdf;
pub mod worker;

pub use accuracy::ErrorStats;
pub use camera::{CameraMount, Intrinsics};
pub use corridor::CorridorSetup;
pub use depth::{DepthImage, render_depth};
pub use error::{Result, VisionError};
pub use noise::StereoNoise;
pub use raycast::SceneRays;
pub use surface::{HeightMap, Rect, SurfaceMap};
pub use tsdf::{BYTES_PER_VOXEL, FuseStats, GridSpec, Tsdf, TsdfOptions};
pub use worker::FusionWorker;
