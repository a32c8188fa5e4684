//! The MCAP replay of a retargeting reads back: one scene update and one configuration per
//! retargeted frame, at the recording's times, the configurations those of the retargeting.
use osid_imitation::replay::{Q_TOPIC, SCENE_TOPIC};
use osid_imitation::*;
use osid_mocap::{Bvh, Skeleton, WorldConvention};
use osid_rbd::{Model, UrdfOptions};
use std::sync::Arc;

#[test]
fn the_replay_holds_every_retargeted_frame() {
    let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![repo.join("robots")], ..Default::default() };
    let m = Arc::new(Model::from_urdf_file(repo.join("robots/hrp2c/hrp2c.urdf"), &opts).unwrap());
    let s = Skeleton::new(Bvh::from_file(osid_mocap::data_dir().join("08_07.bvh")).unwrap(), WorldConvention::cmu()).unwrap();
    let q0 = standing(&m, "r_sole").unwrap();
    let calib = Calibration::new(&s, &m, hrp2c_cmu_links(), 1, &q0).unwrap();
    let r = retarget(&s, &m, &calib, &q0, &RetargetOptions { stride: 8, ..Default::default() }).unwrap();
    let path = std::env::temp_dir().join(format!("osid-imitation-replay-{}.mcap", std::process::id()));
    let stats = write_replay(&path, &s, &m, &calib, &r, nalgebra::Vector3::new(0.0, 1.0, 0.0)).unwrap();
    assert_eq!(stats.messages as usize, 2 * r.q.len());
    let log = osid_capture::LogReader::open(&path).unwrap();
    let topics = log.topics();
    let scene = topics.iter().find(|t| t.topic == SCENE_TOPIC).unwrap();
    assert_eq!(scene.schema_name, "foxglove.SceneUpdate");
    assert_eq!(scene.count as usize, r.q.len());
    let times: Vec<f64> = log.messages(SCENE_TOPIC).map(|m| m.t).collect();
    for (a, b) in times.iter().zip(&r.times) {
        assert!((a - b).abs() < 1e-9);
    }
    let qs = log.json(Q_TOPIC).unwrap();
    assert_eq!(qs.len(), r.q.len());
    for ((_, v), q) in qs.iter().zip(&r.q) {
        let got: Vec<f64> = v["q"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(got.len(), q.len());
        assert!(got.iter().zip(q).all(|(a, b)| (a - b).abs() < 1e-9 * (1.0 + b.abs())));
    }
    std::fs::remove_file(&path).ok();
}
