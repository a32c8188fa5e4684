//! TSDF fusion and its queries: flat ground, a box, the running average, bad input.
mod common;
use common::*;
use nalgebra::Vector3;
use osid_sim::Scene;
use osid_vision::*;

fn camera() -> Intrinsics {
    Intrinsics::from_fov(160, 120, 1.2).unwrap()
}

fn grid() -> GridSpec {
    GridSpec::covering(Vector3::new(-0.3, -0.3, -0.05), Vector3::new(0.3, 0.3, 0.1), 0.01).unwrap()
}

fn fused(scene: &Scene, poses: &[osid_rbd::SE3]) -> Tsdf {
    let rays = SceneRays::new(scene).unwrap();
    let mut tsdf = Tsdf::new(grid(), TsdfOptions::default()).unwrap();
    for p in poses {
        let img = render_depth(&rays, &camera(), p, 10.0).unwrap();
        let stats = tsdf.fuse(&img, &camera(), p).unwrap();
        assert!(stats.updated > 0);
    }
    tsdf
}

#[test]
fn flat_ground_is_found_at_zero_with_an_upward_normal() {
    let tsdf = fused(&Scene::flat(0.8), &[looking_down(0.0, 0.0, 1.0)]);
    for (x, y) in [(0.0, 0.0), (0.123, -0.077), (-0.2, 0.2)] {
        let z = tsdf.surface_height(x, y).unwrap();
        assert!(z.abs() < 1e-3, "({x}, {y}): {z}");
        let n = tsdf.normal(&Vector3::new(x, y, 0.0)).unwrap();
        assert!(n.z > 0.999, "{n:?}");
    }
    // Outside the grid: unknown, not a guess.
    assert_eq!(tsdf.surface_height(0.5, 0.0), None);
}

#[test]
fn a_box_top_is_found_and_its_side_has_a_sideways_normal() {
    let scene = ground_with_box(0.0, 0.0, [0.2, 0.2, 0.04]);
    let tsdf = fused(&scene, &[looking_down(0.0, 0.0, 1.0), looking_down(0.25, 0.0, 1.0), looking_down(-0.25, 0.0, 1.0)]);
    let top = tsdf.surface_height(0.03, -0.02).unwrap();
    assert!((top - 0.04).abs() < 1.5e-3, "{top}");
    let ground = tsdf.surface_height(0.2, 0.0).unwrap();
    assert!(ground.abs() < 1.5e-3, "{ground}");
    // The +x face of the box, seen from the camera at x = 0.25.
    let n = tsdf.normal(&Vector3::new(0.1, 0.0, 0.02)).unwrap();
    assert!(n.x > 0.7, "{n:?}");
}

#[test]
fn fusion_is_the_weighted_running_average() {
    // Two images of the ground 1 cm apart: the fused surface lies halfway, the weights are 2.
    let k = camera();
    let pose = looking_down(0.0, 0.0, 1.0);
    let mut tsdf = Tsdf::new(grid(), TsdfOptions::default()).unwrap();
    for d in [1.0, 0.99] {
        let img = DepthImage { width: k.width, height: k.height, depth: vec![d; k.width * k.height] };
        tsdf.fuse(&img, &k, &pose).unwrap();
    }
    let z = tsdf.surface_height(0.0, 0.0).unwrap();
    assert!((z - 0.005).abs() < 1e-4, "{z}");
    // Seen twice in front of both surfaces, once just behind the nearer one only.
    assert!(tsdf.weight.iter().all(|&w| w == 0.0 || w == 1.0 || w == 2.0));
    let above = tsdf.spec.index(30, 30, 6);
    assert_eq!(tsdf.weight[above], 2.0);
    // A cap on the weight keeps old observations from dominating forever.
    let opts = TsdfOptions { max_weight: 1.0, ..Default::default() };
    let mut capped = Tsdf::new(grid(), opts).unwrap();
    for d in [1.0, 0.99, 0.99, 0.99] {
        let img = DepthImage { width: k.width, height: k.height, depth: vec![d; k.width * k.height] };
        capped.fuse(&img, &k, &pose).unwrap();
    }
    assert!((capped.surface_height(0.0, 0.0).unwrap() - 0.01).abs() < 1.5e-3);
}

