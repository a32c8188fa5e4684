//! Controller per-tick time (state update + formulation + solve, warm), closed loop by kinematic
//! integration at 1 kHz:
//! * `talos_stand_reach/{reduced,full}`: two planar feet, joint position and velocity limits,
//!   CoM, right-hand SE3 on a 1 Hz sinusoid, posture — 5 strict levels (+ the contact level);
//! * `hrp2c_armchair/{reduced,full}`: four planar contacts (2 soles, 2 gripper patches), joint
//!   position and velocity limits, hand, gaze, waist (height + pitch) and posture levels.
//! After criterion, each scenario also runs 2,000 ticks and prints the median, 99th percentile
//! and max of the controller's own tick time, and the iteration counts.
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DVector, Vector3};
use osid_benches::erd_dir;
use osid_rbd::{Model, SE3, UrdfOptions};
use osid_tasks::tasks::*;
use osid_tasks::*;
use std::sync::Arc;

struct Scenario {
    m: Arc<Model>,
    ctrl: Controller,
    q: Vec<f64>,
    v: Vec<f64>,
    t: f64,
}

impl Scenario {
    fn tick(&mut self) -> f64 {
        let dt = 1e-3;
        let out = self.ctrl.solve(&self.q, &self.v, self.t).expect("solve");
        let qdd: DVector<f64> = out.qdd.clone();
        let us = out.timings.total_us;
        for i in 0..self.m.nv {
            self.v[i] += qdd[i] * dt;
        }
        let dq: Vec<f64> = self.v.iter().map(|x| x * dt).collect();
        let mut q2 = vec![0.0; self.m.nq];
        osid_rbd::integrate(&self.m, &self.q, &dq, &mut q2).unwrap();
        self.q = q2;
        self.t += dt;
        us
    }
}

fn set_joint(m: &Model, q: &mut [f64], name: &str, v: f64) {
    let j = m.joint_id(name).unwrap();
    q[m.idx_q[j]] = v;
}

fn place_on_ground(m: &Model, q: &mut [f64], sole: &str) {
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
    q[2] -= osid_rbd::frame_placement(m, &d, m.frame_id(sole).unwrap()).translation.z;
}

