//! The pinhole camera (§4.4.3): intrinsics, and its pose in the world from the robot's
//! kinematics, `oM_cam = oM_frame · frameM_mount`.
//!
//! Camera coordinates are the optical convention of the URDF's `head_camera` frame: `z` along the
//! optical axis, `x` to the right of the image, `y` down it. A point `p_c` projects to pixel
//! ```text
//! u = fx · x_c / z_c + cx,    v = fy · y_c / z_c + cy,
//! ```
//! and pixel `(u, v)` at depth `z_c` back-projects to `p_c = z_c · ((u − cx)/fx, (v − cy)/fy, 1)`.
use crate::error::{Result, VisionError};
use crate::raycast::Vec3;
use osid_rbd::{Data, Model, SE3};

/// Pinhole intrinsics (pixels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    pub width: usize,
    pub height: usize,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

impl Intrinsics {
    /// A camera of `width × height` pixels with horizontal field of view `hfov` (rad), square
    /// pixels, principal point at the image centre.
    pub fn from_fov(width: usize, height: usize, hfov: f64) -> Result<Intrinsics> {
        let fx = 0.5 * width as f64 / (0.5 * hfov).tan();
        let k = Intrinsics { width, height, fx, fy: fx, cx: 0.5 * width as f64, cy: 0.5 * height as f64 };
        k.check()?;
        Ok(k)
    }

    /// Non-empty image, finite positive focal lengths, finite principal point.
    pub fn check(&self) -> Result<()> {
        let bad = |s: &str| Err(VisionError::InvalidIntrinsics(s.into()));
        if self.width == 0 || self.height == 0 {
            return bad("empty image");
        }
        if !(self.fx.is_finite() && self.fy.is_finite() && self.fx > 0.0 && self.fy > 0.0) {
            return bad("focal lengths must be finite and > 0");
        }
        if !(self.cx.is_finite() && self.cy.is_finite()) {
            return bad("non-finite principal point");
        }
        Ok(())
    }

    /// The ray through the centre of pixel `(i, j)` (column, row), scaled to unit depth `z_c = 1`.
    #[inline]
    pub fn pixel_ray(&self, i: usize, j: usize) -> Vec3 {
        Vec3::new((i as f64 + 0.5 - self.cx) / self.fx, (j as f64 + 0.5 - self.cy) / self.fy, 1.0)
    }

    /// The pixel (column, row) that camera point `p` projects into, if in front and inside.
    #[inline]
    pub fn project(&self, p: &Vec3) -> Option<(usize, usize)> {
        if !(p.z > 0.0) {
            return None;
        }
        let u = self.fx * p.x / p.z + self.cx;
        let v = self.fy * p.y / p.z + self.cy;
        let inside = u >= 0.0 && v >= 0.0 && u < self.width as f64 && v < self.height as f64;
        inside.then_some((u as usize, v as usize))
    }
}

/// Where the camera sits: a frame of the robot model and a fixed mount offset from it.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraMount {
    /// A frame of the URDF (e.g. hrp2c's `head_camera`).
    pub frame: String,
    /// `frameM_mount`: the camera's placement in that frame.
    pub offset: SE3,
}

impl CameraMount {
    /// The camera on `frame`, its optical axis tilted down by `tilt` (rad) about the camera's
    /// `x` axis (the optical frame's `y` points down, so a positive tilt looks at the floor).
    pub fn tilted(frame: &str, tilt: f64) -> CameraMount {
        let rotation = osid_rbd::spatial::rpy_to_matrix(-tilt, 0.0, 0.0);
        CameraMount { frame: frame.into(), offset: SE3 { rotation, translation: Vec3::zeros() } }
    }

    /// `oM_cam = oM_frame · frameM_mount` at configuration `q` (runs the forward kinematics in
    /// `data`). An unknown frame is [`VisionError::UnknownFrame`].
    pub fn pose(&self, model: &Model, data: &mut Data, q: &[f64]) -> Result<SE3> {
        self.frame_id(model)?;
        osid_rbd::forward_kinematics(model, data, q)?;
        self.placement(model, data)
    }

    /// `oM_cam` from the joint placements already in `data` (e.g. the controller's state).
    pub fn placement(&self, model: &Model, data: &Data) -> Result<SE3> {
        let frame = self.frame_id(model)?;
        if data.oMi.len() != model.njoints {
            return Err(VisionError::Kinematics(osid_rbd::RbdError::WrongLength { what: "data.oMi", expected: model.njoints, got: data.oMi.len() }));
        }
        let pose = osid_rbd::frame_placement(model, data, frame) * self.offset;
        if !pose.is_finite() {
            return Err(VisionError::NonFinitePose);
        }
        Ok(pose)
    }

    fn frame_id(&self, model: &Model) -> Result<usize> {
        model.frame_id(&self.frame).map_err(|_| VisionError::UnknownFrame { frame: self.frame.clone(), model: model.name.clone() })
    }
}
