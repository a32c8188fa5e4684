//! Box-on-plane contact tests of the native simulator: resting drift, sliding deceleration,
//! incline stick/slip, drop without bounce.
mod common;
use common::*;
use nalgebra::Vector3;
use osid_sim::*;

const G: f64 = 9.81;

fn sim_with(scene: &Scene) -> Simulator {
    Simulator::new(box_model([0.2, 0.2, 0.2], 1.0), scene, SimOptions::default()).unwrap()
}

#[test]
fn box_resting_on_plane_does_not_drift() {
    let mut sim = sim_with(&Scene::flat(0.8));
    let mut q = osid_rbd::neutral(sim.model());
    q[2] = 0.1;
    sim.set_state(&q, &[0.0; 6]).unwrap();
    let q0 = q.clone();
    let mut max_dev: f64 = 0.0;
    for _ in 0..10_000 {
        sim.step(&[]).unwrap();
        for i in 0..3 {
            max_dev = max_dev.max((sim.q()[i] - q0[i]).abs());
        }
    }
    let fz: f64 = sim.contacts().iter().map(|c| c.force.z).sum();
    println!("resting box: max position deviation over 10 s = {max_dev:.3e} m, Σ f_z = {fz:.9} N, {} contacts", sim.contacts().len());
    assert_eq!(sim.contacts().len(), 4);
    assert!(max_dev <= 1e-6, "drift {max_dev}");
    assert!((fz - G).abs() < 1e-6);
}

#[test]
fn sliding_box_decelerates_at_mu_g() {
    let mu = 0.5;
    let mut sim = sim_with(&Scene::flat(mu));
    let mut q = osid_rbd::neutral(sim.model());
    q[2] = 0.1;
    let mut v = [0.0; 6];
    v[0] = 3.0;
    sim.set_state(&q, &v).unwrap();
    for _ in 0..50 {
        sim.step(&[]).unwrap();
    }
    let (t0, v0) = (sim.time(), sim.v()[0]);
    for _ in 0..400 {
        sim.step(&[]).unwrap();
    }
    let (t1, v1) = (sim.time(), sim.v()[0]);
    let a = (v0 - v1) / (t1 - t0);
    let rel = (a - mu * G).abs() / (mu * G);
    println!("sliding box: deceleration {a:.6} m/s², μg = {:.6}, relative error {rel:.2e}", mu * G);
    assert!(rel < 0.02);
    // And it stops (static friction holds afterwards).
    for _ in 0..1000 {
        sim.step(&[]).unwrap();
    }
    assert!(sim.v()[0].abs() < 1e-9, "still moving: {}", sim.v()[0]);
}

fn incline_scene(theta: f64, mu: f64) -> Scene {
    // Plane through the origin with normal tilted about y by theta: slope descends toward +x.
    Scene {
        name: "incline".into(),
        objects: vec![EnvObject {
            name: "slope".into(),
            shape: EnvShape::Plane { normal: Vector3::new(theta.sin(), 0.0, theta.cos()), offset: 0.0 },
            pose: osid_rbd::SE3::identity(),
            friction: mu,
        }],
    }
}

/// Box resting on the incline (rotated by theta about y), returns its displacement along the
/// slope after `t` seconds and the last velocity along the slope.
fn run_incline(theta: f64, mu: f64, t: f64) -> (f64, f64) {
    let mut sim = sim_with(&incline_scene(theta, mu));
    let mut q = osid_rbd::neutral(sim.model());
    let n = Vector3::new(theta.sin(), 0.0, theta.cos());
    let c = n * 0.1;
    q[0] = c.x;
    q[1] = c.y;
    q[2] = c.z;
    let qu = quat([0.0, 1.0, 0.0], theta);
    q[3..7].copy_from_slice(&qu);
    sim.set_state(&q, &[0.0; 6]).unwrap();
    let steps = (t / 1e-3).round() as usize;
    for _ in 0..steps {
        sim.step(&[]).unwrap();
    }
    let d = Vector3::new(sim.q()[0], sim.q()[1], sim.q()[2]) - c;
    let down = Vector3::new(theta.cos(), 0.0, -theta.sin());
    // Base-frame linear velocity: x axis of the box is along the slope.
    (d.dot(&down), sim.v()[0])
}

