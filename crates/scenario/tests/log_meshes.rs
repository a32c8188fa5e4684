//! The log draws the robot's visual geometry: TALOS's visual meshes (example-robot-data) are
//! models with `file://` URLs of existing STL files; at 7.9 MB they are above the default
//! embedding limit (4 MiB), so the models carry their URL only.
mod common;
use common::*;
use osid_capture::foxglove::Decode;
use osid_capture::foxglove::messages::SceneUpdate;
use osid_scenario::SessionOptions;

#[test]
fn talos_log_shows_its_visual_meshes() {
    let out = std::env::temp_dir().join(format!("osid-log-meshes-{}.mcap", std::process::id()));
    let opts = SessionOptions { out: Some(out.clone()), force: true, duration: Some(0.02), ..Default::default() };
    run_file_with("scenarios/walk_talos.toml", opts);
    let log = osid_capture::LogReader::open(&out).unwrap();
    let m = log.messages("/scene/robot").next().expect("a robot scene");
    let scene = SceneUpdate::decode(m.data).unwrap();
    let models: Vec<_> = scene.entities.iter().flat_map(|e| &e.models).collect();
    assert!(models.len() >= 30, "{} models", models.len());
    let mut urls: Vec<String> = Vec::new();
    for model in &models {
        let path = model.url.strip_prefix("file://").expect("a local file URL");
        assert!(std::path::Path::new(path).is_file(), "{path}");
        assert_eq!(model.media_type, "model/stl", "{path}");
        assert!(model.data.is_empty(), "7.9 MB of meshes stay out of the log");
        urls.push(path.to_string());
    }
    // Exactly the model's visual meshes, not its collision ones.
    let talos = osid_rbd::robot_data::load("talos").unwrap();
    let mut visual: Vec<String> = talos
        .geometries
        .iter()
        .filter(|g| g.role == osid_rbd::GeometryRole::Visual)
        .filter_map(|g| match &g.shape {
            osid_rbd::Shape::Mesh { path: Some(p), .. } => Some(p.display().to_string()),
            _ => None,
        })
        .collect();
    urls.sort();
    visual.sort();
    assert_eq!(urls, visual);
    std::fs::remove_file(&out).unwrap();
}
