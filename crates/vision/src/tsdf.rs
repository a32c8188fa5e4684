//! Truncated signed distance fusion (§4.4.3), KinectFusion-style: a voxel grid over a stated box
//! holds per voxel a truncated signed distance `F` (in units of the truncation µ, so `F ∈ [−1, 1]`,
//! positive in front of the surface) and a weight `W`. A depth image `D` taken from the known pose
//! `oM_cam` updates every voxel centre `p` that projects into a pixel with a finite depth:
//! ```text
//! p_c = oM_cam⁻¹ p,   η = D(π(p_c)) − z_c            (projective signed distance)
//! if η ≥ −µ:   f = min(1, η / µ),   F ← (W F + w f) / (W + w),   W ← min(W + w, W_max)
//! ```
//! with `w = (1 m / D)^p` per observation (the weighted running average): `p = 0` is
//! KinectFusion's uniform weight; `p = 4` is the inverse variance of the stereo model, whose
//! depth error grows as `σ_z ∝ D²` ([`crate::noise`]), so near views outweigh far ones. Voxels further than µ behind the
//! surface are left alone (they are occluded), so the zero level set `F = 0` is the surface.
//!
//! Memory: two `f32` per voxel ([`BYTES_PER_VOXEL`]); a grid larger than the caller's cap is
//! [`VisionError::GridTooLarge`], checked before anything is allocated.
use crate::camera::Intrinsics;
use crate::depth::DepthImage;
use crate::error::{Result, VisionError};
use crate::raycast::Vec3;
use osid_rbd::SE3;

/// Bytes per voxel: the distance and the weight, both `f32`.
pub const BYTES_PER_VOXEL: usize = 2 * std::mem::size_of::<f32>();

/// The voxel grid's box: `dims` voxels of edge `voxel` from the corner `origin`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSpec {
    /// The grid's lowest corner (world, m).
    pub origin: Vec3,
    /// Voxel edge (m).
    pub voxel: f64,
    /// Number of voxels along x, y, z.
    pub dims: [usize; 3],
}

impl GridSpec {
    /// The grid covering the box `[lo, hi]` with voxels of edge `voxel` (rounded up to whole voxels).
    pub fn covering(lo: Vec3, hi: Vec3, voxel: f64) -> Result<GridSpec> {
        if !(voxel.is_finite() && voxel > 0.0) || !(lo.iter().chain(hi.iter()).all(|x| x.is_finite())) {
            return Err(VisionError::InvalidGrid(format!("box {lo:?}..{hi:?} with voxel {voxel}")));
        }
        // (A box that is a whole number of voxels up to rounding is not given an extra layer.)
        let n = |a: f64, b: f64| ((b - a) / voxel - 1e-9).ceil().max(0.0) as usize;
        let spec = GridSpec { origin: lo, voxel, dims: [n(lo.x, hi.x), n(lo.y, hi.y), n(lo.z, hi.z)] };
        spec.check()?;
        Ok(spec)
    }

    /// At least two voxels along each axis, finite origin, positive voxel.
    pub fn check(&self) -> Result<()> {
        if !(self.voxel.is_finite() && self.voxel > 0.0) || !self.origin.iter().all(|x| x.is_finite()) {
            return Err(VisionError::InvalidGrid(format!("origin {:?}, voxel {}", self.origin, self.voxel)));
        }
        if self.dims.iter().any(|&n| n < 2) {
            return Err(VisionError::InvalidGrid(format!("dims {:?}: need at least 2 voxels per axis", self.dims)));
        }
        Ok(())
    }

    /// Number of voxels (None on overflow).
    pub fn voxels(&self) -> Option<usize> {
        self.dims[0].checked_mul(self.dims[1])?.checked_mul(self.dims[2])
    }

    /// Memory of the grid's voxels (bytes; `usize::MAX` on overflow).
    pub fn bytes(&self) -> usize {
        self.voxels().and_then(|n| n.checked_mul(BYTES_PER_VOXEL)).unwrap_or(usize::MAX)
    }

    /// The centre of voxel `(i, j, k)`.
    #[inline]
    pub fn center(&self, i: usize, j: usize, k: usize) -> Vec3 {
        self.origin + self.voxel * Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5)
    }

    /// Linear index of voxel `(i, j, k)` (x fastest).
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }
}

/// Parameters of the fusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TsdfOptions {
    /// Truncation distance µ (m).
    pub truncation: f64,
    /// Largest accumulated weight `W_max` (bounds how long old observations dominate).
    pub max_weight: f32,
    /// Memory cap of the grid (bytes).
    pub memory_cap: usize,
    /// The exponent `p` of the observation weight `w = (1 m / D)^p`.
    pub depth_weight_exponent: i32,
}

