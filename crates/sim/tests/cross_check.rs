//! Native simulator against the rapier backend: same URDF, same open-loop torques.
mod common;
use common::*;
use osid_rbd::{Model, UrdfOptions};
use osid_sim::*;

fn arm() -> Model {
    Model::from_urdf_file(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/arm3.urdf"), &UrdfOptions::default()).unwrap()
}

fn torque(t: f64, i: usize) -> f64 {
    let amp = [0.5, 0.5, 0.3, 0.02];
    amp[i] * (2.0 * std::f64::consts::PI * (0.7 + 0.4 * i as f64) * t + i as f64).sin()
}

#[test]
fn rapier_state_roundtrip() {
    let model = hrp2c(true);
    let mut r = RapierSim::new(model.clone(), &Scene::empty(), RapierOptions::default()).unwrap();
    let mut q = hrp2c_standing_q(&model);
    let qu = quat([0.0, 0.6, 0.8], 0.4);
    q[3..7].copy_from_slice(&qu);
    for i in 7..model.nq {
        q[i] = 0.1 * ((i * 7) % 5) as f64 - 0.2;
    }
    let v: Vec<f64> = (0..model.nv).map(|i| 0.05 * ((i * 3) % 7) as f64 - 0.15).collect();
    r.set_state(&q, &v).unwrap();
    let eq = q.iter().zip(r.q()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let ev = v.iter().zip(r.v()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("rapier set/get round trip: |Δq|∞ = {eq:.2e}, |Δv|∞ = {ev:.2e}");
    assert!(eq < 1e-9 && ev < 1e-9);
}

/// Runs native (with `substeps`) and rapier (with `iters` internal substeps) side by side for
/// 1 s of open-loop torques; returns the max state error.
fn arm_error(substeps: usize, rapier_substeps: usize, iters: usize) -> (f64, Vec<f64>, Vec<f64>) {
    let model = arm();
    let dt = 1e-3;
    let mut nat = Simulator::new(model.clone(), &Scene::empty(), SimOptions { dt, substeps, gravity: Some([0.0; 3]), ..Default::default() }).unwrap();
    let mut rap = RapierSim::new(model.clone(), &Scene::empty(), RapierOptions { dt, substeps: rapier_substeps, solver_iterations: iters, gravity: Some([0.0; 3]), ..Default::default() }).unwrap();
    let q0 = [0.3, -0.5, 0.8, 0.2];
    let v0 = [0.2, -0.1, 0.1, 0.1];
    nat.set_state(&q0, &v0).unwrap();
    rap.set_state(&q0, &v0).unwrap();
    let mut max_err: f64 = 0.0;
    let mut tau = [0.0; 4];
    for k in 0..1000 {
        let t = k as f64 * dt;
        for i in 0..4 {
            tau[i] = torque(t, i);
        }
        nat.step(&tau).unwrap();
        rap.step(&tau).unwrap();
        let e = nat.q().iter().chain(nat.v()).zip(rap.q().iter().chain(rap.v())).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        max_err = max_err.max(e);
    }
    let fin = nat.q().iter().chain(nat.v()).copied().collect();
    let fin_r = rap.q().iter().chain(rap.v()).copied().collect();
    (max_err, fin, fin_r)
}

#[test]
fn fixed_base_arm_open_loop_torques_match_rapier() {
    // Gravity off: a torque-driven motion (the hanging triple pendulum is chaotic under gravity
    // and amplifies any difference). Both are first-order integrators that differ at O(h) (rapier's multibody solver treats the
    // velocity-dependent terms differently): at h = 1 ms the trajectories drift apart by ~1e-1
    // over 1 s of this motion, which shrinks 10x per 10x smaller h. Compare at h = 0.01 ms
    // (control period 1 ms, 100 substeps in both), rapier with one internal PGS substep.
    let (e1, a, b) = arm_error(1, 1, 1);
    println!("arm, 1 s, h = 1 ms: max |native − rapier|∞ over (q, v) = {e1:.3e}");
    let (e20, _, _) = arm_error(100, 100, 1);
    println!("arm, 1 s, h = 0.01 ms: max |native − rapier|∞ over (q, v) = {e20:.3e}");
    println!("  final native (h = 1 ms) {a:.5?}\n  final rapier (h = 1 ms) {b:.5?}");
    assert!(e20 <= 1e-3, "{e20}");
}

/// hrp2c dropped 5 cm onto the floor, lying on its back, posture held by a joint PD (gains
/// scaled by M_ii, stable in flight) plus gravity compensation: after 2 s, the set of bodies that carry a contact force is the same in both.
#[test]
fn humanoid_drop_gives_the_same_resting_contact_set() {
    let model = hrp2c(true);
    let mut q0 = hrp2c_standing_q(&model);
    // Lying on its back: rotate by −90° about y (front up, head towards −x).
    q0[3..7].copy_from_slice(&quat([0.0, 1.0, 0.0], -std::f64::consts::FRAC_PI_2));
    // Lowest point of the robot at this orientation (native collision check), then 5 cm above.
    q0[2] = 0.0;
    let mut data = model.create_data();
    osid_rbd::forward_kinematics(&model, &mut data, &q0).unwrap();
    let cw = CollisionWorld::new(&model, &Scene::empty(), 0.0).unwrap();
    let mut zmin = f64::INFINITY;
    for (s, rs) in cw.robot.iter().enumerate() {
        let m = cw.shape_placement(&data, s);
        let a = rs.shape.compute_aabb(&osid_sim::collision::se3_to_pose(&m));
        zmin = zmin.min(a.mins.z);
    }
    q0[2] = -zmin + 0.05;
    let v0 = vec![0.0; model.nv];
    let mut nat = Simulator::new(model.clone(), &Scene::flat(0.8), SimOptions::default()).unwrap();
    let mut rap = RapierSim::new(model.clone(), &Scene::flat(0.8), RapierOptions::default()).unwrap();
    nat.set_state(&q0, &v0).unwrap();
    rap.set_state(&q0, &v0).unwrap();
    let mut pd_n = Pd::soft(&model, &q0, 20.0);
    let mut pd_r = Pd::soft(&model, &q0, 20.0);
    let mut tau = vec![0.0; nat.n_actuated()];
    for _ in 0..2000 {
        pd_n.torque(&nat.q().to_vec(), &nat.v().to_vec(), &mut tau);
        nat.step(&tau).unwrap();
        pd_r.torque(&rap.q().to_vec(), &rap.v().to_vec(), &mut tau);
        rap.step(&tau).unwrap();
    }
    let set_n: std::collections::BTreeSet<String> =
        nat.contacts().iter().filter(|c| c.normal_force() > 1.0).map(|c| model.names[c.joint].clone()).collect();
    let set_r: std::collections::BTreeSet<String> =
        rap.contacts().iter().filter(|c| c.force.norm() > 1.0).map(|c| model.names[c.joint].clone()).collect();
    println!("resting contact set after the drop: native {set_n:?}\n                                   rapier {set_r:?}");
    println!("base z native {:.4}, rapier {:.4}", nat.q()[2], rap.q()[2]);
    assert!(!set_n.is_empty());
    assert_eq!(set_n, set_r);
}

/// A 10 kg box resting on flat ground (μ = 0.8) under gravity tilted by 0.2 rad-ish
/// (g = (2, 0, −9.81) m/s², tangential / normal = 0.2): rapier's reported contact forces must
/// balance the weight in all three axes (the friction included), and the box must stay put.
#[test]
fn rapier_reports_friction_and_holds_a_box_on_tilted_gravity() {
    let model = box_model([0.3, 0.2, 0.1], 10.0);
    let g = [2.0, 0.0, -9.81];
    let mut rap = RapierSim::new(model.clone(), &Scene::flat(0.8), RapierOptions { gravity: Some(g), ..Default::default() }).unwrap();
    let mut q0 = vec![0.0; model.nq];
    q0[6] = 1.0;
    q0[2] = 0.05;
    rap.set_state(&q0, &vec![0.0; model.nv]).unwrap();
    let mut sum = nalgebra::Vector3::zeros();
    let (settle, avg) = (500, 500);
    for k in 0..settle + avg {
        rap.step(&[]).unwrap();
        if k >= settle {
            sum += rap.contacts().iter().map(|c| c.force).sum::<nalgebra::Vector3<f64>>();
        }
    }
    let f = sum / avg as f64;
    let w = nalgebra::Vector3::new(-10.0 * g[0], 0.0, -10.0 * g[2]);
    println!("mean contact force {f:?} (weight balance {w:?}); box moved {:.3} mm in x", (rap.q()[0] - q0[0]) * 1e3);
    // Friction balances the tangential gravity (20 N) to 2 %, the normal force the weight.
    assert!((f.x - w.x).abs() <= 0.02 * w.x.abs(), "tangential {} N against {} N", f.x, w.x);
    assert!(f.y.abs() <= 0.2 && (f.z - w.z).abs() <= 0.01 * w.z, "{f:?}");
    assert!((rap.q()[0] - q0[0]).abs() < 1e-3, "box slid {} m", rap.q()[0] - q0[0]);
}

/// hrp2c standing under PD + gravity compensation with gravity tilted forwards (g_x = 0.5 and
/// 1 m/s², tangential / normal = 0.05 and 0.1 on μ = 1 ground), 2 s. The native engine holds the
/// soles exactly; rapier's reported forces balance the tilted weight, but its multibody feet
/// creep forwards although the load is far inside the friction cone (0.15 mm and 0.63 mm here,
/// growing faster than the load; a rigid box at a ratio of 0.2 moves 0.002 mm, see above). This
/// is the gap behind the ladder's failure on rapier (crates/scenario/README.md): there the
/// standing sole carries a ratio of 0.57 and slides 33 mm in 0.4 s, unchanged with μ = 3, 32
/// solver iterations, contact recycling off or no warm start. The bound below is that measured
/// gap, so a worse creep fails.
#[test]
fn humanoid_under_tilted_gravity_native_holds_and_rapier_creeps() {
    let model = hrp2c(true);
    let q0 = hrp2c_standing_q(&model);
    let fid = model.frame_id("r_sole").unwrap();
    let sole = |q: &[f64]| {
        let mut d = model.create_data();
        osid_rbd::forward_kinematics(&model, &mut d, q).unwrap();
        osid_rbd::frame_placement(&model, &d, fid).translation
    };
    let s0 = sole(&q0);
    let mass = model.total_mass();
    for (gx, creep_bound) in [(0.5, 0.5e-3), (1.0, 2e-3)] {
        let g = [gx, 0.0, -9.81];
        let mut tilted = model.clone();
        tilted.gravity.linear = nalgebra::Vector3::new(g[0], g[1], g[2]);
        let mut rap = RapierSim::new(model.clone(), &Scene::flat(1.0), RapierOptions { gravity: Some(g), ..Default::default() }).unwrap();
        let mut nat = Simulator::new(tilted.clone(), &Scene::flat(1.0), SimOptions::default()).unwrap();
        rap.set_state(&q0, &vec![0.0; model.nv]).unwrap();
        nat.set_state(&q0, &vec![0.0; model.nv]).unwrap();
        let (mut pd_r, mut pd_n) = (Pd::new(&tilted, &q0), Pd::new(&tilted, &q0));
        let mut tau = vec![0.0; rap.n_actuated()];
        let mut fsum = nalgebra::Vector3::zeros();
        for k in 0..2000 {
            pd_r.torque(&rap.q().to_vec(), &rap.v().to_vec(), &mut tau);
            rap.step(&tau).unwrap();
            pd_n.torque(&nat.q().to_vec(), &nat.v().to_vec(), &mut tau);
            nat.step(&tau).unwrap();
            if k >= 1000 {
                fsum += rap.contacts().iter().map(|c| c.force).sum::<nalgebra::Vector3<f64>>();
            }
        }
        let (dn, dr) = ((sole(nat.q()) - s0).xy().norm(), (sole(rap.q()) - s0).xy().norm());
        let fx = fsum.x / 1000.0;
        println!("g_x = {gx}: r_sole moved native {:.4} mm, rapier {:.3} mm; rapier mean Σf_x {fx:.2} N (−m g_x = {:.2} N)", dn * 1e3, dr * 1e3, -mass * gx);
        assert!(dn < 1e-6, "native sole moved {dn} m");
        assert!((fx + mass * gx).abs() <= 0.1 * mass * gx, "rapier's friction {fx} N against {} N", -mass * gx);
        assert!(dr <= creep_bound, "rapier sole crept {dr} m (> {creep_bound} m)");
    }
}
