//! Pushes (external forces, thesis §4.5's perturbations): a free-floating hrp2c (no gravity, no
//! contact, zero torques) pushed with an impulse `I` on a body gains linear momentum `I`, and
//! angular momentum about the world origin `∫ p × F dt` (trapezoidal rule over the steps' point
//! positions), in the native engine and rapier.
//!
//! Tolerances: RKMK4 (which re-evaluates `J_pᵀ F` at each stage) 1e-8 N·s on a 16.6 N·s
//! impulse through the base origin (measured 5.9e-9; 1e-6 off it, measured 7e-8) and 1e-4
//! relative on the angular change (measured 3e-6, the trapezoidal rule's error); semi-implicit Euler (first
//! order: the momentum of a limp robot whose base turns is not conserved exactly by the step,
//! see free_flight.rs) 1 % linear (measured 0.6 %) and 5 % angular; rapier 0.3 % linear
//! (measured 0.13 %), its angular change is printed, not checked (rapier's multibody
//! integration of the limp robot drifts: 17 % off).
mod common;
use common::*;
use nalgebra::Vector3;
use osid_rbd::Model;
use osid_sim::*;

/// Spatial momentum about the world origin, world axes, of `(q, v)`: `Σ_i ⁰X_i* I_i v_i`.
fn momentum(model: &Model, q: &[f64], v: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    let mut data = model.create_data();
    osid_rbd::forward_kinematics_v(model, &mut data, q, v).unwrap();
    let mut h = osid_rbd::Force::zero();
    for i in 1..model.njoints {
        h += data.oMi[i].act_force(&model.inertias[i].mul_motion(&data.v[i]));
    }
    (h.linear, h.angular)
}

/// World position of a point fixed in `joint`'s frame at `q`.
fn world_point(model: &Model, q: &[f64], joint: usize, p: &Vector3<f64>) -> Vector3<f64> {
    let mut data = model.create_data();
    osid_rbd::forward_kinematics(model, &mut data, q).unwrap();
    data.oMi[joint].act_point(p)
}

const IMPULSE: [f64; 3] = [15.0, -4.0, 6.0];
/// |IMPULSE| (N·s).
const IMPULSE_NORM: f64 = 16.64;
const DURATION: f64 = 0.1;
const DT: f64 = 1e-3;
const BODY: &str = "BODY";

fn push_of(model: &Model, point: Vector3<f64>) -> ExternalForce {
    let joint = model.frames[model.frame_id(BODY).unwrap()].parent_joint;
    ExternalForce { joint, point, force: Vector3::from(IMPULSE) / DURATION }
}

/// Steps `step` for the push's duration with the force held, then 0.1 s without; returns the
/// momentum change and the expected angular change `Σ h p_k × F`.
fn pushed(model: &Model, q0: &[f64], f: ExternalForce, mut step: impl FnMut(Option<&ExternalForce>) -> (Vec<f64>, Vec<f64>)) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (l0, a0) = momentum(model, q0, &vec![0.0; model.nv]);
    let mut q = q0.to_vec();
    let mut expected_ang = Vector3::zeros();
    let n = (DURATION / DT).round() as usize;
    for _ in 0..n {
        let p0 = world_point(model, &q, f.joint, &f.point);
        q = step(Some(&f)).0;
        let p1 = world_point(model, &q, f.joint, &f.point);
        expected_ang += DT * (0.5 * (p0 + p1)).cross(&f.force);
    }
    let mut state = (q, vec![]);
    for _ in 0..n {
        state = step(None);
    }
    let (l1, a1) = momentum(model, &state.0, &state.1);
    (l1 - l0, a1 - a0, expected_ang)
}

fn free_model() -> (Model, Vec<f64>) {
    let model = hrp2c(true);
    let mut q = hrp2c_standing_q(&model);
    for i in 7..model.nq {
        q[i] = 0.2 * (((i * 7) % 5) as f64 - 2.0) / 2.0;
    }
    (model, q)
}

