//! The walking corridor of the rough-ground scene seen from the head camera (§4.4.3): camera
//! poses from the robot's kinematics along a straight walking path, each depth image rendered,
//! made noisy and fused. This is the set-up of the reconstruction example, test and bench.
//!
//! The robot stands in its neutral configuration with the base at height `base_z`; walking moves
//! the base along x from `path[0]` to `path[1]`; `n` frames are taken at evenly spaced base
//! positions over that whole path (one frame: at its start), so every frame count sees the same
//! stretch of ground.
use crate::camera::{CameraMount, Intrinsics};
use crate::depth::{DepthImage, render_depth};
use crate::error::Result;
use crate::noise::StereoNoise;
use crate::raycast::{SceneRays, Vec3};
use crate::surface::Rect;
use crate::tsdf::{GridSpec, Tsdf, TsdfOptions};
use osid_rbd::{Model, SE3, UrdfOptions};
use osid_sim::Scene;
use rand::SeedableRng;
use std::path::Path;

/// Everything a reconstruction run needs (immutable).
pub struct CorridorSetup {
    pub model: Model,
    pub mount: CameraMount,
    pub intrinsics: Intrinsics,
    pub noise: StereoNoise,
    pub rays: SceneRays,
    /// Base x at the first and last frame (m).
    pub path: [f64; 2],
    pub base_z: f64,
    /// Longest depth the camera reports (m).
    pub max_range: f64,
    pub grid: GridSpec,
    pub tsdf: TsdfOptions,
    /// The ground the error is measured over (the stones' rectangle of rough_walk.toml).
    pub corridor: Rect,
}

impl CorridorSetup {
    /// hrp2c's `head_camera` tilted 0.8 rad down over the scene
    /// `crates/sim/scenes/rough_walk.toml` (its stones reseeded by `layout_seed`), standing in
    /// the neutral configuration with the base 0.705 m high, walking from x = −0.5 to 1.0 m; the
    /// corridor is the stones' rectangle. `root` is the repository's root.
    pub fn hrp2c_rough_walk(root: &Path, layout_seed: Option<u64>) -> Result<CorridorSetup> {
        let model = Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer: true, ..Default::default() })?;
        let scene = Scene::from_file_seeded(root.join("crates/sim/scenes/rough_walk.toml"), layout_seed)?;
        let mut setup = CorridorSetup::new(model, &scene, CameraMount::tilted("head_camera", 0.8), Vec3::zeros())?;
        setup.path = [-0.5, 1.0];
        setup.corridor = Rect { x: [0.35, 2.2], y: [-0.3, 0.3] };
        Ok(setup)
    }

    /// The head camera's defaults for a robot standing with its feet at `start` and walking
    /// along +x: 320 × 240 pixels over 60°, a stereo pair of 12 cm baseline with σ_d = 0.1 px and
    /// 1/8 px disparities, range 4 m; a 1 cm grid with µ = 3 cm over x − start.x ∈ [0.2, 2.4],
    /// |y − start.y| ≤ 0.45, z − start.z ∈ [−0.06, 0.1], observations weighted by the stereo
    /// model's inverse variance (`p = 4`, [`crate::tsdf`]); the path is 1.5 m from `start.x`.
    pub fn new(model: Model, scene: &Scene, mount: CameraMount, start: Vec3) -> Result<CorridorSetup> {
        let intrinsics = Intrinsics::from_fov(320, 240, 60f64.to_radians())?;
        let noise = StereoNoise { baseline: 0.12, focal: intrinsics.fx, sigma_disparity: 0.1, subpixel: 8.0 };
        let grid = GridSpec::covering(start + Vec3::new(0.2, -0.45, -0.06), start + Vec3::new(2.4, 0.45, 0.1), 0.01)?;
        let corridor = Rect { x: [start.x + 0.35, start.x + 2.2], y: [start.y - 0.3, start.y + 0.3] };
        Ok(CorridorSetup {
            model,
            mount,
            intrinsics,
            noise,
            rays: SceneRays::new(scene)?,
            path: [start.x, start.x + 1.5],
            base_z: 0.705,
            max_range: 4.0,
            grid,
            tsdf: TsdfOptions { depth_weight_exponent: 4, ..Default::default() },
            corridor,
        })
    }

    /// The same box with voxels of edge `voxel` (a grid above the memory cap is an error when
    /// the volume is made, [`Tsdf::new`]).
    pub fn regrid(&mut self, voxel: f64) -> Result<()> {
        let g = &self.grid;
        let hi = g.origin + g.voxel * Vec3::new(g.dims[0] as f64, g.dims[1] as f64, g.dims[2] as f64);
        self.grid = GridSpec::covering(g.origin, hi, voxel)?;
        Ok(())
    }

    /// The camera poses `oM_cam` of `n` frames along the path.
    pub fn camera_poses(&self, n: usize) -> Result<Vec<SE3>> {
        let mut data = self.model.create_data();
        let mut q = osid_rbd::neutral(&self.model);
        q[2] = self.base_z;
        (0..n)
            .map(|k| {
                let s = if n > 1 { k as f64 / (n - 1) as f64 } else { 0.0 };
                q[0] = self.path[0] + s * (self.path[1] - self.path[0]);
                self.mount.pose(&self.model, &mut data, &q)
            })
            .collect()
    }

    /// `n` camera poses walking straight ahead from `start` (a camera pose): `start` moved along
    /// world x by `d₀ … d₁`, evenly spaced (the robot's base translated, its posture held).
    pub fn poses_ahead(start: &SE3, along: [f64; 2], n: usize) -> Vec<SE3> {
        (0..n)
            .map(|k| {
                let s = if n > 1 { k as f64 / (n - 1) as f64 } else { 0.0 };
                let mut p = *start;
                p.translation.x += along[0] + s * (along[1] - along[0]);
                p
            })
            .collect()
    }

    /// The noisy depth image seen from `pose` (noise drawn from `rng`).
    pub fn depth_image(&self, pose: &SE3, rng: &mut rand_chacha::ChaCha8Rng) -> Result<DepthImage> {
        let mut image = render_depth(&self.rays, &self.intrinsics, pose, self.max_range)?;
        self.noise.apply(&mut image, rng)?;
        Ok(image)
    }

    /// The volume fused from `n` frames along the path, the noise seeded by `noise_seed`.
    pub fn reconstruct(&self, n: usize, noise_seed: u64) -> Result<Tsdf> {
        self.fuse(&self.camera_poses(n)?, noise_seed)
    }

    /// The volume fused from one noisy frame per camera pose.
    pub fn fuse(&self, poses: &[SE3], noise_seed: u64) -> Result<Tsdf> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(noise_seed);
        let mut tsdf = Tsdf::new(self.grid, self.tsdf)?;
        for pose in poses {
            let image = self.depth_image(pose, &mut rng)?;
            tsdf.fuse(&image, &self.intrinsics, pose)?;
        }
        Ok(tsdf)
    }
}