#[test]
fn box_on_incline_sticks_below_atan_mu_and_slides_above() {
    let mu: f64 = 0.5;
    let crit = mu.atan();
    for deg in [10.0f64, 20.0, 25.0] {
        let th = deg.to_radians();
        assert!(th < crit);
        let (d, _) = run_incline(th, mu, 2.0);
        println!("incline {deg}° (< atan μ = {:.2}°): slid {d:.3e} m in 2 s", crit.to_degrees());
        assert!(d.abs() < 1e-6, "slid {d}");
    }
    for deg in [28.0f64, 35.0, 45.0] {
        let th = deg.to_radians();
        let t = 1.0;
        let (d, vel) = run_incline(th, mu, t);
        let a_expected = G * (th.sin() - mu * th.cos());
        // d = ½ a t² (starts at rest); check the acceleration from the final velocity too.
        let a_d = 2.0 * d / (t * t);
        let a_v = vel / t;
        println!("incline {deg}°: a from distance {a_d:.5}, from velocity {a_v:.5}, expected {a_expected:.5}");
        assert!((a_v - a_expected).abs() / a_expected < 0.02);
        assert!((a_d - a_expected).abs() / a_expected < 0.02);
    }
}

/// Drops the box from `z0` with orientation `qu`; returns (first-contact step, whether the box
/// ever lost all loaded contacts after the first one, max height gain after the first contact,
/// the time series of the CoM height).
fn drop_box(z0: f64, qu: [f64; 4], w0: [f64; 3]) -> (Simulator, usize, bool, f64, f64) {
    let mut sim = sim_with(&Scene::flat(0.8));
    let mut q = osid_rbd::neutral(sim.model());
    q[2] = z0;
    q[3..7].copy_from_slice(&qu);
    let mut v = [0.0; 6];
    v[3..6].copy_from_slice(&w0);
    sim.set_state(&q, &v).unwrap();
    let mut first = None;
    let mut lost = false;
    let mut z_first = 0.0;
    let mut max_rise: f64 = 0.0;
    let mut max_vz_after: f64 = 0.0;
    for k in 0..3000 {
        sim.step(&[]).unwrap();
        let loaded = sim.contacts().iter().any(|c| c.normal_force() > 0.0);
        let r = osid_rbd::spatial::quat_to_matrix(sim.q()[3], sim.q()[4], sim.q()[5], sim.q()[6]);
        let vz = (r * Vector3::new(sim.v()[0], sim.v()[1], sim.v()[2])).z;
        match first {
            None if loaded => {
                first = Some(k);
                z_first = sim.q()[2];
            }
            Some(_) => {
                lost |= !loaded;
                max_rise = max_rise.max(sim.q()[2] - z_first);
                max_vz_after = max_vz_after.max(vz);
            }
            _ => {}
        }
    }
    let _ = max_vz_after;
    (sim, first.unwrap_or(usize::MAX), lost, max_rise, max_vz_after)
}

#[test]
fn dropped_box_comes_to_rest_without_bouncing() {
    // Flat drop from 0.3 m onto its face: restitution 0, so it stops dead at z = 0.1.
    let (sim, first, lost, rise, vz) = drop_box(0.4, [0.0, 0.0, 0.0, 1.0], [0.0; 3]);
    let speed: f64 = sim.v().iter().map(|x| x * x).sum::<f64>().sqrt();
    println!("flat drop: first contact step {first}, lost contact afterwards {lost}, max rise {rise:.3e} m, max upward v_z {vz:.3e}, final |v| {speed:.2e}, z − 0.1 = {:.3e}", sim.q()[2] - 0.1);
    assert!(first < 3000 && !lost && rise <= 1e-9 && vz <= 1e-9);
    assert!(speed < 1e-9 && (sim.q()[2] - 0.1).abs() < 1e-6);
    // Tilted, spinning drop: lands on a corner, tips onto a face; never leaves the ground again.
    let (sim, first, lost, rise, vz) = drop_box(0.4, quat([0.6, 0.8, 0.0], 0.3), [0.5, 0.0, 0.0]);
    let speed: f64 = sim.v().iter().map(|x| x * x).sum::<f64>().sqrt();
    println!("tilted drop: first contact step {first}, lost contact afterwards {lost}, max rise {rise:.3e} m, max upward v_z {vz:.3e}, final |v| {speed:.2e}, z − 0.1 = {:.3e}", sim.q()[2] - 0.1);
    assert!(first < 3000 && !lost, "bounced off the ground");
    assert!(speed < 1e-8 && (sim.q()[2] - 0.1).abs() < 1e-6);
}

#[test]
fn wrong_torque_size_is_an_error() {
    let mut sim = sim_with(&Scene::flat(0.8));
    match sim.step(&[1.0]) {
        Err(SimError::WrongLength { expected: 0, got: 1, .. }) => {}
        other => panic!("{other:?}"),
    }
}
