//! The task library (thesis §3.4). Each task is an equality or an inequality usable at any level.
mod angular_momentum;
mod capture_point;
mod com;
mod force;
mod gaze;
mod interpolation;
mod joint_limits;
mod posture;
mod se3;
mod self_collision;
mod torque;

pub use angular_momentum::AngularMomentum;
pub use capture_point::{Bounded, CapturePoint};
pub use com::Com;
pub use force::{CopTask, ForceRate, ForceRegularization, NormalForceShare};
pub use gaze::{Gaze, GazeTurn};
pub use interpolation::Interpolation;
pub use joint_limits::{JointPositionLimits, JointVelocityLimits};
pub use posture::Posture;
pub use se3::{Se3, Se3Frame};
pub use self_collision::SelfCollision;
pub use torque::{TorqueLimits, TorqueRegularization};

use crate::error::TaskError;
use nalgebra::DMatrix;
use osid_rbd::{Model, ReferenceFrame};

pub(crate) fn resolve_frame(model: &Model, frame: &str) -> Result<usize, TaskError> {
    model.frame_id(frame).map_err(|_| TaskError::UnknownFrame(frame.to_string()))
}

/// LOCAL_WORLD_ALIGNED Jacobian of a frame into `j` (6 × nv, resized if needed).
pub(crate) fn lwa_jacobian(ctx: &crate::task::TaskContext<'_>, frame: usize, j: &mut DMatrix<f64>) {
    if j.nrows() != 6 || j.ncols() != ctx.model.nv {
        *j = DMatrix::zeros(6, ctx.model.nv);
    }
    osid_rbd::frame_jacobian_into(ctx.model, ctx.data, frame, ReferenceFrame::LocalWorldAligned, j.as_view_mut());
}
