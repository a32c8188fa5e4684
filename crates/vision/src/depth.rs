//! Depth images by ray casting (§4.4.3): pixel `(i, j)`'s ray `oR_cam · K⁻¹ (i + ½, j + ½, 1)`
//! from the camera centre meets the scene at range `t`; the image stores the depth along the
//! optical axis, `z_c = t / |K⁻¹ (u, v, 1)|`, or NaN where the ray meets nothing within range.
use crate::camera::Intrinsics;
use crate::error::{Result, VisionError};
use crate::raycast::SceneRays;
use osid_rbd::SE3;

/// A depth image: `depth[j · width + i]` is pixel `(i, j)`'s depth `z_c` (m), NaN for none.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthImage {
    pub width: usize,
    pub height: usize,
    pub depth: Vec<f64>,
}

impl DepthImage {
    /// Depth of pixel `(i, j)` (column, row).
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.depth[j * self.width + i]
    }

    /// Number of pixels with a finite depth.
    pub fn valid_pixels(&self) -> usize {
        self.depth.iter().filter(|d| d.is_finite()).count()
    }

    /// Checks that the image has the size the intrinsics say.
    pub fn check_size(&self, k: &Intrinsics) -> Result<()> {
        if self.width != k.width || self.height != k.height || self.depth.len() != k.width * k.height {
            return Err(VisionError::ImageSize { got_w: self.width, got_h: self.height, want_w: k.width, want_h: k.height });
        }
        Ok(())
    }
}

/// Renders the noiseless depth image seen from `pose = oM_cam`, up to range `max_range` (m).
pub fn render_depth(scene: &SceneRays, k: &Intrinsics, pose: &SE3, max_range: f64) -> Result<DepthImage> {
    k.check()?;
    if !pose.is_finite() {
        return Err(VisionError::NonFinitePose);
    }
    let origin = pose.translation;
    let mut depth = vec![f64::NAN; k.width * k.height];
    for j in 0..k.height {
        for i in 0..k.width {
            let r = k.pixel_ray(i, j);
            let scale = r.norm();
            let dir = pose.rotation * (r / scale);
            if let Some(t) = scene.cast(&origin, &dir, max_range) {
                depth[j * k.width + i] = t / scale;
            }
        }
    }
    Ok(DepthImage { width: k.width, height: k.height, depth })
}