fn talos(form: Formulation) -> Option<Scenario> {
    let erd = erd_dir()?;
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![erd.clone()], allow_massless_bodies: false };
    let m = Arc::new(Model::from_urdf_file(erd.join("talos_data/robots/talos_reduced.urdf"), &opts).ok()?);
    let mut q = osid_rbd::neutral(&m);
    for side in ["left", "right"] {
        set_joint(&m, &mut q, &format!("leg_{side}_3_joint"), -0.4);
        set_joint(&m, &mut q, &format!("leg_{side}_4_joint"), 0.8);
        set_joint(&m, &mut q, &format!("leg_{side}_5_joint"), -0.4);
    }
    set_joint(&m, &mut q, "arm_right_4_joint", -0.8);
    set_joint(&m, &mut q, "arm_left_4_joint", -0.8);
    place_on_ground(&m, &mut q, "right_sole_link");
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
    // TALOS soles: x −0.111…0.100 m, y ±0.062 m (anchor-figures.md), μ = 0.3 pyramids as TSID.
    for (n, f) in [("right_foot", "right_sole_link"), ("left_foot", "left_sole_link")] {
        let pts = vec![Vector3::new(0.100, 0.062, 0.0), Vector3::new(-0.111, 0.062, 0.0), Vector3::new(-0.111, -0.062, 0.0), Vector3::new(0.100, -0.062, 0.0)];
        ctrl.add_contact(Contact::planar(n, f, pts).with_friction(Friction::Pyramid { mu: 0.3, generators: 4 }), 0.0, 0.0).unwrap();
    }
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
    let com = osid_rbd::center_of_mass(&m, &mut d, &q, None, None).unwrap();
    let hand = osid_rbd::frame_placement(&m, &d, m.frame_id("gripper_right_base_link").unwrap());
    ctrl.push_task(Box::new(JointPositionLimits::new("position_limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
    ctrl.push_task(Box::new(Com::new("com", com, Gains::critical(30.0))), 2).unwrap();
    let mut se3 = Se3::new("right_hand", "gripper_right_base_link", hand, Gains::critical(50.0));
    let h0 = hand;
    se3.reference = Reference::Function(Arc::new(move |t: f64| {
        // 1 Hz, 5 cm sinusoid along y (TSID's exercise), with feed-forward velocity and acceleration.
        let w = std::f64::consts::TAU;
        let mut s = Se3Sample::constant(SE3::new(h0.rotation, h0.translation + Vector3::new(0.0, 0.05 * (w * t).sin(), 0.0)));
        s.vel.linear.y = 0.05 * w * (w * t).cos();
        s.acc.linear.y = -0.05 * w * w * (w * t).sin();
        s
    }));
    ctrl.push_task(Box::new(se3), 3).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", &m, &q[7..].to_vec(), 10.0)), 4).unwrap();
    let nv = m.nv;
    Some(Scenario { m, ctrl, q, v: vec![0.0; nv], t: 0.0 })
}

fn hrp2c_armchair(form: Formulation) -> Scenario {
    let root = osid_benches::repo_root();
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], allow_massless_bodies: false };
    let m = Arc::new(Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts).unwrap());
    let mut q = osid_rbd::neutral(&m);
    for side in ["R", "L"] {
        set_joint(&m, &mut q, &format!("{side}LEG_JOINT2"), -0.6);
        set_joint(&m, &mut q, &format!("{side}LEG_JOINT3"), 1.2);
        set_joint(&m, &mut q, &format!("{side}LEG_JOINT4"), -0.6);
        set_joint(&m, &mut q, &format!("{side}ARM_JOINT3"), -1.57);
    }
    place_on_ground(&m, &mut q, "r_sole");
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
    ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
    ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
    // Gripper patches: 5 cm squares; the frame's z points out of the patch, the reaction into it.
    for (n, f) in [("right_armrest", "r_gripper"), ("left_armrest", "l_gripper")] {
        ctrl.add_contact(Contact::rectangle(n, f, 0.05, 0.05).with_normal(Vector3::new(0.0, 0.0, -1.0)), 0.0, 0.0).unwrap();
    }
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
    let waist = osid_rbd::frame_placement(&m, &d, m.frame_id("waist").unwrap());
    let hand = osid_rbd::frame_placement(&m, &d, m.frame_id("r_wrist").unwrap());
    let cam = osid_rbd::frame_placement(&m, &d, m.frame_id("head_camera").unwrap());
    ctrl.push_task(Box::new(JointPositionLimits::new("position_limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
    ctrl.push_task(Box::new(Se3::new("hand", "r_wrist", hand, Gains::critical(30.0))), 2).unwrap();
    let look = cam.act_point(&Vector3::new(0.1, 0.2, 1.0));
    ctrl.push_task(Box::new(Gaze::new("gaze", "head_camera", look, Gains::critical(20.0))), 3).unwrap();
    let w = SE3::new(waist.rotation, waist.translation + Vector3::new(0.0, 0.0, -0.05));
    ctrl.push_task(Box::new(Se3::new("waist", "waist", w, Gains::critical(20.0)).with_mask([false, false, true, false, true, false])), 4).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", &m, &q[7..].to_vec(), 10.0)), 5).unwrap();
    let nv = m.nv;
    Scenario { m, ctrl, q, v: vec![0.0; nv], t: 0.0 }
}

fn stats(name: &str, s: &mut Scenario) {
    let mut ts = Vec::with_capacity(2000);
    let mut its = Vec::with_capacity(2000);
    for _ in 0..2000 {
        ts.push(s.tick());
        its.push(s.ctrl.output().iterations);
    }
    ts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    its.sort_unstable();
    let o = s.ctrl.output();
    println!(
        "{name:<28} n = {:>3}  tick median {:>7.1} µs  p99 {:>7.1} µs  max {:>7.1} µs  (rbd {:.1}, formulation {:.1}, solve {:.1} µs last)  iterations median {} max {}",
        o.n_variables, ts[1000], ts[1980], ts[1999], o.timings.rbd_us, o.timings.formulation_us, o.timings.solve_us, its[1000], its[1999]
    );
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("controller_tick");
    let mut summary = vec![];
    for form in [Formulation::Reduced, Formulation::Full] {
        let tag = if form == Formulation::Reduced { "reduced" } else { "full" };
        if let Some(mut s) = talos(form) {
            for _ in 0..50 {
                s.tick();
            }
            g.bench_function(format!("talos_stand_reach/{tag}"), |b| b.iter(|| s.tick()));
            summary.push((format!("talos_stand_reach/{tag}"), s));
        }
        let mut s = hrp2c_armchair(form);
        for _ in 0..50 {
            s.tick();
        }
        g.bench_function(format!("hrp2c_armchair/{tag}"), |b| b.iter(|| s.tick()));
        summary.push((format!("hrp2c_armchair/{tag}"), s));
    }
    g.finish();
    println!();
    for (name, mut s) in summary {
        stats(&name, &mut s);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2)).sample_size(20);
    targets = bench
}
criterion_main!(benches);
