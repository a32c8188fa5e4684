//! Depth images by ray casting, the camera mount and the stereo noise model.
mod common;
use common::*;
use osid_rbd::{Model, UrdfOptions};
use osid_sim::Scene;
use osid_vision::*;
use rand::SeedableRng;

fn camera() -> Intrinsics {
    Intrinsics::from_fov(64, 48, 1.0).unwrap()
}

#[test]
fn depth_is_along_the_optical_axis_not_the_range() {
    // A plane perpendicular to the optical axis has the same depth at every pixel, corners too.
    let rays = SceneRays::new(&Scene::flat(0.8)).unwrap();
    let img = render_depth(&rays, &camera(), &looking_down(0.3, -0.2, 1.25), 10.0).unwrap();
    assert_eq!(img.valid_pixels(), 64 * 48);
    for d in &img.depth {
        assert!((d - 1.25).abs() < 1e-9, "{d}");
    }
}

#[test]
fn a_box_is_nearer_than_the_ground_and_range_limits_apply() {
    let rays = SceneRays::new(&ground_with_box(0.0, 0.0, [0.2, 0.2, 0.04])).unwrap();
    let k = camera();
    let img = render_depth(&rays, &k, &looking_down(0.0, 0.0, 1.0), 10.0).unwrap();
    assert!((img.at(32, 24) - 0.96).abs() < 1e-9);
    assert!((img.at(0, 0) - 1.0).abs() < 1e-9);
    assert!((rays.height_at(0.05, 0.05).unwrap() - 0.04).abs() < 1e-12);
    assert!(rays.height_at(0.5, 0.0).unwrap().abs() < 1e-12);
    // Out of range: no depth (NaN), not 0.
    let far = render_depth(&rays, &k, &looking_down(0.0, 0.0, 1.0), 0.5).unwrap();
    assert_eq!(far.valid_pixels(), 0);
    assert!(far.depth.iter().all(|d| d.is_nan()));
}

#[test]
fn bad_intrinsics_and_poses_are_errors() {
    let rays = SceneRays::new(&Scene::flat(0.8)).unwrap();
    let mut k = camera();
    k.fx = 0.0;
    assert!(matches!(render_depth(&rays, &k, &looking_down(0.0, 0.0, 1.0), 5.0), Err(VisionError::InvalidIntrinsics(_))));
    let mut pose = looking_down(0.0, 0.0, 1.0);
    pose.translation.x = f64::NAN;
    assert_eq!(render_depth(&rays, &camera(), &pose, 5.0), Err(VisionError::NonFinitePose));
    assert!(Intrinsics::from_fov(0, 10, 1.0).is_err());
}

fn hrp2c() -> Model {
    Model::from_urdf_file(root().join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap()
}

#[test]
fn the_head_camera_looks_down_at_the_floor_ahead() {
    let model = hrp2c();
    let mut data = model.create_data();
    let mut q = osid_rbd::neutral(&model);
    q[2] = 0.705;
    let level = CameraMount::tilted("head_camera", 0.0).pose(&model, &mut data, &q).unwrap();
    // The URDF's optical frame: z forward (world x), y down (world −z).
    assert!((level.rotation.column(2) - nalgebra::Vector3::x()).norm() < 1e-9);
    assert!((level.rotation.column(1) + nalgebra::Vector3::z()).norm() < 1e-9);
    assert!(level.translation.z > 1.2 && level.translation.z < 1.7, "{}", level.translation.z);
    let tilt = 0.8;
    let down = CameraMount::tilted("head_camera", tilt).pose(&model, &mut data, &q).unwrap();
    let axis = down.rotation.column(2);
    assert!((axis.z + tilt.sin()).abs() < 1e-9 && (axis.x - tilt.cos()).abs() < 1e-9);
    assert_eq!(down.translation, level.translation);
}

#[test]
fn an_unknown_camera_frame_is_a_typed_error() {
    let model = hrp2c();
    let mut data = model.create_data();
    let q = osid_rbd::neutral(&model);
    let err = CameraMount::tilted("eye_camera", 0.5).pose(&model, &mut data, &q).unwrap_err();
    assert_eq!(err, VisionError::UnknownFrame { frame: "eye_camera".into(), model: model.name.clone() });
    assert!(err.to_string().contains("eye_camera"));
}

fn spread(noise: &StereoNoise, z: f64, seed: u64) -> (f64, f64) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let n = 20000;
    let xs: Vec<f64> = (0..n).map(|_| noise.measure(z, &mut rng)).collect();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    (mean, var.sqrt())
}

#[test]
fn stereo_noise_grows_as_depth_squared() {
    let noise = StereoNoise { baseline: 0.12, focal: 300.0, sigma_disparity: 0.2, subpixel: 0.0 };
    let (m1, s1) = spread(&noise, 1.0, 1);
    let (m2, s2) = spread(&noise, 2.0, 2);
    assert!((s1 - noise.depth_sigma(1.0)).abs() < 0.05 * s1, "{s1} vs {}", noise.depth_sigma(1.0));
    assert!((s2 / s1 - 4.0).abs() < 0.3, "ratio {}", s2 / s1);
    assert!((m1 - 1.0).abs() < 1e-3 && (m2 - 2.0).abs() < 5e-3);
}

#[test]
fn disparities_are_quantised_and_seeded() {
    let noise = StereoNoise { baseline: 0.1, focal: 200.0, sigma_disparity: 0.1, subpixel: 4.0 };
    let mut a = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut b = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    for k in 0..200 {
        let z = 0.5 + 0.01 * k as f64;
        let za = noise.measure(z, &mut a);
        assert_eq!(za, noise.measure(z, &mut b));
        let d = 20.0 / za;
        assert!((d * 4.0 - (d * 4.0).round()).abs() < 1e-9, "disparity {d} not a multiple of 1/4");
    }
    assert!(noise.measure(f64::NAN, &mut a).is_nan() && noise.measure(f64::INFINITY, &mut a).is_nan());
    // Noise-free and unquantised: exact.
    let exact = StereoNoise { sigma_disparity: 0.0, subpixel: 0.0, ..noise };
    assert!((exact.measure(1.7, &mut a) - 1.7).abs() < 1e-12);
    let bad = StereoNoise { baseline: -1.0, ..noise };
    let mut img = DepthImage { width: 1, height: 1, depth: vec![1.0] };
    assert!(matches!(bad.apply(&mut img, &mut a), Err(VisionError::InvalidNoise(_))));
}
