//! Vision-aided landing (§4.4.4), `[walking] vision = true`: the swing interpolation's final
//! target height is the reconstructed height of the ground under the footprint instead of the
//! flat ground's, so a foot landing on a stone arrives there at rest (3.65) rather than still
//! descending; the compliant landing (§4.4.1) still handles the real contacts.
//!
//! The map is fused off the control thread ([`osid_vision`], §4.4.3), in one of two ways
//! (`vision_fusion`):
//! * `"before"` (default): before the run, the head camera's frames along a straight walk in +x
//!   from 0.5 m behind the start to 1 m past it (the set-up whose error
//!   `crates/vision/README.md` tables), sampled into a corridor height map every voxel.
//! * `"during"`: during the run, on a [`FusionWorker`] thread: every [`FRAME_PERIOD`] of sim
//!   time the tick hands it the camera's placement from the measured state's kinematics; the map
//!   published after fusing that frame replaces the tick's map [`LATENCY`] later (the tick waits
//!   only if the worker is slower), so the run is deterministic.
//!
//! Either way the tick only reads a finished map (no fusion, no allocation).
use nalgebra::Vector3;
use osid_rbd::{Data, Model};
use osid_sim::Scene;
use super::WalkingSpec;
use crate::error::ScenarioError;
use crate::spec::Scenario;
use osid_vision::{CameraMount, CorridorSetup, FusionWorker, HeightMap, Rect, SurfaceMap, VisionError};

/// The default camera: this frame of the URDF, tilted down by [`CAMERA_TILT`] rad.
pub const CAMERA_FRAME: &str = "head_camera";
pub const CAMERA_TILT: f64 = 0.8;
/// Frames fused before the run, and the seed of their noise.
pub const FRAMES: usize = 20;
pub const NOISE_SEED: u64 = 7;
/// Fusion during the run: a frame every this much sim time (s, ~30 Hz), its map used this long
/// after it was requested (s; less than the period: one frame in flight).
pub const FRAME_PERIOD: f64 = 0.033;
pub const LATENCY: f64 = 0.03;
/// The reconstructed surface in the MCAP log: this topic (a `foxglove.PointCloud` of the map's
/// known samples, world frame), once for the before-run map, every [`SURFACE_PERIOD`] of sim
/// time for the map fused during the run.
pub const SURFACE_TOPIC: &str = "/vision/surface";
pub const SURFACE_PERIOD: f64 = 1.0;
/// Heights less than this above the flat ground are the ground (the map's noise level, m).
pub const GROUND_BAND: f64 = 0.005;
/// Samples of a sole on a stone's top within this of its highest one are on that top, for the
/// foothold selection (m; the fused map's noise there, `crates/vision/README.md`).
pub const LEVEL_TOL: f64 = 0.006;
/// Samples of the sole (length × width) whose highest known height is the landing height.
const SOLE_SAMPLES: [usize; 2] = [5, 3];

/// The `[walking]` vision options.
#[derive(Clone, Debug, PartialEq)]
pub struct VisionOptions {
    pub camera: String,
    /// The camera's optical axis tilted down from the frame's by this (rad).
    pub tilt: f64,
    /// TSDF voxel edge (m).
    pub voxel: f64,
    /// Fuse during the run (worker thread) rather than before it.
    pub during: bool,
}

impl Default for VisionOptions {
    fn default() -> Self {
        VisionOptions { camera: CAMERA_FRAME.into(), tilt: CAMERA_TILT, voxel: 0.01, during: false }
    }
}

/// Fusion during the run: the worker, the camera, when the next frame is due and when the one
/// in flight is joined.
struct Live {
    worker: FusionWorker,
    mount: CameraMount,
    next_frame: f64,
    join_at: Option<f64>,
}

/// The reconstructed corridor ahead of the robot.
pub struct VisionMap {
    pub map: HeightMap,
    live: Option<Live>,
    /// When the surface is logged next (None: never again).
    next_log: Option<f64>,
}