fn native(integrator: Integrator, point: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (model, q0) = free_model();
    let opts = SimOptions { gravity: Some([0.0; 3]), integrator, dt: DT, ..Default::default() };
    let mut sim = Simulator::new(model.clone(), &Scene::empty(), opts).unwrap();
    sim.set_state(&q0, &vec![0.0; model.nv]).unwrap();
    let tau = vec![0.0; sim.n_actuated()];
    let f = push_of(&model, point);
    pushed(&model, &q0, f, |f| {
        match f {
            Some(f) => sim.set_external_forces(std::slice::from_ref(f)).unwrap(),
            None => sim.clear_external_forces(),
        }
        sim.step(&tau).unwrap();
        (sim.q().to_vec(), sim.v().to_vec())
    })
}

#[test]
fn native_push_changes_linear_momentum_by_the_impulse() {
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4WhenContactFree] {
        let (dl, _, _) = native(integrator, Vector3::zeros());
        let err = (dl - Vector3::from(IMPULSE)).norm();
        println!("native {integrator:?} {BODY}: Δp = {dl:?}, |Δp − I| = {err:.2e} N·s");
        let tol = if integrator == Integrator::Rk4WhenContactFree { 1e-8 } else { 1e-2 * IMPULSE_NORM };
        assert!(err < tol, "{integrator:?}: Δp = {dl:?}, expected {IMPULSE:?}");
    }
}

#[test]
fn native_push_off_the_com_changes_angular_momentum_by_r_cross_impulse() {
    let point = Vector3::new(0.05, -0.08, -0.2);
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4WhenContactFree] {
        let (dl, da, expected) = native(integrator, point);
        let err = (da - expected).norm();
        println!("native {integrator:?}, off-CoM push: ΔL = {da:?}, Σ h p × F = {expected:?}, error {err:.2e} N·m·s");
        let rk4 = integrator == Integrator::Rk4WhenContactFree;
        assert!(!rk4 || (dl - Vector3::from(IMPULSE)).norm() < 1e-6, "{dl:?}");
        assert!(expected.norm() > 1.0, "the push must turn the robot: {expected:?}");
        assert!(err < if rk4 { 1e-4 } else { 5e-2 } * expected.norm(), "{integrator:?}: ΔL = {da:?}, expected {expected:?}");
    }
}

#[test]
fn rapier_push_changes_linear_momentum_by_the_impulse() {
    let (model, q0) = free_model();
    let opts = RapierOptions { gravity: Some([0.0; 3]), dt: DT, ..Default::default() };
    let mut sim = RapierSim::new(model.clone(), &Scene::empty(), opts).unwrap();
    sim.set_state(&q0, &vec![0.0; model.nv]).unwrap();
    let tau = vec![0.0; sim.n_actuated()];
    let f = push_of(&model, Vector3::new(0.05, -0.08, -0.2));
    let (dl, da, expected) = pushed(&model, &q0, f, |f| {
        match f {
            Some(f) => sim.set_external_forces(std::slice::from_ref(f)).unwrap(),
            None => sim.clear_external_forces(),
        }
        sim.step(&tau).unwrap();
        (sim.q().to_vec(), sim.v().to_vec())
    });
    let err = (dl - Vector3::from(IMPULSE)).norm();
    let err_a = (da - expected).norm();
    println!("rapier: Δp = {dl:?}, |Δp − I| = {err:.2e} N·s; ΔL = {da:?} vs {expected:?} ({err_a:.2e})");
    assert!(err < 3e-3 * IMPULSE_NORM, "Δp = {dl:?}, expected {IMPULSE:?}");
}

#[test]
fn bad_external_forces_are_typed_errors() {
    let (model, q0) = free_model();
    let mut sim = Simulator::new(model.clone(), &Scene::empty(), SimOptions::default()).unwrap();
    sim.set_state(&q0, &vec![0.0; model.nv]).unwrap();
    let good = push_of(&model, Vector3::zeros());
    for bad in [
        ExternalForce { joint: 0, ..good },
        ExternalForce { joint: model.njoints, ..good },
        ExternalForce { force: Vector3::new(f64::NAN, 0.0, 0.0), ..good },
        ExternalForce { point: Vector3::new(0.0, f64::INFINITY, 0.0), ..good },
    ] {
        assert!(matches!(sim.set_external_forces(&[bad]), Err(SimError::InvalidOption(_))), "{bad:?}");
    }
    assert!(sim.external_forces().is_empty());
}
