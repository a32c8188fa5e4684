//! The reconstructed surface written into an MCAP log as a Foxglove point cloud and read back.
mod common;
use common::*;
use nalgebra::Vector3;
use osid_capture::foxglove::messages::PointCloud;
use osid_capture::{LogOptions, LogReader, LogWriter};
use osid_vision::*;

#[test]
fn the_surface_round_trips_through_an_mcap_log() {
    let scene = ground_with_box(0.0, 0.0, [0.2, 0.2, 0.04]);
    let rays = SceneRays::new(&scene).unwrap();
    let k = Intrinsics::from_fov(160, 120, 1.2).unwrap();
    let spec = GridSpec::covering(Vector3::new(-0.3, -0.3, -0.05), Vector3::new(0.3, 0.3, 0.1), 0.01).unwrap();
    let mut tsdf = Tsdf::new(spec, TsdfOptions::default()).unwrap();
    let pose = looking_down(0.0, 0.0, 1.0);
    tsdf.fuse(&render_depth(&rays, &k, &pose, 5.0).unwrap(), &k, &pose).unwrap();
    // A ring of unknown samples outside the grid: only the known ones become points.
    let map = HeightMap::sample(&tsdf, &Rect { x: [-0.35, 0.35], y: [-0.35, 0.35] }, 0.05);
    let points = map.points();
    assert!(!points.is_empty() && points.len() < map.heights.len());
    let centre = points.iter().find(|p| p[0].abs() < 1e-9 && p[1].abs() < 1e-9).unwrap();
    assert!((centre[2] - 0.04).abs() < 1.5e-3);

    let mut log = LogWriter::from_writer(Vec::new(), &LogOptions::default()).unwrap();
    let ch = log.add_encoded_channel::<PointCloud>("/vision/surface").unwrap();
    log.write_encoded(ch, 1.5, &map.point_cloud("world", 1.5)).unwrap();
    let (_, bytes) = log.finish_into_inner().unwrap();
    let read = LogReader::from_bytes(&bytes).unwrap().decode::<PointCloud>("/vision/surface").unwrap();
    assert_eq!(read.len(), 1);
    let (t, cloud) = &read[0];
    assert_eq!(*t, 1.5);
    assert_eq!(cloud.frame_id, "world");
    assert_eq!(cloud.data.len(), points.len() * 12);
    let f = |n: usize| f32::from_le_bytes(cloud.data[n * 4..n * 4 + 4].try_into().unwrap()) as f64;
    for (n, p) in points.iter().enumerate() {
        for c in 0..3 {
            assert!((f(3 * n + c) - p[c]).abs() < 1e-6);
        }
    }
}
