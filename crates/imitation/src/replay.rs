//! An MCAP replay of a retargeting for Foxglove: per retargeted frame, at the recording's time,
//!
//! * [`SCENE_TOPIC`] (`foxglove.SceneUpdate`): the robot as a stick figure (its joints' origins,
//!   each joined to its parent's), the calibrated targets `ᵂT*_qi` (4.4) as spheres on the
//!   robot, and the human skeleton (its nodes as spheres, its bones as sticks) mapped by `ᵂT_M`
//!   and shifted sideways by `human_offset`, so the two stand side by side;
//! * [`Q_TOPIC`] (JSON): the retargeted configuration `q(t)`.
use crate::calibration::Calibration;
use crate::error::{ImitationError, Result};
use crate::retarget::Retargeted;
use nalgebra::Vector3;
use osid_capture::foxglove::messages as fx;
use osid_capture::{LogOptions, LogStats, LogWriter};
use osid_mocap::Recording;
use osid_rbd::Model;
use std::path::Path;

pub const SCENE_TOPIC: &str = "/imitation/scene";
pub const Q_TOPIC: &str = "/imitation/q";

const ROBOT_COLOR: [f64; 4] = [0.2, 0.45, 0.9, 1.0];
const HUMAN_COLOR: [f64; 4] = [0.95, 0.55, 0.15, 1.0];
const TARGET_COLOR: [f64; 4] = [0.9, 0.15, 0.15, 0.8];

fn log_error(e: osid_capture::CaptureError) -> ImitationError {
    ImitationError::Log(e.to_string())
}

fn point(p: &Vector3<f64>) -> fx::Point3 {
    fx::Point3 { x: p.x, y: p.y, z: p.z }
}

fn color(c: [f64; 4]) -> Option<fx::Color> {
    Some(fx::Color { r: c[0], g: c[1], b: c[2], a: c[3] })
}

fn timestamp(t: f64) -> Option<fx::Timestamp> {
    let ns = (t.max(0.0) * 1e9).round() as u64;
    Some(fx::Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32))
}

/// A stick figure: a line segment from each point to its parent's.
fn sticks(id: &str, t: f64, points: &[Vector3<f64>], parents: impl Iterator<Item = (usize, usize)>, c: [f64; 4]) -> fx::SceneEntity {
    let mut segs = vec![];
    for (child, parent) in parents {
        segs.push(point(&points[parent]));
        segs.push(point(&points[child]));
    }
    let line = fx::LinePrimitive { r#type: fx::line_primitive::Type::LineList as i32, thickness: 0.02, points: segs, color: color(c), ..Default::default() };
    fx::SceneEntity { timestamp: timestamp(t), frame_id: "world".into(), id: id.into(), lines: vec![line], ..Default::default() }
}

fn spheres(id: &str, t: f64, points: impl Iterator<Item = Vector3<f64>>, diameter: f64, c: [f64; 4]) -> fx::SceneEntity {
    let spheres = points
        .map(|p| fx::SpherePrimitive {
            pose: Some(fx::Pose { position: Some(fx::Vector3 { x: p.x, y: p.y, z: p.z }), orientation: Some(fx::Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }) }),
            size: Some(fx::Vector3 { x: diameter, y: diameter, z: diameter }),
            color: color(c),
        })
        .collect();
    fx::SceneEntity { timestamp: timestamp(t), frame_id: "world".into(), id: id.into(), spheres, ..Default::default() }
}

/// Writes the replay of `retargeted` (made from `recording` through `calib`) to `path`
/// (overwritten), the human shifted by `human_offset` (e.g. 1 m to the robot's left).
pub fn write_replay(path: impl AsRef<Path>, recording: &dyn Recording, model: &Model, calib: &Calibration, retargeted: &Retargeted, human_offset: Vector3<f64>) -> Result<LogStats> {
    let mut log = LogWriter::create(path, &LogOptions { overwrite: true, ..Default::default() }).map_err(log_error)?;
    let scene = log.add_encoded_channel::<fx::SceneUpdate>(SCENE_TOPIC).map_err(log_error)?;
    let q_ch = log.add_json_channel(Q_TOPIC, "osid.imitation.Configuration", r#"{"type":"object","properties":{"t":{"type":"number"},"q":{"type":"array","items":{"type":"number"}}}}"#).map_err(log_error)?;
    let mut data = model.create_data();
    let mut targets = vec![];
    let first_joint = if model.has_free_flyer { 2 } else { 1 };
    for ((&k, &t), q) in retargeted.frames.iter().zip(&retargeted.times).zip(&retargeted.q) {
        osid_rbd::forward_kinematics(model, &mut data, q)?;
        let robot: Vec<Vector3<f64>> = data.oMi.iter().map(|m| m.translation).collect();
        let pose = recording.pose(k)?;
        calib.targets(&pose, &mut targets);
        let human: Vec<Vector3<f64>> = pose.joints.iter().map(|j| calib.point(&j.translation.vector) + human_offset).collect();
        let human_parents = recording.bones();
        let update = fx::SceneUpdate {
            deletions: vec![],
            entities: vec![
                sticks("robot", t, &robot, (first_joint..model.njoints).map(|j| (j, model.parents[j])), ROBOT_COLOR),
                sticks("human", t, &human, human_parents.into_iter(), HUMAN_COLOR),
                spheres("human nodes", t, human.iter().copied(), 0.02, HUMAN_COLOR),
                spheres("targets", t, targets.iter().map(|x| x.translation), 0.04, TARGET_COLOR),
            ],
        };
        log.write_encoded(scene, t, &update).map_err(log_error)?;
        log.write_json(q_ch, t, &serde_json::json!({ "t": t, "q": q })).map_err(log_error)?;
    }
    log.finish().map_err(log_error)
}