#[test]
fn near_views_outweigh_far_ones_with_inverse_variance_weights() {
    // w = (1 m / D)^4: the view at D = 0.95 weighs 1.2277 against 1 for D = 1, so the fused
    // surface lies at 0.05 · 1.2277 / 2.2277 = 2.756 cm, not halfway (2.5 cm).
    let k = camera();
    let pose = looking_down(0.0, 0.0, 1.0);
    for (p, want) in [(0, 0.025), (4, 0.05 * 0.95f64.powi(-4) / (1.0 + 0.95f64.powi(-4)))] {
        let opts = TsdfOptions { truncation: 0.1, depth_weight_exponent: p, ..Default::default() };
        let mut tsdf = Tsdf::new(grid(), opts).unwrap();
        for d in [1.0, 0.95] {
            let img = DepthImage { width: k.width, height: k.height, depth: vec![d; k.width * k.height] };
            tsdf.fuse(&img, &k, &pose).unwrap();
        }
        let z = tsdf.surface_height(0.0, 0.0).unwrap();
        assert!((z - want).abs() < 2e-4, "p = {p}: {z} vs {want}");
    }
    assert!(Tsdf::new(grid(), TsdfOptions { depth_weight_exponent: 40, ..Default::default() }).is_err());
}

#[test]
fn nan_and_infinite_depths_are_skipped() {
    let k = camera();
    let pose = looking_down(0.0, 0.0, 1.0);
    let mut tsdf = Tsdf::new(grid(), TsdfOptions::default()).unwrap();
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -1.0];
    let depth = (0..k.width * k.height).map(|n| bad[n % bad.len()]).collect();
    let stats = tsdf.fuse(&DepthImage { width: k.width, height: k.height, depth }, &k, &pose).unwrap();
    assert_eq!(stats.updated, 0);
    assert!(stats.skipped_invalid > 0);
    assert_eq!(tsdf.observed_voxels(), 0);
    assert_eq!(tsdf.surface_height(0.0, 0.0), None);
    assert_eq!(tsdf.normal(&Vector3::zeros()), None);
}

#[test]
fn a_grid_above_the_memory_cap_is_an_error_stating_both_sizes() {
    let spec = GridSpec::covering(Vector3::new(0.0, 0.0, 0.0), Vector3::new(10.0, 10.0, 1.0), 0.005).unwrap();
    let cap = 64 << 20;
    let err = Tsdf::new(spec, TsdfOptions { memory_cap: cap, ..Default::default() }).unwrap_err();
    let bytes = 2000 * 2000 * 200 * BYTES_PER_VOXEL;
    assert_eq!(err, VisionError::GridTooLarge { nx: 2000, ny: 2000, nz: 200, bytes, cap });
    let text = err.to_string();
    assert!(text.contains(&bytes.to_string()) && text.contains(&cap.to_string()), "{text}");
    // Overflowing sizes are refused too, not wrapped.
    let huge = GridSpec { origin: Vector3::zeros(), voxel: 1.0, dims: [usize::MAX / 2, 4, 4] };
    assert!(matches!(Tsdf::new(huge, TsdfOptions::default()), Err(VisionError::GridTooLarge { bytes: usize::MAX, .. })));
    assert_eq!(grid().bytes(), 60 * 60 * 15 * BYTES_PER_VOXEL);
}

#[test]
fn bad_grids_and_mismatched_images_are_errors() {
    assert!(GridSpec::covering(Vector3::zeros(), Vector3::new(1.0, 1.0, 1.0), 0.0).is_err());
    assert!(GridSpec::covering(Vector3::zeros(), Vector3::new(1.0, 1.0, 0.005), 0.01).is_err());
    assert!(Tsdf::new(grid(), TsdfOptions { truncation: f64::NAN, ..Default::default() }).is_err());
    let mut tsdf = Tsdf::new(grid(), TsdfOptions::default()).unwrap();
    let img = DepthImage { width: 3, height: 2, depth: vec![1.0; 6] };
    let err = tsdf.fuse(&img, &camera(), &looking_down(0.0, 0.0, 1.0)).unwrap_err();
    assert_eq!(err, VisionError::ImageSize { got_w: 3, got_h: 2, want_w: 160, want_h: 120 });
}

#[test]
fn corridor_height_maps_interpolate_and_report_coverage() {
    let scene = ground_with_box(0.0, 0.0, [0.2, 0.2, 0.04]);
    let tsdf = fused(&scene, &[looking_down(0.0, 0.0, 1.0)]);
    let rect = Rect { x: [-0.05, 0.05], y: [-0.05, 0.05] };
    let map = HeightMap::sample(&tsdf, &rect, 0.01);
    assert_eq!((map.nx, map.ny), (11, 11));
    assert_eq!(map.coverage(), 1.0);
    assert!((map.height(0.0125, -0.031).unwrap() - 0.04).abs() < 1.5e-3);
    assert_eq!(map.height(0.2, 0.0), None);
    // The truth as a SurfaceMap, for the error measure.
    let rays = SceneRays::new(&scene).unwrap();
    let e = ErrorStats::measure(&map, &rays, &rect, 0.005, 0.01);
    assert_eq!((e.samples, e.observed), (21 * 21, 21 * 21));
    assert!(e.max < 1.5e-3, "{e:?}");
}
