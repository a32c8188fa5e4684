//! A stereo-like depth noise model (§4.4.3). A stereo pair of baseline `b` and focal length `f`
//! (pixels) measures the disparity `d = f b / z`; matching adds Gaussian noise of σ_d pixels and
//! sub-pixel interpolation rounds it to `1/q` pixel:
//! ```text
//! d̃ = round(q (f b / z + σ_d ε)) / q,   ε ~ N(0, 1),      z̃ = f b / d̃,
//! ```
//! so the depth error `δz ≈ z² δd / (f b)` grows with the square of the depth. A disparity
//! that rounds to zero or less (too far to match) gives no depth (NaN).
use crate::depth::DepthImage;
use crate::error::{Result, VisionError};
use rand::Rng;

/// Disparity noise and quantisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoNoise {
    /// Baseline `b` between the two cameras (m).
    pub baseline: f64,
    /// Focal length `f` (pixels) of the rectified pair.
    pub focal: f64,
    /// Standard deviation σ_d of the disparity (pixels).
    pub sigma_disparity: f64,
    /// Sub-pixel resolution `q`: disparities are multiples of `1/q` pixel (0: no quantisation).
    pub subpixel: f64,
}

impl StereoNoise {
    /// Finite positive baseline and focal length, σ_d ≥ 0, q ≥ 0.
    pub fn check(&self) -> Result<()> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        let nonneg = |x: f64| x.is_finite() && x >= 0.0;
        if !(ok(self.baseline) && ok(self.focal) && nonneg(self.sigma_disparity) && nonneg(self.subpixel)) {
            return Err(VisionError::InvalidNoise(format!("{self:?}: need b, f > 0 and σ_d, q >= 0 (finite)")));
        }
        Ok(())
    }

    /// The standard deviation of the depth at `z` to first order, `σ_z = z² σ_d / (f b)`.
    pub fn depth_sigma(&self, z: f64) -> f64 {
        z * z * self.sigma_disparity / (self.focal * self.baseline)
    }

    /// One noisy measurement of depth `z` (NaN stays NaN).
    pub fn measure<R: Rng>(&self, z: f64, rng: &mut R) -> f64 {
        if !(z.is_finite() && z > 0.0) {
            return f64::NAN;
        }
        let fb = self.focal * self.baseline;
        let mut d = fb / z + self.sigma_disparity * standard_normal(rng);
        if self.subpixel > 0.0 {
            d = (d * self.subpixel).round() / self.subpixel;
        }
        if d > 0.0 { fb / d } else { f64::NAN }
    }

    /// Applies [`StereoNoise::measure`] to every pixel of `image`.
    pub fn apply<R: Rng>(&self, image: &mut DepthImage, rng: &mut R) -> Result<()> {
        self.check()?;
        for z in &mut image.depth {
            *z = self.measure(*z, rng);
        }
        Ok(())
    }
}

/// A standard normal draw (Box–Muller on two uniforms in (0, 1]).
fn standard_normal<R: Rng>(rng: &mut R) -> f64 {
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
