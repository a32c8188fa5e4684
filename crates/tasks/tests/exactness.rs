//! Exactness of every solve (dynamics residual ≤ 1e-8·scale, contact accelerations ≤ 1e-8,
//! normal forces ≥ −1e-9) and reduced = full (q̈, τ, f to 1e-6 relative to 1 + their largest
//! entry) on random states and stacks.
mod common;
use common::*;
use nalgebra::Vector3;
use osid_rbd::{Model, SE3};
use osid_tasks::tasks::*;
use osid_tasks::*;
use std::sync::Arc;

/// A stack that determines the solution uniquely (so that the formulations must agree):
/// CoM, a hand SE3 task, a full posture and a force regularization.
fn stack(ctrl: &mut Controller, m: &Model, q: &[f64], hand: &str) {
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
    let com = osid_rbd::center_of_mass(m, &mut d, q, None, None).unwrap();
    let h = osid_rbd::frame_placement(m, &d, m.frame_id(hand).unwrap());
    let target = SE3::new(h.rotation, h.translation + Vector3::new(0.05, -0.03, 0.04));
    ctrl.push_task(Box::new(JointPositionLimits::new("joint_limits")), 0).unwrap();
    ctrl.push_task(Box::new(Com::new("com", com + Vector3::new(0.01, 0.0, -0.01), Gains::critical(50.0))), 1).unwrap();
    ctrl.push_task(Box::new(Se3::new("hand", hand, target, Gains::critical(30.0))), 2).unwrap();
    let q0: Vec<f64> = q[7..].to_vec();
    ctrl.push_task(Box::new(Posture::all("posture", m, &q0, 10.0)), 3).unwrap();
    ctrl.push_task(Box::new(ForceRegularization::new("forces")), 4).unwrap();
}

#[derive(Clone, Copy, Debug)]
enum Set {
    TwoFeet,
    TwoFeetFriction,
    OneFoot,
    FeetAndHandPoint,
    FeetEdgeAndSliding,
}

fn contacts(ctrl: &mut Controller, set: Set, names: (&str, &str, &str), size: (f64, f64)) {
    let (rf, lf, hand) = names;
    let rect = |n: &str, f: &str| Contact::rectangle(n, f, size.0, size.1);
    let pyr = Friction::Pyramid { mu: 0.7, generators: 6 };
    match set {
        Set::TwoFeet => {
            ctrl.add_contact(rect("rf", rf), 0.0, 0.0).unwrap();
            ctrl.add_contact(rect("lf", lf), 0.0, 0.0).unwrap();
        }
        Set::TwoFeetFriction => {
            ctrl.add_contact(rect("rf", rf).with_friction(pyr), 0.0, 0.0).unwrap();
            ctrl.add_contact(rect("lf", lf).with_friction(Friction::Pyramid { mu: 0.5, generators: 4 }), 0.0, 0.0).unwrap();
        }
        Set::OneFoot => {
            ctrl.add_contact(rect("rf", rf).with_friction(pyr), 0.0, 0.0).unwrap();
        }
        Set::FeetAndHandPoint => {
            ctrl.add_contact(rect("rf", rf), 0.0, 0.0).unwrap();
            ctrl.add_contact(rect("lf", lf), 0.0, 0.0).unwrap();
            ctrl.add_contact(Contact::point("hand", hand).with_friction(Friction::Pyramid { mu: 1.0, generators: 8 }), 0.0, 0.0).unwrap();
        }
        Set::FeetEdgeAndSliding => {
            // Right foot on its front edge (2 points), left foot sliding, plus a hand point.
            let a = size.0 / 2.0;
            let b = size.1 / 2.0;
            ctrl.add_contact(Contact::planar("rf_edge", rf, vec![Vector3::new(a, b, 0.0), Vector3::new(a, -b, 0.0)]), 0.0, 0.0).unwrap();
            ctrl.add_contact(rect("lf_slide", lf).with_sliding(true), 0.0, 0.0).unwrap();
            ctrl.add_contact(Contact::point("hand", hand), 0.0, 0.0).unwrap();
            ctrl.add_contact(rect("lf_extra", hand), 0.0, 0.0).unwrap();
        }
    }
}

