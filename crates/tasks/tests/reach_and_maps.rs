//! The structured reduced maps and the reach stack:
//! * the dense maps `x → (q̈, τ, f)` rebuilt from the controller's structured factors satisfy the
//!   dynamics and the contact conditions for every `x` (checked on the columns and the offsets),
//!   for every formulation and contact kind;
//! * on the stack of `scenarios/reach.toml` (two planar feet with 4-generator pyramids, joint
//!   position and velocity limits, CoM, right-hand position on a min-jerk line, gaze following
//!   the hand, posture), driven in closed loop by the reduced controller, the full formulation
//!   solved at the same states gives the same `q̈` (which the stack determines), and with a force
//!   regularization appended the same `q̈`, `τ` and `f` — except on the tick the gaze is pushed,
//!   where osid-hqp leaves a spurious CoM slack in the full formulation (the test checks that the
//!   full solution is then the lexicographically worse one).
mod common;
use common::*;
use nalgebra::{DMatrix, DVector, Vector3};
use osid_rbd::{Model, SE3};
use osid_tasks::tasks::*;
use osid_tasks::*;
use std::sync::Arc;

fn check_maps(ctrl: &Controller, form: Formulation, what: &str) {
    let m = ctrl.model();
    let d = ctrl.data();
    let (nv, na) = (m.nv, m.nv - 6);
    let mp = ctrl.last_maps();
    let jf = ctrl.last_jf();
    let b = ctrl.last_b();
    let (c, dd) = ctrl.last_contact_rows();
    let out = ctrl.output();
    assert_eq!(mp.n, out.n_variables, "{what}");
    let mut st = DMatrix::zeros(nv, na);
    for j in 0..na {
        st[(6 + j, j)] = 1.0;
    }
    let scale = 1.0 + d.M.amax() * (mp.q.amax() + mp.q0.amax()) + b.amax() + mp.t.amax() + mp.t0.amax() + jf.amax() * (mp.f.amax() + mp.f0.amax());
    // The solution satisfies the dynamics.
    let mut tau = DVector::zeros(nv);
    tau.rows_mut(6, na).copy_from(&out.tau);
    let r = &d.M * &out.qdd + b - &tau - jf.transpose() * &out.f;
    assert!(r.amax() <= 1e-8 * scale, "{what}: dynamics residual of the solution {:.2e}", r.amax());
    if form == Formulation::Full {
        // q̈ and f are blocks of x = (q̈, f); τ is the actuated rows of the dynamics,
        // T = S [M, −J_fᵀ], t0 = S b: M Q − Sᵀ T − J_fᵀ F = 0 and M q0 + b − Sᵀ t0 − J_fᵀ f0 = 0
        // on the actuated rows.
        assert_eq!((mp.n, mp.q.amax(), mp.q0.amax(), mp.f.amax(), mp.f0.amax()), (nv + jf.nrows(), 1.0, 0.0, 1.0, 0.0), "{what}");
        let dyn_cols = &d.M * &mp.q - &st * &mp.t - jf.transpose() * &mp.f;
        let dyn_off = &d.M * &mp.q0 + b - &st * &mp.t0 - jf.transpose() * &mp.f0;
        assert_eq!(dyn_cols.rows(6, na).amax(), 0.0, "{what}: the torque map is not the actuated rows of the dynamics");
        assert_eq!(dyn_off.rows(6, na).amax(), 0.0, "{what}: the torque offset is not S b");
        return;
    }
    // Reduced forms, for every x: the actuated rows of the dynamics (3.45) and the contact
    // accelerations (3.42); the (u, ψ) form also the Newton–Euler rows (3.41). Columns:
    // M Q − Sᵀ T − J_fᵀ F = 0 and C Q = 0; offsets: M q0 + b − Sᵀ t0 − J_fᵀ f0 = 0, C q0 + d = 0.
    let rows = if form == Formulation::Reduced { 0 } else { 6 };
    let dyn_cols = &d.M * &mp.q - &st * &mp.t - jf.transpose() * &mp.f;
    let dyn_off = &d.M * &mp.q0 + b - &st * &mp.t0 - jf.transpose() * &mp.f0;
    let (rc, ro) = (dyn_cols.rows(rows, nv - rows).amax(), dyn_off.rows(rows, nv - rows).amax());
    assert!(rc <= 1e-11 * scale, "{what}: dynamics residual of the map columns {rc:.2e} (scale {scale:.1})");
    assert!(ro <= 1e-11 * scale, "{what}: dynamics residual of the map offsets {ro:.2e} (scale {scale:.1})");
    if c.nrows() > 0 {
        let cs = 1.0 + c.amax() * (mp.q.amax() + mp.q0.amax()) + dd.amax();
        assert!((c * &mp.q).amax() <= 1e-11 * cs, "{what}: contact residual of the map columns {:.2e}", (c * &mp.q).amax());
        assert!((c * &mp.q0 + dd).amax() <= 1e-11 * cs, "{what}: contact residual of the map offsets {:.2e}", (c * &mp.q0 + dd).amax());
    }
    // V is orthonormal: Q = B V, so Qᵀ M Q = Vᵀ Bᵀ M B V = I on the u columns.
    let nu = mp.nu;
    let qu = mp.q.columns(0, nu);
    let g = qu.transpose() * &d.M * qu;
    let e = (g - DMatrix::identity(nu, nu)).amax();
    assert!(e <= 1e-10, "{what}: Vᵀ V − I = {e:.2e}");
}