impl VisionMap {
    /// The map from the initial state (`data`'s placements) over `scene`; `feet` is the point
    /// between the feet on the ground. Before the run: fused here; during: the worker started
    /// (an unknown camera frame, a grid above the memory cap are errors of this call).
    pub fn build(model: &Model, data: &Data, scene: &Scene, feet: Vector3<f64>, opts: &VisionOptions) -> Result<VisionMap, VisionError> {
        let mount = CameraMount::tilted(&opts.camera, opts.tilt);
        let camera = mount.placement(model, data)?;
        let mut setup = CorridorSetup::new(model.clone(), scene, mount.clone(), feet)?;
        setup.regrid(opts.voxel)?;
        if opts.during {
            let (worker, map) = FusionWorker::spawn(setup, NOISE_SEED)?;
            return Ok(VisionMap { map, live: Some(Live { worker, mount, next_frame: 0.0, join_at: None }), next_log: Some(0.0) });
        }
        let poses = CorridorSetup::poses_ahead(&camera, [-0.5, 1.0], FRAMES);
        let tsdf = setup.fuse(&poses, NOISE_SEED)?;
        let g = &setup.grid;
        let hi = g.origin + g.voxel * Vector3::new(g.dims[0] as f64, g.dims[1] as f64, 0.0);
        let map = HeightMap::sample(&tsdf, &Rect { x: [g.origin.x, hi.x], y: [g.origin.y, hi.y] }, g.voxel);
        Ok(VisionMap { map, live: None, next_log: Some(0.0) })
    }

    /// The map of `sc`'s `[walking]` vision options (`ws`: that section, for its line):
    /// `vision_fusion` is `"before"` or `"during"`, `vision_voxel` finite and > 0; an unknown
    /// `vision_camera` or a grid above the memory cap is an error at that option's line.
    pub fn from_scenario(sc: &Scenario, ws: &toml::Spanned<WalkingSpec>, model: &Model, data: &Data, feet: Vector3<f64>) -> Result<VisionMap, ScenarioError> {
        let spec = ws.get_ref();
        let mut opts = VisionOptions::default();
        if let Some(f) = &spec.vision_fusion {
            opts.during = match f.get_ref().as_str() {
                "before" => false,
                "during" => true,
                other => return Err(sc.err_at(f, format!("walking.vision_fusion: `{other}` is not \"before\" or \"during\""))),
            };
        }
        if let Some(c) = &spec.vision_camera {
            opts.camera = c.get_ref().clone();
        }
        if let Some(a) = &spec.vision_tilt {
            opts.tilt = *a.get_ref();
            if !(opts.tilt.is_finite() && opts.tilt.abs() <= std::f64::consts::FRAC_PI_2) {
                return Err(sc.err_at(a, format!("walking.vision_tilt must be in [-π/2, π/2] rad, got {}", opts.tilt)));
            }
        }
        if let Some(v) = &spec.vision_voxel {
            opts.voxel = *v.get_ref();
            if !(opts.voxel.is_finite() && opts.voxel > 0.0) {
                return Err(sc.err_at(v, format!("walking.vision_voxel must be finite and > 0, got {}", opts.voxel)));
            }
        }
        let scene = crate::build::load_scene(sc)?;
        VisionMap::build(model, data, &scene, feet, &opts).map_err(|e| {
            let msg = format!("walking.vision: {e}");
            match (&e, &spec.vision_camera, &spec.vision_voxel) {
                (VisionError::UnknownFrame { .. }, Some(c), _) => sc.err_at(c, msg),
                (VisionError::GridTooLarge { .. }, _, Some(v)) => sc.err_at(v, msg),
                _ => sc.err_at(ws, msg),
            }
        })
    }

