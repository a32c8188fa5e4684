//! Synthetic run used by the integration tests: 3 links, 2 joints, one contact with 4 points,
//! 2 tasks, a simulator contact body with 2 points.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};

use osid_capture::{Geometry, JointLimits, Pose, RunLayout, Shape, TickFrame};

pub const LINKS: [&str; 3] = ["base", "l_foot", "r_hand"];
pub const JOINTS: [&str; 2] = ["j_hip", "j_elbow"];

/// A fresh path in a per-process temp directory (the file does not exist).
pub fn temp_path(name: &str) -> PathBuf {
    static N: AtomicU32 = AtomicU32::new(0);
    let dir = std::env::temp_dir().join(format!("osid-capture-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = dir.join(format!(
        "{}-{}.mcap",
        name,
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_file(&p);
    p
}

pub fn layout() -> RunLayout {
    RunLayout {
        robot: "toy".into(),
        scene: "flat".into(),
        nq: 9,
        nv: 8,
        mass: 12.5,
        dt: 0.001,
        joints: JOINTS
            .iter()
            .map(|n| JointLimits {
                name: n.to_string(),
                lower: -1.0,
                upper: 2.0,
                velocity: 5.0,
                effort: 40.0,
            })
            .collect(),
        links: LINKS.iter().map(|s| s.to_string()).collect(),
        contact_frames: vec!["l_sole".into()],
        robot_geometry: vec![
            Geometry {
                frame: "base".into(),
                name: "torso".into(),
                shape: Shape::Box {
                    size: [0.2, 0.3, 0.4],
                },
                pose: Pose::IDENTITY,
                color: [0.5, 0.5, 0.5, 1.0],
            },
            Geometry {
                frame: "l_foot".into(),
                name: "foot".into(),
                shape: Shape::Mesh {
                    url: "/robots/toy/foot.stl".into(),
                    package_url: None,
                    scale: [1.0; 3],
                },
                pose: Pose::from_translation([0.0, 0.0, -0.05]),
                color: [0.2, 0.2, 0.8, 1.0],
            },
            Geometry {
                frame: "r_hand".into(),
                name: "hand".into(),
                shape: Shape::Capsule {
                    radius: 0.03,
                    length: 0.1,
                },
                pose: Pose::IDENTITY,
                color: [0.8, 0.2, 0.2, 1.0],
            },
            Geometry {
                frame: "base".into(),
                name: "head".into(),
                shape: Shape::Sphere { radius: 0.1 },
                pose: Pose::from_translation([0.0, 0.0, 0.3]),
                color: [0.8, 0.8, 0.2, 1.0],
            },
        ],
        environment: vec![
            Geometry {
                frame: "world".into(),
                name: "ground".into(),
                shape: Shape::Plane { half_extent: 5.0 },
                pose: Pose::IDENTITY,
                color: [0.3, 0.3, 0.3, 1.0],
            },
            Geometry {
                frame: "world".into(),
                name: "ramp".into(),
                shape: Shape::Triangles {
                    vertices: vec![
                        [0.0, 0.0, 0.0],
                        [1.0, 0.0, 0.0],
                        [1.0, 1.0, 0.2],
                        [7.0, 7.0, 7.0],
                    ],
                    triangles: vec![[0, 1, 2], [0, 2, 9]],
                },
                pose: Pose::IDENTITY,
                color: [0.6, 0.4, 0.2, 1.0],
            },
        ],
        force_scale: 1.0 / 500.0,
        extra: serde_json::json!({"controller": "reduced", "robot": "must not override"}),
    }
}

/// Deterministic values of tick `k`.
pub fn joint_position(k: usize, j: usize) -> f64 {
    0.1 * (j as f64 + 1.0) * ((k as f64) * 1e-3).sin()
}
pub fn link_translation(k: usize, l: usize) -> [f64; 3] {
    [l as f64, 0.01 * k as f64, 0.5 + 1e-4 * (k % 97) as f64]
}
pub fn total_us(k: usize) -> f64 {
    100.0 + (k % 13) as f64
}
pub fn hand_error(k: usize) -> [f64; 3] {
    [1e-3 * k as f64, -2e-3, 0.5]
}
pub fn fz(k: usize) -> f64 {
    300.0 + (k % 50) as f64
}

/// Fills `f` for tick `k` at time `k · dt`, with the allocation-free `push_*` helpers.
pub fn fill(f: &mut TickFrame, k: usize, dt: f64) {
    f.t = k as f64 * dt;
    f.q.extend_from_slice(&[
        0.0,
        0.0,
        0.8,
        0.0,
        0.0,
        0.0,
        1.0,
        joint_position(k, 0),
        joint_position(k, 1),
    ]);
    f.v.extend_from_slice(&[0.0; 8]);
    for j in 0..2 {
        f.joint_position.push(joint_position(k, j));
        f.joint_velocity.push(0.5 * j as f64);
        f.joint_effort.push(10.0 + j as f64 + 1e-3 * k as f64);
    }
    for l in 0..3 {
        f.link_poses.push(Pose::new(
            link_translation(k, l),
            [0.0, 0.0, (0.1 * l as f64).sin(), (0.1 * l as f64).cos()],
        ));
    }
    f.base_height = 0.8;
    f.com = [0.01, 0.0, 0.75 + 1e-5 * k as f64];
    f.com_vel = [0.0, 0.0, 0.01];
    f.cp = [0.02, 0.0, 0.0];
    f.zmp = if k.is_multiple_of(2) {
        Some([0.015, 0.0, 0.0])
    } else {
        None
    };
    f.support_polygon.extend_from_slice(&[
        [0.1, 0.1, 0.0],
        [-0.1, 0.1, 0.0],
        [-0.1, -0.1, 0.0],
        [0.1, -0.1, 0.0],
    ]);
    let c = f.push_contact("l_sole");
    c.points.extend_from_slice(&[
        [0.1, 0.1, 0.0],
        [-0.1, 0.1, 0.0],
        [-0.1, -0.1, 0.0],
        [0.1, -0.1, 0.0],
    ]);
    let fzk = fz(k);
    for _ in 0..4 {
        c.forces.push([1.0, 0.0, fzk / 4.0]);
        c.normal_forces.push(fzk / 4.0);
    }
    c.force = [4.0, 0.0, fzk];
    c.moment = [0.0, 0.1, 0.0];
    c.cap = if k < 10 { Some(100.0 * k as f64) } else { None };
    f.push_sim_contact(
        "l_foot",
        [0.1, 0.1, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 100.0],
    );
    f.push_sim_contact(
        "l_foot",
        [-0.1, 0.1, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 150.0],
    );
    f.push_task("com", 1, &[1e-4, 0.0, 0.0], 0.0, 3);
    if k % 100 != 99 {
        f.push_task("hand", 2, &hand_error(k), 1e-3, 3);
        f.push_level(2, 1e-3, ["hand"]);
    }
    f.push_level(1, 0.0, ["com"]);
    f.set_status("optimal");
    f.iterations = 7 + k % 3;
    f.n_variables = 42;
    f.active_inequalities = 5;
    f.contact_slack = 1e-9;
    f.timings.rbd_us = 10.0;
    f.timings.formulation_us = 20.0;
    f.timings.solve_us = 50.0;
    f.timings.total_us = total_us(k);
}

pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}