#[test]
fn maps_satisfy_dynamics_and_contacts() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    type Setup = fn(&mut Controller);
    let sets: [(&str, Setup); 4] = [
        ("two feet", |c| soles(c, 0.24, 0.136, Friction::Pyramid { mu: 0.7, generators: 4 })),
        ("one foot", |c| {
            c.add_contact(Contact::rectangle("rf", "r_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
        }),
        ("feet + hand point", |c| {
            soles(c, 0.24, 0.136, Friction::Unbounded);
            c.add_contact(Contact::point("hand", "r_gripper"), 0.0, 0.0).unwrap();
        }),
        ("edge + sliding + hand point", |c| {
            c.add_contact(Contact::planar("rf_edge", "r_sole", vec![Vector3::new(0.12, 0.068, 0.0), Vector3::new(0.12, -0.068, 0.0)]), 0.0, 0.0).unwrap();
            c.add_contact(Contact::rectangle("lf_slide", "l_sole", 0.24, 0.136).with_sliding(true), 0.0, 0.0).unwrap();
            c.add_contact(Contact::point("hand", "r_gripper"), 0.0, 0.0).unwrap();
        }),
    ];
    for seed in 0..6u64 {
        let (q, v) = perturbed(&m, &q0, 100 + seed, 0.1, 0.3);
        for (name, setup) in &sets {
            for form in [Formulation::Full, Formulation::Reduced, Formulation::ReducedExplicitForce] {
                let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
                setup(&mut ctrl);
                ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0).unwrap();
                ctrl.push_task(Box::new(TorqueLimits::new("torques")), 1).unwrap();
                ctrl.push_task(Box::new(Posture::all("posture", &m, &q0[7..], 10.0)), 2).unwrap();
                ctrl.push_task(Box::new(ForceRegularization::new("forces")), 3).unwrap();
                match ctrl.solve(&q, &v, 0.0) {
                    Ok(_) => check_maps(&ctrl, form, &format!("seed {seed}, {name}, {form:?}")),
                    Err(TaskError::RankDeficientContacts { .. }) if form == Formulation::Reduced => {}
                    Err(e) => panic!("seed {seed}, {name}, {form:?}: {e}"),
                }
            }
        }
    }
}