fn check_robot(m: Arc<Model>, q0: Vec<f64>, names: (&str, &str, &str), size: (f64, f64), n_states: u64, compare: bool) {
    let sets = [Set::TwoFeet, Set::TwoFeetFriction, Set::OneFoot, Set::FeetAndHandPoint, Set::FeetEdgeAndSliding];
    let mut compared = 0;
    // Every failure is collected (and printed) before the test fails, so that one run gives the
    // whole picture.
    let mut failures: Vec<String> = vec![];
    for seed in 0..n_states {
        let set = sets[(seed as usize) % sets.len()];
        let (q, v) = perturbed(&m, &q0, seed, 0.1, 0.3);
        let mut outs = vec![];
        for form in [Formulation::Full, Formulation::Reduced, Formulation::ReducedExplicitForce] {
            let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
            contacts(&mut ctrl, set, names, size);
            stack(&mut ctrl, &m, &q, names.2);
            let out = match ctrl.solve(&q, &v, 0.0) {
                Ok(o) => o.clone(),
                Err(TaskError::RankDeficientContacts { .. }) => continue,
                Err(e) => {
                    failures.push(format!("seed {seed} {set:?} {form:?}: {e}"));
                    continue;
                }
            };
            let r = residuals(&ctrl);
            // Tolerances: dynamics ≤ 1e-8 · scale (scale = 1 + largest term, N or N·m),
            // contact accelerations ≤ 1e-8 m/s², normal forces ≥ −1e-9 N.
            let tag = format!("seed {seed} {set:?} {form:?} (max |q̈| {:.1e})", out.qdd.amax());
            if r.dynamics > 1e-8 * r.dynamics_scale {
                failures.push(format!("{tag}: dynamics residual {:.3e} (scale {:.1})", r.dynamics, r.dynamics_scale));
            }
            if r.contact_acc > 1e-8 {
                failures.push(format!("{tag}: contact acceleration {:.3e}", r.contact_acc));
            }
            if r.min_normal < -1e-9 {
                failures.push(format!("{tag}: normal force {:.3e}", r.min_normal));
            }
            outs.push((form, out));
        }
        if !compare {
            compared += 1;
            continue;
        }
        if outs.is_empty() || outs[0].0 != Formulation::Full {
            continue;
        }
        let full = &outs[0].1;
        for (form, o) in &outs[1..] {
            let dq = (&o.qdd - &full.qdd).amax();
            let dt = (&o.tau - &full.tau).amax();
            let df = (&o.f - &full.f).amax();
            // 1e-6 relative to (1 + the largest entry): q̈ in rad/s² (up to ~20 here), τ in N·m, f in N.
            if !(dq <= 1e-6 * (1.0 + full.qdd.amax()) && dt <= 1e-6 * (1.0 + full.tau.amax()) && df <= 1e-6 * (1.0 + full.f.amax())) {
                failures.push(format!("seed {seed} {set:?}: {form:?} vs full (max |q̈| {:.1e}): |Δq̈| {dq:.2e}, |Δτ| {dt:.2e}, |Δf| {df:.2e}", full.qdd.amax()));
            }
            compared += 1;
        }
    }
    for f in &failures {
        eprintln!("{f}");
    }
    assert!(failures.is_empty(), "{} failures (listed above), first: {}", failures.len(), failures[0]);
    assert!(compared as u64 >= n_states, "only {compared} comparisons");
}

#[test]
fn hrp2c_exact() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    check_robot(m, q0, ("r_sole", "l_sole", "r_gripper"), (0.24, 0.136), 120, false);
}

#[test]
fn talos_exact() {
    let m = talos().expect("example-robot-data (TALOS) not found: run ./scripts/test, which installs it into .venv");
    let q0 = talos_standing(&m);
    check_robot(m, q0, ("right_sole_link", "left_sole_link", "gripper_right_base_link"), (0.2, 0.12), 100, false);
}

#[test]
fn hrp2c_reduced_equals_full() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    check_robot(m, q0, ("r_sole", "l_sole", "r_gripper"), (0.24, 0.136), 120, true);
}

#[test]
fn talos_reduced_equals_full() {
    let m = talos().expect("example-robot-data (TALOS) not found: run ./scripts/test, which installs it into .venv");
    let q0 = talos_standing(&m);
    check_robot(m, q0, ("right_sole_link", "left_sole_link", "gripper_right_base_link"), (0.2, 0.12), 100, true);
}
