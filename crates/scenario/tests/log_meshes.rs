//! The log draws the robot's visual geometry, and its meshes travel with it. TALOS's visual
//! meshes (example-robot-data, 7.9 MB) are above the default embedding limit (4 MiB), so each
//! model carries the URDF's own `package://example-robot-data/...` URI instead of a `file://`
//! URL of this machine: moved to another directory, the log alone still names every mesh, which
//! a viewer resolves through its package path (Foxglove's `ROS_PACKAGE_PATH` setting, here
//! example-robot-data's `share/` directory). An embedded model (bytes, no URL) resolves by itself.
mod common;
use common::*;
use osid_capture::foxglove::Decode;
use osid_capture::foxglove::messages::{ModelPrimitive, SceneUpdate};
use osid_scenario::SessionOptions;
use std::path::{Path, PathBuf};

/// The file a `package://pkg/rel` URI names under the directories of a `ROS_PACKAGE_PATH`
/// (colon-separated, each containing packages), as a viewer resolves it.
fn resolve_package(uri: &str, ros_package_path: &str) -> Option<PathBuf> {
    let (pkg, rel) = uri.strip_prefix("package://")?.split_once('/')?;
    ros_package_path.split(':').map(|root| Path::new(root).join(pkg).join(rel)).find(|p| p.is_file())
}

/// Where a model's geometry comes from, from the log alone: `None` for embedded bytes, else the
/// file its package URI resolves to. Panics on any other reference (a `file://` URL of the
/// machine that wrote the log does not travel).
fn mesh_source(model: &ModelPrimitive, ros_package_path: &str) -> Option<PathBuf> {
    if !model.data.is_empty() {
        assert!(model.url.is_empty(), "embedded and also {}: Foxglove would load the URL", model.url);
        return None;
    }
    assert!(model.url.starts_with("package://"), "a mesh that does not travel: {}", model.url);
    let path = resolve_package(&model.url, ros_package_path);
    Some(path.unwrap_or_else(|| panic!("{} not found under {ros_package_path}", model.url)))
}

#[test]
fn talos_log_moved_elsewhere_still_resolves_its_meshes() {
    let tmp = std::env::temp_dir();
    let written = tmp.join(format!("osid-log-meshes-{}.mcap", std::process::id()));
    let opts = SessionOptions { out: Some(written.clone()), force: true, duration: Some(0.02), ..Default::default() };
    run_file_with("scenarios/walk_talos.toml", opts);
    let elsewhere = tmp.join(format!("osid-log-meshes-moved-{}", std::process::id()));
    std::fs::create_dir_all(&elsewhere).unwrap();
    let moved = elsewhere.join("run.mcap");
    std::fs::rename(&written, &moved).unwrap();

    let log = osid_capture::LogReader::open(&moved).unwrap();
    let m = log.messages("/scene/robot").next().expect("a robot scene");
    let scene = SceneUpdate::decode(m.data).unwrap();
    let models: Vec<_> = scene.entities.iter().flat_map(|e| &e.models).collect();
    assert!(models.len() >= 30, "{} models", models.len());
    let robots = osid_rbd::robot_data::robots_dir().unwrap();
    let share = osid_rbd::robot_data::package_dir(&robots);
    let ros_package_path = format!("/nonexistent:{}", share.display());
    let mut files: Vec<PathBuf> = Vec::new();
    for model in &models {
        let file = mesh_source(model, &ros_package_path).expect("7.9 MB of meshes stay out of the log");
        assert_eq!(model.media_type, "model/stl", "{}", model.url);
        files.push(file.canonicalize().unwrap());
    }
    // Exactly the model's visual meshes, not its collision ones.
    let talos = osid_rbd::robot_data::load("talos").unwrap();
    let mut visual: Vec<PathBuf> = talos
        .geometries
        .iter()
        .filter(|g| g.role == osid_rbd::GeometryRole::Visual)
        .filter_map(|g| match &g.shape {
            osid_rbd::Shape::Mesh { path: Some(p), .. } => Some(p.canonicalize().unwrap()),
            _ => None,
        })
        .collect();
    files.sort();
    visual.sort();
    assert_eq!(files, visual);
    std::fs::remove_dir_all(&elsewhere).unwrap();
}