impl Default for TsdfOptions {
    fn default() -> Self {
        TsdfOptions { truncation: 0.03, max_weight: 64.0, memory_cap: 256 << 20, depth_weight_exponent: 0 }
    }
}

/// The fused volume (the workspace the fusion writes into).
#[derive(Clone, Debug)]
pub struct Tsdf {
    pub spec: GridSpec,
    pub options: TsdfOptions,
    /// `F` per voxel, in units of µ, in `[−1, 1]`.
    pub distance: Vec<f32>,
    /// `W` per voxel (0: never observed).
    pub weight: Vec<f32>,
}

/// What one fusion did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FuseStats {
    /// Voxels whose `(F, W)` changed.
    pub updated: usize,
    /// Voxels that projected onto a pixel with no finite depth (NaN, inf, ≤ 0).
    pub skipped_invalid: usize,
}

impl Tsdf {
    /// An empty grid (`F = 1`, `W = 0`); [`VisionError::GridTooLarge`] above the memory cap.
    pub fn new(spec: GridSpec, options: TsdfOptions) -> Result<Tsdf> {
        spec.check()?;
        if !(options.truncation.is_finite() && options.truncation > 0.0) {
            return Err(VisionError::InvalidGrid(format!("truncation {} must be > 0", options.truncation)));
        }
        if !(options.max_weight.is_finite() && options.max_weight > 0.0) {
            return Err(VisionError::InvalidGrid(format!("max weight {} must be > 0", options.max_weight)));
        }
        if !(0..=8).contains(&options.depth_weight_exponent) {
            return Err(VisionError::InvalidGrid(format!("depth weight exponent {} must be in 0..=8", options.depth_weight_exponent)));
        }
        let bytes = spec.bytes();
        if bytes > options.memory_cap {
            let [nx, ny, nz] = spec.dims;
            return Err(VisionError::GridTooLarge { nx, ny, nz, bytes, cap: options.memory_cap });
        }
        let n = bytes / BYTES_PER_VOXEL;
        Ok(Tsdf { spec, options, distance: vec![1.0; n], weight: vec![0.0; n] })
    }

    /// Memory of the voxels (bytes).
    pub fn bytes(&self) -> usize {
        self.spec.bytes()
    }

    /// Fuses one depth image taken from `pose = oM_cam` (the update above). Pixels with a
    /// non-finite or non-positive depth are skipped.
    pub fn fuse(&mut self, image: &DepthImage, k: &Intrinsics, pose: &SE3) -> Result<FuseStats> {
        k.check()?;
        image.check_size(k)?;
        if !pose.is_finite() {
            return Err(VisionError::NonFinitePose);
        }
        // p_c = Rᵀ (p − t), stepped along the grid's axes.
        let rt = pose.rotation.transpose();
        let s = self.spec;
        let start = rt * (s.center(0, 0, 0) - pose.translation);
        let step = [rt.column(0) * s.voxel, rt.column(1) * s.voxel, rt.column(2) * s.voxel];
        let mu = self.options.truncation;
        let mut stats = FuseStats::default();
        for kz in 0..s.dims[2] {
            for jy in 0..s.dims[1] {
                let row = start + step[1] * jy as f64 + step[2] * kz as f64;
                let base = s.index(0, jy, kz);
                for ix in 0..s.dims[0] {
                    let pc = row + step[0] * ix as f64;
                    let Some((u, v)) = k.project(&pc) else { continue };
                    let d = image.at(u, v);
                    if !(d.is_finite() && d > 0.0) {
                        stats.skipped_invalid += 1;
                        continue;
                    }
                    let eta = d - pc.z;
                    if eta < -mu {
                        continue;
                    }
                    let w = d.powi(-self.options.depth_weight_exponent) as f32;
                    self.integrate(base + ix, (eta / mu).min(1.0) as f32, w);
                    stats.updated += 1;
                }
            }
        }
        Ok(stats)
    }

    /// The weighted running average of one observation `f` of weight `w` into voxel `n`.
    #[inline]
    fn integrate(&mut self, n: usize, f: f32, w: f32) {
        let old = self.weight[n];
        self.distance[n] = (old * self.distance[n] + w * f) / (old + w);
        self.weight[n] = (old + w).min(self.options.max_weight);
    }

    /// Number of voxels observed at least once.
    pub fn observed_voxels(&self) -> usize {
        self.weight.iter().filter(|&&w| w > 0.0).count()
    }
}
