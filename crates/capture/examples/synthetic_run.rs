//! Writes a synthetic run log (a toy biped swaying on two feet, 3 s at 1 kHz) to try the readers,
//! the plots and Foxglove without running the controller:
//!
//! `cargo run -p osid-capture --example synthetic_run -- run.mcap [seconds]`

use osid_capture::{
    Event, EventKind, Geometry, JointLimits, Pose, Recorder, RecorderOptions, RunLayout, Shape,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "synthetic_run.mcap".into());
    let seconds: f64 = match args.next() {
        Some(s) => s.parse()?,
        None => 3.0,
    };
    let links = ["pelvis", "l_foot", "r_foot"];
    let box_on = |frame: &str, size: [f64; 3], z: f64| Geometry {
        frame: frame.into(),
        name: frame.into(),
        shape: Shape::Box { size },
        pose: Pose::from_translation([0.0, 0.0, z]),
        color: [0.7, 0.7, 0.75, 1.0],
    };
    let layout = RunLayout {
        robot: "toy_biped".into(),
        scene: "flat".into(),
        nq: 9,
        nv: 8,
        mass: 30.0,
        dt: 1e-3,
        joints: ["l_hip", "r_hip"]
            .iter()
            .map(|n| JointLimits {
                name: n.to_string(),
                lower: -1.5,
                upper: 1.5,
                velocity: 6.0,
                effort: 80.0,
            })
            .collect(),
        links: links.iter().map(|s| s.to_string()).collect(),
        contact_frames: vec!["l_foot".into(), "r_foot".into()],
        robot_geometry: vec![
            box_on("pelvis", [0.2, 0.3, 0.15], 0.0),
            box_on("l_foot", [0.2, 0.1, 0.04], 0.02),
            box_on("r_foot", [0.2, 0.1, 0.04], 0.02),
        ],
        environment: vec![Geometry {
            frame: "world".into(),
            name: "ground".into(),
            shape: Shape::Plane { half_extent: 3.0 },
            pose: Pose::IDENTITY,
            color: [0.4, 0.4, 0.4, 1.0],
        }],
        force_scale: 1.0 / 500.0,
        extra: serde_json::json!({"generator": "osid-capture synthetic_run example"}),
    };
    let options = RecorderOptions {
        overwrite: true,
        ..RecorderOptions::default()
    };
    let mut rec = Recorder::create(&path, layout, options)?;
    rec.event(Event::new(0.0, EventKind::Phase, "sway", "start"))?;
    let n = (seconds / 1e-3).round() as usize;
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let y = 0.05 * (std::f64::consts::TAU * 0.5 * t).sin();
        let mut f = rec.frame();
        f.t = t;
        f.q.extend_from_slice(&[0.0, y, 0.8, 0.0, 0.0, 0.0, 1.0, 0.2 * y, -0.2 * y]);
        f.v.extend_from_slice(&[0.0; 8]);
        f.joint_position.extend_from_slice(&[0.2 * y, -0.2 * y]);
        f.joint_velocity.extend_from_slice(&[0.0, 0.0]);
        f.joint_effort.extend_from_slice(&[30.0 * y, -30.0 * y]);
        f.link_poses.push(Pose::from_translation([0.0, y, 0.8]));
        f.link_poses.push(Pose::from_translation([0.0, 0.1, 0.0]));
        f.link_poses.push(Pose::from_translation([0.0, -0.1, 0.0]));
        f.base_height = 0.8;
        f.com = [0.0, y, 0.75];
        f.cp = [0.0, 1.2 * y, 0.0];
        f.zmp = Some([0.0, 1.1 * y, 0.0]);
        f.support_polygon.extend_from_slice(&[
            [0.1, 0.15, 0.0],
            [-0.1, 0.15, 0.0],
            [-0.1, -0.15, 0.0],
            [0.1, -0.15, 0.0],
        ]);
        let w = 0.5 + 2.0 * y; // share of the weight on the left foot
        for (name, side, share) in [("l_foot", 0.1, w), ("r_foot", -0.1, 1.0 - w)] {
            let c = f.push_contact(name);
            let fz = 30.0 * 9.81 * share;
            for (dx, dy) in [(0.1, 0.05), (-0.1, 0.05), (-0.1, -0.05), (0.1, -0.05)] {
                c.points.push([dx, side + dy, 0.0]);
                c.forces.push([0.0, 0.0, fz / 4.0]);
                c.normal_forces.push(fz / 4.0);
            }
            c.force = [0.0, 0.0, fz];
            f.push_sim_contact(name, [0.0, side, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, fz]);
        }
        f.push_task("com", 1, &[0.0, y - 0.05 * (t * 3.0).sin(), 0.0], 0.0, 3);
        f.push_task("posture", 2, &[0.01 * y, -0.01 * y], 1e-4, 2);
        f.push_level(1, 0.0, ["com"]);
        f.push_level(2, 1e-4, ["posture"]);
        f.set_status("optimal");
        f.iterations = 6;
        f.n_variables = 40;
        f.timings.total_us = 60.0 + 10.0 * y.abs();
        rec.submit(f)?;
    }
    rec.event(Event::new(
        (n.max(1) - 1) as f64 * 1e-3,
        EventKind::End,
        "",
        "done",
    ))?;
    let stats = rec.finish()?;
    println!(
        "{path}: {} ticks, {} messages, {} bytes",
        stats.ticks, stats.messages, stats.bytes
    );
    Ok(())
}