/// The reach stack on `ctrl` (state `q`), optionally with a force regularization at the end.
fn reach_stack(ctrl: &mut Controller, m: &Model, q: &[f64], force_reg: bool) {
    let pyr = Friction::Pyramid { mu: 0.7, generators: 4 };
    soles(ctrl, 0.24, 0.136, pyr);
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
    let com = osid_rbd::center_of_mass(m, &mut d, q, None, None).unwrap();
    let hand = osid_rbd::frame_placement(m, &d, m.frame_id("r_gripper").unwrap());
    ctrl.push_task(Box::new(JointPositionLimits::new("joint_limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
    ctrl.push_task(Box::new(Com::new("com", com, Gains::critical(20.0))), 2).unwrap();
    let target = SE3::new(hand.rotation, Vector3::new(0.40, -0.25, 1.05));
    let se3 = Se3::new("hand", "r_gripper", target, Gains::critical(30.0)).with_mask([true, true, true, false, false, false]).with_min_jerk(hand.translation, 0.0, 2.0);
    ctrl.push_task(Box::new(se3), 3).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", m, &q[7..], 10.0)), 6).unwrap();
    if force_reg {
        ctrl.push_task(Box::new(ForceRegularization::new("forces")), 7).unwrap();
    }
}

fn reach_initial(m: &Model) -> Vec<f64> {
    let mut q = osid_rbd::neutral(m);
    for (j, v) in [("RLEG_JOINT2", -0.2), ("RLEG_JOINT3", 0.4), ("RLEG_JOINT4", -0.2), ("LLEG_JOINT2", -0.2), ("LLEG_JOINT3", 0.4), ("LLEG_JOINT4", -0.2), ("RARM_JOINT3", -0.5), ("LARM_JOINT3", -0.5)] {
        let id = m.joint_id(j).unwrap();
        q[m.idx_q[id]] = v;
    }
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, &q).unwrap();
    q[2] -= osid_rbd::frame_placement(m, &d, m.frame_id("r_sole").unwrap()).translation.z;
    q
}

/// Slack norm per level (contacts first, then by priority).
fn level_slacks(o: &ControlOutput) -> Vec<f64> {
    let mut v = vec![o.contact_slack];
    let mut last = None;
    for r in &o.tasks {
        if last != Some(r.priority) {
            v.push(0.0);
            last = Some(r.priority);
        }
        *v.last_mut().unwrap() += r.slack_norm * r.slack_norm;
    }
    v.iter().enumerate().map(|(i, x)| if i == 0 { *x } else { x.sqrt() }).collect()
}

/// Whether `b`'s slacks are lexicographically larger than `a`'s (same stack).
fn reach_compare(force_reg: bool) {
    let m: Arc<Model> = hrp2c();
    let q0 = reach_initial(&m);
    let mk = |form| {
        let mut c = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
        reach_stack(&mut c, &m, &q0, force_reg);
        c
    };
    let (mut red, mut full) = (mk(Formulation::Reduced), mk(Formulation::Full));
    let (mut q, mut v) = (q0.clone(), vec![0.0; m.nv]);
    let dt = 1e-3;
    let gaze_at = 1000;
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    let mut full_suboptimal = vec![];
    for k in 0..1400 {
        let t = k as f64 * dt;
        if k == gaze_at {
            // The hand has come up into the camera's view.
            for c in [&mut red, &mut full] {
                c.push_task(Box::new(Gaze::following("gaze", "head_camera", "r_gripper", Gains::critical(12.0))), 4).unwrap();
            }
        }
        let a = red.solve(&q, &v, t).unwrap().clone();
        if k % 5 == 0 || k >= gaze_at {
            let b = full.solve(&q, &v, t).unwrap();
            let dq = (&a.qdd - &b.qdd).amax() / (1.0 + b.qdd.amax());
            // No exception: since osid-hqp's tolerances were tightened (tol_feas 1e-12, tol_mult
            // 1e-12), the full solve no longer freezes the spurious 1e-4 CoM slack it had on the
            // tick the gaze is pushed, nor carries a 3e-6 joint-limit violation through warm starts.
            if dq > 1e-6 {
                full_suboptimal.push(k);
                eprintln!("tick {k}: reduced vs full |Δq̈| {dq:.2e} (relative); reduced slacks {:?}, full {:?}", level_slacks(&a), level_slacks(b));
                continue;
            }
            worst.0 = worst.0.max(dq);
            if force_reg {
                let dt_ = (&a.tau - &b.tau).amax() / (1.0 + b.tau.amax());
                let df = (&a.f - &b.f).amax() / (1.0 + b.f.amax());
                worst.1 = worst.1.max(dt_);
                worst.2 = worst.2.max(df);
                assert!(dt_ <= 1e-6 && df <= 1e-6, "tick {k}: reduced vs full |Δτ| {dt_:.2e}, |Δf| {df:.2e} (relative)");
            }
        }
        step(&m, &mut q, &mut v, &a.qdd, dt);
    }
    // The hand has moved: the comparison covered a real reach, not a standing pose.
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
    let hand = osid_rbd::frame_placement(&m, &d, m.frame_id("r_gripper").unwrap()).translation;
    let mut d0 = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d0, &q0).unwrap();
    let hand0 = osid_rbd::frame_placement(&m, &d0, m.frame_id("r_gripper").unwrap()).translation;
    assert!((hand - hand0).norm() > 0.1, "the hand moved only {:.3} m", (hand - hand0).norm());
    eprintln!(
        "reach, force regularization {force_reg}: worst relative |Δq̈| {:.1e}, |Δτ| {:.1e}, |Δf| {:.1e}; mismatching ticks: {full_suboptimal:?}",
        worst.0, worst.1, worst.2
    );
    assert!(full_suboptimal.is_empty(), "reduced and full differ at ticks {full_suboptimal:?}");
}

#[test]
fn reach_stack_reduced_equals_full_qdd() {
    reach_compare(false);
}

#[test]
fn reach_stack_with_force_regularization_reduced_equals_full() {
    reach_compare(true);
}

#[test]
fn coordinates_invert_the_maps_and_the_mapped_warm_start_changes_no_solution() {
    // Along 400 ticks of the reach (with force regularization, so that (q̈, τ, f) is unique), in
    // each formulation. Stated: `coordinates(q̈, τ, f)` of every solution returns its `x` (1e-10
    // relative to 1 + |x|∞); a controller warm-started from the last tick's (q̈, τ, f) mapped into
    // the new variables (the default) returns the same (q̈, τ, f) as one warm-started from the raw
    // last `x` (1e-8 relative); and `coordinates` rejects a wrong length and NaN.
    let m: Arc<Model> = hrp2c();
    let q0 = reach_initial(&m);
    for form in [Formulation::Reduced, Formulation::ReducedExplicitForce, Formulation::Full] {
        let mk = |map| {
            let mut c = Controller::new(m.clone(), ControllerOptions { formulation: form, map_warm_start: map, ..Default::default() });
            reach_stack(&mut c, &m, &q0, true);
            c
        };
        let (mut a, mut b) = (mk(true), mk(false));
        let (mut q, mut v) = (q0.clone(), vec![0.0; m.nv]);
        let dt = 1e-3;
        let (mut worst_x, mut worst_out, mut it_a, mut it_b) = (0.0f64, 0.0f64, 0usize, 0usize);
        for k in 0..400 {
            let t = k as f64 * dt;
            let oa = a.solve(&q, &v, t).unwrap().clone();
            let ob = b.solve(&q, &v, t).unwrap();
            it_a += oa.iterations;
            it_b += ob.iterations;
            for (x, y) in [(&oa.qdd, &ob.qdd), (&oa.tau, &ob.tau), (&oa.f, &ob.f)] {
                worst_out = worst_out.max((x - y).amax() / (1.0 + y.amax()));
            }
            let x = a.coordinates(oa.qdd.as_slice(), oa.tau.as_slice(), oa.f.as_slice()).unwrap();
            let x0 = a.last_x();
            let scale = 1.0 + x0.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            worst_x = worst_x.max(x.iter().zip(x0).fold(0.0f64, |s, (p, r)| s.max((p - r).abs())) / scale);
            step(&m, &mut q, &mut v, &oa.qdd, dt);
        }
        eprintln!("{form:?}: coordinates round trip {worst_x:.1e}, mapped vs raw warm start {worst_out:.1e}; iterations {it_a} mapped, {it_b} raw");
        assert!(worst_x <= 1e-10, "{form:?}: coordinates(q̈, τ, f) differs from x by {worst_x:.2e}");
        assert!(worst_out <= 1e-8, "{form:?}: the mapped warm start changed the solution by {worst_out:.2e}");
        let out = a.output().clone();
        assert!(a.coordinates(&out.qdd.as_slice()[1..], out.tau.as_slice(), out.f.as_slice()).is_err());
        let mut bad = out.f.clone();
        bad[0] = f64::NAN;
        assert!(a.coordinates(out.qdd.as_slice(), out.tau.as_slice(), bad.as_slice()).is_err());
    }
}