    /// One tick at sim time `t` (`data`: the measured state's placements): during the run, the
    /// frame in flight joined once its latency has passed, a new frame requested when due.
    pub fn tick(&mut self, t: f64, model: &Model, data: &Data) -> Result<(), VisionError> {
        let Some(live) = &mut self.live else { return Ok(()) };
        if live.join_at.is_some_and(|at| t + 1e-9 >= at) {
            live.worker.join(&mut self.map)?;
            live.join_at = None;

        }
        if t + 1e-9 >= live.next_frame {
            live.worker.request(&live.mount.placement(model, data)?)?;
            live.join_at = Some(t + LATENCY);
            live.next_frame += FRAME_PERIOD;
        }
        Ok(())
    }

    /// The map as a point cloud when the log is due one (see [`SURFACE_TOPIC`]; a map that knows
    /// nothing yet is not logged). Allocates the cloud: called from the log, at 1 Hz.
    pub fn surface_cloud(&mut self, t: f64) -> Option<osid_capture::foxglove::messages::PointCloud> {
        if self.next_log.is_none_or(|at| t + 1e-9 < at) || self.map.heights.iter().all(Option::is_none) {
            return None;
        }
        self.next_log = self.live.as_ref().map(|_| t + SURFACE_PERIOD);
        Some(self.map.point_cloud("world", t))
    }

