//! The closed loop a Rust controller embeds, wired by hand through the facade crate: a model, a
//! controller with two sole contacts and a small stack, the native simulator under torque
//! control, and the MCAP recorder (writer thread; the control path only fills a recycled frame).
//!
//! `cargo run --release -p osid --example closed_loop [-- out.mcap]`
//!
//! hrp2c stands and brings its right hand 15 cm forward and 25 cm up in 2 s; the program exits
//! non-zero unless the hand is within 1 cm of its target and both feet stayed down.
use nalgebra::{Matrix3, Vector3};
use osid::capture::{self as cap, Recorder, RecorderOptions, RunLayout};
use osid::rbd::{FrameKind, Model, SE3, UrdfOptions};
use osid::sim::{Scene, SimOptions, Simulator};
use osid::tasks::{Contact, Controller, ControllerOptions, Friction, Gains, tasks::*};
use std::sync::Arc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::args().nth(1).map(std::path::PathBuf::from).unwrap_or_else(|| std::env::temp_dir().join("osid_closed_loop.mcap"));
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], ..Default::default() };
    let model = Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts)?;

    // Initial posture: knees and elbows bent, soles on the floor.
    let mut q = osid::rbd::neutral(&model);
    for (j, v) in [("RLEG_JOINT2", -0.2), ("RLEG_JOINT3", 0.4), ("RLEG_JOINT4", -0.2), ("LLEG_JOINT2", -0.2), ("LLEG_JOINT3", 0.4), ("LLEG_JOINT4", -0.2), ("RARM_JOINT3", -0.5), ("LARM_JOINT3", -0.5)] {
        q[model.idx_q[model.joint_id(j)?]] = v;
    }
    let mut data = model.create_data();
    osid::rbd::forward_kinematics(&model, &mut data, &q)?;
    let sole = osid::rbd::frame_placement(&model, &data, model.frame_id("r_sole")?);
    q[2] -= sole.translation.z;
    osid::rbd::forward_kinematics(&model, &mut data, &q)?;
    let hand0 = osid::rbd::frame_placement(&model, &data, model.frame_id("r_gripper")?).translation;
    let target = hand0 + Vector3::new(0.15, 0.0, 0.25);

    // Controller: contacts on top (implicitly), then limits, CoM, hand, posture.
    let mut ctrl = Controller::new(Arc::new(model.clone()), ControllerOptions::default());
    for (name, frame) in [("right_foot", "r_sole"), ("left_foot", "l_sole")] {
        let c = Contact::rectangle(name, frame, 0.24, 0.136).with_friction(Friction::Pyramid { mu: 0.7, generators: 4 });
        ctrl.add_contact(c, 0.0, 0.0)?;
    }
    ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0)?;
    ctrl.push_task(Box::new(JointVelocityLimits::new("vlimits")), 1)?;
    let com0 = osid::rbd::center_of_mass(&model, &mut data, &q, None, None)?;
    ctrl.push_task(Box::new(Com::new("com", com0, Gains::critical(20.0))), 2)?;
    let hand = Se3::new("hand", "r_gripper", SE3::new(Matrix3::identity(), target), Gains::critical(30.0))
        .with_mask([true, true, true, false, false, false])
        .with_min_jerk(hand0, 0.0, 1.5);
    ctrl.push_task(Box::new(hand), 3)?;
    ctrl.push_task(Box::new(Posture::all("posture", &model, &q[7..], 10.0)), 4)?;

    // Plant.
    let mut sim = Simulator::new(model.clone(), &Scene::flat(0.8), SimOptions::default())?;
    sim.set_state(&q, &vec![0.0; model.nv])?;

    // Recorder: a minimal layout (joints and link frames; no geometry).
    let links: Vec<usize> = model.frames.iter().enumerate().filter(|(_, f)| f.kind == FrameKind::Body).map(|(k, _)| k).collect();
    let joints: Vec<cap::JointLimits> = model
        .actuated_joint_names()
        .iter()
        .map(|n| {
            let j = model.joint_id(n).unwrap();
            let (iq, iv) = (model.idx_q[j], model.idx_v[j]);
            cap::JointLimits { name: n.clone(), lower: model.lower_position_limit[iq], upper: model.upper_position_limit[iq], velocity: model.velocity_limit[iv], effort: model.effort_limit[iv] }
        })
        .collect();
    let layout = RunLayout {
        robot: model.name.clone(),
        scene: "flat".into(),
        nq: model.nq,
        nv: model.nv,
        mass: model.total_mass(),
        dt: 1e-3,
        joints,
        links: links.iter().map(|&f| model.frames[f].name.clone()).collect(),
        contact_frames: vec!["r_sole".into(), "l_sole".into()],
        robot_geometry: vec![],
        environment: vec![],
        force_scale: 1.0 / 500.0,
        extra: serde_json::json!({ "scenario": "closed_loop example" }),
    };
    let mut rec = Recorder::create(&out, layout, RecorderOptions { overwrite: true, ..Default::default() })?;

    let (mut qs, mut vs) = (q.clone(), vec![0.0; model.nv]);
    let mut min_feet_force = f64::INFINITY;
    for k in 0..2500 {
        let t = k as f64 * 1e-3;
        qs.copy_from_slice(sim.q());
        vs.copy_from_slice(sim.v());
        ctrl.solve(&qs, &vs, t)?;
        let o = ctrl.output();
        // Log: fill a recycled frame (no allocation in steady state) and hand it to the writer.
        let mut fr = rec.frame();
        fr.t = t;
        fr.q.extend_from_slice(&qs);
        fr.v.extend_from_slice(&vs);
        fr.joint_position.extend_from_slice(&qs[7..]);
        fr.joint_velocity.extend_from_slice(&vs[6..]);
        fr.joint_effort.extend_from_slice(o.tau.as_slice());
        for &f in &links {
            let m = osid::rbd::frame_placement(&model, ctrl.data(), f);
            let r = nalgebra::UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(m.rotation));
            fr.link_poses.push(cap::Pose::new(m.translation.into(), [r.i, r.j, r.k, r.w]));
        }
        fr.base_height = qs[2];
        fr.com = ctrl.data().com[0].into();
        for c in &o.contacts {
            let r = fr.push_contact(&c.name);
            r.force = c.force.into();
            r.normal_forces.extend_from_slice(&c.normal_forces);
        }
        for r in &o.tasks {
            fr.push_task(&r.name, r.priority, &r.error, r.slack_norm, r.active_rows);
        }
        fr.timings.total_us = o.timings.total_us;
        rec.submit(fr)?;
        let tau = o.tau.clone();
        sim.step(tau.as_slice())?;
        let feet: f64 = sim.contacts().iter().map(|c| c.normal_force()).sum();
        if k > 0 {
            min_feet_force = min_feet_force.min(feet);
        }
    }
    let stats = rec.finish()?;
    osid::rbd::forward_kinematics(&model, &mut data, sim.q())?;
    let hand = osid::rbd::frame_placement(&model, &data, model.frame_id("r_gripper")?).translation;
    let err = (hand - target).norm();
    println!("hand error {:.2} mm, base height {:.3} m, min total normal force {min_feet_force:.1} N, log {} ticks, {} bytes -> {}", err * 1e3, sim.q()[2], stats.ticks, stats.bytes, out.display());
    if err > 0.01 || sim.q()[2] < 0.6 || min_feet_force < 0.5 * model.total_mass() * 9.81 {
        return Err("closed loop did not reach the target standing".into());
    }
    Ok(())
}
