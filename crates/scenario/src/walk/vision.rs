//! Vision-aided landing (§4.4.4), `[walking] vision = true`: the swing interpolation's final
//! target height is the reconstructed height of the ground under the footprint instead of the
//! flat ground's, so a foot landing on a stone arrives there at rest (3.65) rather than still
//! descending; the compliant landing (§4.4.1) still handles the real contacts.
//!
//! The map is fused off the control thread ([`osid_vision`], §4.4.3) before the run: the head
//! camera's frames along a straight walk in +x from 0.5 m behind the start to 1 m past it (the
//! set-up whose error `crates/vision/README.md` tables), sampled into a corridor height map
//! every centimetre. The tick only reads that map (no allocation, no fusion).
use nalgebra::Vector3;
use osid_rbd::{Data, Model};
use osid_sim::Scene;
use osid_vision::{CameraMount, CorridorSetup, HeightMap, Rect, SurfaceMap, VisionError};

/// The camera: this frame of the URDF, tilted down by [`CAMERA_TILT`] rad.
pub const CAMERA_FRAME: &str = "head_camera";
pub const CAMERA_TILT: f64 = 0.8;
/// Frames fused, and the seed of their noise.
pub const FRAMES: usize = 20;
pub const NOISE_SEED: u64 = 7;
/// Heights less than this above the flat ground are the ground (the map's noise level, m).
pub const GROUND_BAND: f64 = 0.005;
/// Samples of the sole (length × width) whose highest known height is the landing height.
const SOLE_SAMPLES: [usize; 2] = [5, 3];

/// The reconstructed corridor ahead of the robot.
pub struct VisionMap {
    pub map: HeightMap,
}

impl VisionMap {
    /// Fuses the head camera's frames from the initial state (`data`'s placements) over
    /// `scene`; `feet` is the point between the feet on the ground.
    pub fn build(model: &Model, data: &Data, scene: &Scene, feet: Vector3<f64>) -> Result<VisionMap, VisionError> {
        let mount = CameraMount::tilted(CAMERA_FRAME, CAMERA_TILT);
        let camera = mount.placement(model, data)?;
        let setup = CorridorSetup::new(model.clone(), scene, mount, feet)?;
        let poses = CorridorSetup::poses_ahead(&camera, [-0.5, 1.0], FRAMES);
        let tsdf = setup.fuse(&poses, NOISE_SEED)?;
        let g = &setup.grid;
        let hi = g.origin + g.voxel * Vector3::new(g.dims[0] as f64, g.dims[1] as f64, 0.0);
        let map = HeightMap::sample(&tsdf, &Rect { x: [g.origin.x, hi.x], y: [g.origin.y, hi.y] }, g.voxel);
        Ok(VisionMap { map })
    }

    /// The landing height of a sole of `size` (length, width) at footprint `(x, y, yaw)`: the
    /// highest known height under it, or `ground` where that is within [`GROUND_BAND`] of the
    /// ground or unknown.
    pub fn landing_z(&self, foot: [f64; 3], size: [f64; 2], ground: f64) -> f64 {
        let (s, c) = foot[2].sin_cos();
        let mut top = f64::NEG_INFINITY;
        for i in 0..SOLE_SAMPLES[0] {
            for j in 0..SOLE_SAMPLES[1] {
                let a = size[0] * (i as f64 / (SOLE_SAMPLES[0] - 1) as f64 - 0.5);
                let b = size[1] * (j as f64 / (SOLE_SAMPLES[1] - 1) as f64 - 0.5);
                if let Some(h) = self.map.height(foot[0] + c * a - s * b, foot[1] + s * a + c * b) {
                    top = top.max(h);
                }
            }
        }
        if top - ground >= GROUND_BAND { top } else { ground }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use osid_rbd::UrdfOptions;
    use osid_vision::SceneRays;

    #[test]
    fn landing_heights_are_the_stones_tops_and_the_flat_ground_elsewhere() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let model = Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap();
        let scene = Scene::from_file(root.join("crates/sim/scenes/rough_walk.toml")).unwrap();
        let mut data = model.create_data();
        let mut q = osid_rbd::neutral(&model);
        q[2] = 0.705;
        osid_rbd::forward_kinematics(&model, &mut data, &q).unwrap();
        let v = VisionMap::build(&model, &data, &scene, Vector3::zeros()).unwrap();
        assert!(v.map.coverage() > 0.9, "{}", v.map.coverage());
        let truth = SceneRays::new(&scene).unwrap();
        let sole = [0.24, 0.136];
        // The top of every stone in the corridor, under a small sole at its centre.
        let mut stones = 0;
        for o in scene.objects.iter().filter(|o| o.name.starts_with("stone")) {
            let c = o.pose.translation;
            let top = truth.height_at(c.x, c.y).unwrap();
            if c.x < 0.45 || c.x > 2.1 || top < 0.015 {
                continue;
            }
            let z = v.landing_z([c.x, c.y, 0.0], [0.02, 0.02], 0.0);
            assert!((z - top).abs() < 0.006, "{}: {z} vs {top}", o.name);
            stones += 1;
        }
        assert!(stones >= 5, "{stones}");
        // A footprint whose whole sole is on bare ground lands on the flat ground, exactly.
        let bare = (0..200).map(|i| 0.4 + 0.01 * i as f64).find(|&x| {
            (0..9).all(|a| (0..5).all(|b| truth.height_at(x - 0.16 + 0.04 * a as f64, -0.1 + 0.05 * b as f64).unwrap() == 0.0))
        });
        let x = bare.expect("a bare stretch in the corridor");
        assert_eq!(v.landing_z([x, 0.0, 0.0], sole, 0.0), 0.0);
        // Unknown ground (outside the map) is the flat ground too.
        assert_eq!(v.landing_z([10.0, 0.0, 0.3], sole, 0.01), 0.01);
    }
}