    /// Frames fused into the map so far during the run (0 before the run's first join, and in
    /// the before-run mode).
    pub fn frames(&self) -> usize {
        self.live.as_ref().map_or(0, |l| l.worker.frames)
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

/// The reconstructed ground for the foothold selection: unknown samples and those within
/// [`GROUND_BAND`] of the flat ground are the flat ground.
impl super::foothold::Heights for VisionMap {
    fn height(&self, p: [f64; 2], ground: f64) -> f64 {
        self.map.height(p[0], p[1]).filter(|h| h - ground >= GROUND_BAND).unwrap_or(ground)
    }

    /// The map's noise on a stone's top.
    fn level_tol(&self) -> f64 {
        LEVEL_TOL
    }
}

impl super::WalkingStack {
    /// The reconstructed surface for the log when one is due ([`VisionMap::surface_cloud`]).
    pub fn surface_cloud(&mut self, t: f64) -> Option<osid_capture::foxglove::messages::PointCloud> {
        self.vision.as_mut()?.surface_cloud(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use osid_rbd::UrdfOptions;
    use osid_vision::SceneRays;

    fn hrp2c_on_rough_walk() -> (Model, Scene, Vec<f64>) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let model = Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap();
        let scene = Scene::from_file(root.join("crates/sim/scenes/rough_walk.toml")).unwrap();
        let mut q = osid_rbd::neutral(&model);
        q[2] = 0.705;
        (model, scene, q)
    }

    /// The landing height at the centre of every stone top in the corridor from `x0` on (a small
    /// sole) is that top within 6 mm; at least `min` stones checked.
    fn stones_agree(v: &VisionMap, scene: &Scene, x0: f64, min: usize) {
        let truth = SceneRays::new(scene).unwrap();
        let mut stones = 0;
        for o in scene.objects.iter().filter(|o| o.name.starts_with("stone")) {
            let c = o.pose.translation;
            let top = truth.height_at(c.x, c.y).unwrap();
            if c.x < x0 || c.x > 2.1 || top < 0.015 {
                continue;
            }
            let z = v.landing_z([c.x, c.y, 0.0], [0.02, 0.02], 0.0);
            assert!((z - top).abs() < 0.006, "{} at x = {:.3}: {z} vs {top}", o.name, c.x);
            stones += 1;
        }
        assert!(stones >= min, "{stones}");
    }

    /// Fusion during the run: the base walks 1 m along x in 1 s, the tick every 5 ms hands the
    /// worker the camera's placement every 33 ms and takes the map 30 ms later; the map then has
    /// the stones' tops as the before-run map does.
    #[test]
    fn the_map_fused_during_the_walk_has_the_stones_tops() {
        let (model, scene, mut q) = hrp2c_on_rough_walk();
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(&model, &mut data, &q).unwrap();
        let opts = VisionOptions { during: true, ..Default::default() };
        let mut v = VisionMap::build(&model, &data, &scene, Vector3::zeros(), &opts).unwrap();
        assert_eq!(v.map.coverage(), 0.0);
        for k in 0..=210 {
            let t = 0.005 * k as f64;
            q[0] = t.min(1.0);
            osid_rbd::forward_kinematics(&model, &mut data, &q).unwrap();
            v.tick(t, &model, &data).unwrap();
        }
        // Requested at 0, 33, …, 1023 ms; the last one is joined at 1053 ms, after the end.
        assert_eq!(v.frames(), 31);
        // 0.76: the ground next to the feet at the start is never in view walking forward (the
        // before-run frames start 0.5 m behind).
        assert!(v.map.coverage() > 0.7, "{}", v.map.coverage());
        // The camera (0.8 rad down, 45° vertical field) sees the ground from ~0.6 m ahead of the
        // base: walking forward from x = 0 it never sees the first half metre.
        stones_agree(&v, &scene, 0.7, 5);
    }

    /// Footholds on the fused map against footholds on the scene's true stones (the oracle): for
    /// a footprint whose toe is 4 cm over the near edge of each stone at least 2 cm high in the
    /// corridor (x from 0.6 m), the footprint the map picks has, on the true stones, more of the
    /// sole on one level than before the move, and at most 0.1 less than the oracle's pick
    /// (measured on seed 1: 8 stones, at most 0.04 less; the layout's clutter leaves 3 of 8 picks
    /// on one level for both).
    #[test]
    fn footholds_on_the_map_match_the_true_stones() {
        use super::super::foothold::{Heights, Terrain};
        let (model, scene, q) = hrp2c_on_rough_walk();
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(&model, &mut data, &q).unwrap();
        let v = VisionMap::build(&model, &data, &scene, Vector3::zeros(), &VisionOptions::default()).unwrap();
        let truth = Terrain::from_scene(&scene, 0.0);
        let sole = [0.24, 0.136];
        let mut tried = 0;
        for o in scene.objects.iter().filter(|o| o.name.starts_with("stone")) {
            let (c, r) = (o.pose.translation, o.pose.rotation);
            let osid_sim::EnvShape::Box { size } = &o.shape else { continue };
            if c.x < 0.6 || c.x > 2.0 || c.z + 0.5 * size.z < 0.02 || c.y.abs() > 0.25 {
                continue;
            }
            // The toe 4 cm over the stone's edge nearest the robot, along the walk (+x).
            let half = 0.5 * (size.x * r[(0, 0)].abs() + size.y * r[(0, 1)].abs());
            let at = [c.x - half - 0.08, c.y, 0.0];
            let level = |p: [f64; 2]| truth.level_fraction([p[0], p[1], 0.0], sole, 0.0);
            let before = level([at[0], at[1]]);
            let (map, oracle) = (level(v.foothold(at, sole, c.y.signum(), 0.0)), level(truth.foothold(at, sole, c.y.signum(), 0.0)));
            eprintln!("stone at ({:.3}, {:.3}): level {before:.2}, after the map's pick {map:.2}, the oracle's {oracle:.2}", c.x, c.y);
            assert!(map > before && map >= oracle - 0.1, "stone at ({:.3}, {:.3}): {before:.2} -> {map:.2} (oracle {oracle:.2})", c.x, c.y);
            tried += 1;
        }
        assert!(tried >= 5, "{tried} stones");
    }

    #[test]
    fn landing_heights_are_the_stones_tops_and_the_flat_ground_elsewhere() {
        let (model, scene, q) = hrp2c_on_rough_walk();
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(&model, &mut data, &q).unwrap();
        let v = VisionMap::build(&model, &data, &scene, Vector3::zeros(), &VisionOptions::default()).unwrap();
        assert!(v.map.coverage() > 0.9, "{}", v.map.coverage());
        stones_agree(&v, &scene, 0.45, 5);
        let truth = SceneRays::new(&scene).unwrap();
        let sole = [0.24, 0.136];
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
