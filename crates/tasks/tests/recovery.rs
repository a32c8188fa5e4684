//! States a controller must recover from without an error, an infeasible row or a NaN: a joint
//! already beyond its position limit (a torque-tracking error in a simulator or on the robot), and
//! a gaze target behind the camera. Closed loop by kinematic integration, as in closed_loop.rs.
mod common;
use common::*;
use nalgebra::{Vector2, Vector3};
use osid_rbd::Model;
use osid_tasks::tasks::*;
use osid_tasks::*;

fn infeasible_names(out: &ControlOutput) -> Vec<String> {
    match &out.status {
        Some(SolveStatus::Infeasible(l)) => l.iter().flat_map(|(_, n, _)| n.clone()).collect(),
        _ => vec![],
    }
}

/// (preview, margin): the task's defaults (10 T_s, none) and the armchair scenario's (0.2 s,
/// 0.01 rad), whose previewed and one-period bounds crossed in the simulator.
const CONFIGS: [(Option<f64>, f64); 2] = [(None, 0.0), (Some(0.2), 0.01)];
const TS: f64 = 1e-3;

fn limits(preview: Option<f64>, margin: f64) -> JointPositionLimits {
    let mut l = JointPositionLimits::new("limits");
    l.preview = preview;
    l.margin = margin;
    l
}

/// The elbow 5 mrad beyond its upper limit, moving outwards at 0.3 rad/s, and the chest pitch
/// 5 mrad below its lower limit, moving outwards at 0.3 rad/s.
fn beyond_state(m: &Model) -> (Vec<f64>, Vec<f64>, [(usize, usize, f64); 2]) {
    let mut q = hrp2c_standing(m);
    let mut v = vec![0.0; m.nv];
    let elbow = m.joint_id("RARM_JOINT3").unwrap();
    let chest = m.joint_id("CHEST_JOINT1").unwrap();
    let (qe, ve) = (m.idx_q[elbow], m.idx_v[elbow]);
    let (qc, vc) = (m.idx_q[chest], m.idx_v[chest]);
    q[qe] = m.upper_position_limit[qe] + 0.005;
    v[ve] = 0.3;
    q[qc] = m.lower_position_limit[qc] - 0.005;
    v[vc] = -0.3;
    (q, v, [(qe, ve, 1.0), (qc, vc, -1.0)])
}

#[test]
fn joint_beyond_its_limit_gets_feasible_bounded_rows() {
    let m = hrp2c();
    let (q, v, joints) = beyond_state(&m);
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
    let layout = ContactLayout::default();
    let ctx = TaskContext { model: &m, data: &d, q: &q, v: &v, t: 0.0, dt: TS, contacts: &layout, previous: &[] };
    for (preview, margin) in CONFIGS {
        let mut task = limits(preview, margin);
        task.check(&m).unwrap();
        let mut rows = TaskRows::default();
        task.compute(&ctx, &mut rows).unwrap();
        for i in 0..rows.rows() {
            assert!(rows.lo[i] <= rows.hi[i], "{preview:?}/{margin}: row {i}: lo {} > hi {}", rows.lo[i], rows.hi[i]);
            assert!(!rows.lo[i].is_nan() && !rows.hi[i].is_nan());
        }
        let dt = preview.unwrap_or(10.0 * TS);
        let k = 2.0 / (dt * dt);
        for (iq, iv, side) in joints {
            let r = (0..rows.rows()).find(|&i| rows.a[(i, iv)] == 1.0).unwrap();
            let (lo, hi) = (rows.lo[r], rows.hi[r]);
            // Not an equality: the other side keeps its (far) inside bound.
            assert!(hi - lo > 1.0, "{preview:?}/{margin}: joint {iq}: [{lo}, {hi}] is (almost) an equality");
            // The violated side (module doc): at least the preview return q + q̇Δt + ½q̈Δt² = limit
            // (∓ margin), and the one-period bound clipped to a_cap = q̇_max/Δt + outward q̇/T_s.
            let d0 = side * (q[iq] - if side > 0.0 { m.upper_position_limit[iq] - margin } else { m.lower_position_limit[iq] + margin });
            let a_ret = m.velocity_limit[iv] / dt;
            let ret = k * (-side * d0 - v[iv] * dt);
            let one_period = -side * d0 / (TS * TS) - v[iv] / TS;
            let a_cap = a_ret + (side * v[iv]).max(0.0) / TS;
            let capped = if side > 0.0 { one_period.max(-a_cap) } else { one_period.min(a_cap) };
            let violated = if side > 0.0 { hi } else { lo };
            let expect = if side > 0.0 { ret.min(capped) } else { ret.max(capped) };
            println!("{preview:?}/{margin}: joint {iq}: bounds [{lo:.3}, {hi:.3}] rad/s², violated side {violated:.3} (preview return {ret:.3}, capped one-period {capped:.3}; uncapped {one_period:.1})");
            assert!((violated - expect).abs() <= 1e-9 * (1.0 + expect.abs()), "{preview:?}/{margin}: joint {iq}: violated side {violated} ≠ {expect}");
            assert!(violated.abs() <= a_ret + v[iv].abs() / TS + 1e-9 || violated == ret);
            // It pushes back inside.
            assert!(side * violated < 0.0);
        }
    }
}

#[test]
fn joint_beyond_its_limit_returns_inside_without_an_infeasible_level() {
    // Both joints start 5 mrad beyond their URDF limits moving outwards, and a posture task keeps
    // pushing them 0.5 rad further out. Stated bounds: the joints go no further out than at the
    // start (the outward motion is stopped in one period); they are back inside the URDF limits
    // within 1.1 · √(2dΔt/q̇_max) + 3 T_s (the clipped return of the module doc, d the excess over
    // the URDF limit, Δt the preview) and never beyond them again (1e-9); with a margin m, the
    // critically damped preview then brings them inside the shrunk limits: entering the margin at
    // an inward speed w > ω m (ω = √2/Δt), within 1.1 · m / (w − ω m) + 3 T_s of that, and they
    // stay inside afterwards (1e-9); the limits and contacts are never infeasible, and |q̈| stays
    // within 1.05 · max(k(d_m + |q̇|Δt), q̇_max/Δt + |q̇|/T_s) of the initial state (d_m the excess
    // over the shrunk limit).
    let m = hrp2c();
    let (q0, v0, joints) = beyond_state(&m);
    for (preview, margin) in CONFIGS {
        let dt = preview.unwrap_or(10.0 * TS);
        let k = 2.0 / (dt * dt);
        let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: Formulation::Reduced, dt: TS, ..Default::default() });
        soles(&mut ctrl, 0.24, 0.136, Friction::Pyramid { mu: 0.7, generators: 4 });
        ctrl.push_task(Box::new(limits(preview, margin)), 0).unwrap();
        ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
        let mut d = m.create_data();
        let c0 = osid_rbd::center_of_mass(&m, &mut d, &q0, None, None).unwrap();
        ctrl.push_task(Box::new(Com::new("com", c0, Gains::critical(20.0))), 2).unwrap();
        let mut target = q0[7..].to_vec();
        for &(iq, _, side) in &joints {
            target[iq - 7] = q0[iq] + side * 0.5;
        }
        ctrl.push_task(Box::new(Posture::all("posture", &m, &target, 10.0)), 3).unwrap();
        let (mut q, mut v) = (q0.clone(), v0.clone());
        let n = (4.0 * dt / TS).ceil() as usize + 200;
        let mut back_at = [None::<f64>; 2];
        let mut worst_after = [f64::NEG_INFINITY; 2];
        // back inside the URDF limit (time, inward speed) and the worst excess over it afterwards
        let mut back_urdf = [None::<(f64, f64)>; 2];
        let mut worst_after_urdf = [f64::NEG_INFINITY; 2];
        let mut max_excess = [0.0f64; 2];
        let mut max_acc = [0.0f64; 2];
        let mut infeasible_ticks = 0;
        for tick in 0..n {
            let t = tick as f64 * TS;
            let out = ctrl.solve(&q, &v, t).unwrap().clone();
            assert!(out.qdd.iter().chain(out.tau.iter()).chain(out.f.iter()).all(|x| x.is_finite()), "non-finite output at t = {t}");
            let names = infeasible_names(&out);
            if names.iter().any(|n| n == "limits" || n == "velocity_limits") || out.contact_slack > 1e-6 {
                infeasible_ticks += 1;
            }
            for (j, &(_, iv, _)) in joints.iter().enumerate() {
                max_acc[j] = max_acc[j].max(out.qdd[iv].abs());
            }
            step(&m, &mut q, &mut v, &out.qdd, TS);
            let t1 = t + TS;
            for (j, &(iq, iv, side)) in joints.iter().enumerate() {
                let lim_u = if side > 0.0 { m.upper_position_limit[iq] } else { m.lower_position_limit[iq] };
                let excess_u = side * (q[iq] - lim_u);
                match back_urdf[j] {
                    None if excess_u <= 0.0 => back_urdf[j] = Some((t1, -side * v[iv])),
                    Some(_) => worst_after_urdf[j] = worst_after_urdf[j].max(excess_u),
                    None => {}
                }
                let lim = if side > 0.0 { m.upper_position_limit[iq] - margin } else { m.lower_position_limit[iq] + margin };
                let excess = side * (q[iq] - lim);
                max_excess[j] = max_excess[j].max(excess);
                match back_at[j] {
                    None if excess <= 0.0 => back_at[j] = Some(t1),
                    Some(_) => worst_after[j] = worst_after[j].max(excess),
                    None => {}
                }
            }
        }
        for (j, &(iq, iv, side)) in joints.iter().enumerate() {
            let lim = if side > 0.0 { m.upper_position_limit[iq] - margin } else { m.lower_position_limit[iq] + margin };
            let d0 = side * (q0[iq] - lim);
            let a_ret = m.velocity_limit[iv] / dt;
            let du = d0 - margin;
            let bound_u = 1.1 * (2.0 * du / a_ret).sqrt() + 3.0 * TS;
            let (tu, w) = back_urdf[j].unwrap_or_else(|| panic!("{preview:?}/{margin}: joint {iq} never came back inside its URDF limit"));
            println!("{preview:?}/{margin}: joint {iq}: back inside the URDF limit at {tu} s (bound {bound_u:.4} s) at {w:.3} rad/s inwards, worst excess over it after {:.1e}", worst_after_urdf[j]);
            assert!(tu <= bound_u, "{preview:?}/{margin}: joint {iq} back inside its URDF limit at {tu} s > {bound_u} s");
            assert!(worst_after_urdf[j] <= 1e-9, "{preview:?}/{margin}: joint {iq} crossed its URDF limit again by {}", worst_after_urdf[j]);
            let omega = std::f64::consts::SQRT_2 / dt;
            let bound_t = if margin > 0.0 {
                assert!(w > omega * margin, "{preview:?}/{margin}: joint {iq} entered the margin at {w} rad/s ≤ ω m = {}", omega * margin);
                tu + 1.1 * margin / (w - omega * margin) + 3.0 * TS
            } else {
                bound_u
            };
            let acc_bound = 1.05 * (k * (d0 + v0[iv].abs() * dt)).max(a_ret + v0[iv].abs() / TS);
            println!(
                "{preview:?}/{margin}: joint {iq}: {:.1} mrad beyond, back inside at t = {:?} s (bound {bound_t:.4} s), further out by at most {:.2} mrad, |q̈| ≤ {:.2} rad/s² (bound {acc_bound:.2}), worst excess after {:.1e}",
                d0 * 1e3,
                back_at[j],
                (max_excess[j] - d0).max(0.0) * 1e3,
                max_acc[j],
                worst_after[j]
            );
            let tb = back_at[j].unwrap_or_else(|| panic!("{preview:?}/{margin}: joint {iq} never came back inside"));
            assert!(tb <= bound_t, "{preview:?}/{margin}: joint {iq} back inside at {tb} s > {bound_t} s");
            assert!(worst_after[j] <= 1e-9, "{preview:?}/{margin}: joint {iq} crossed again by {}", worst_after[j]);
            let excursion_bound = d0 + 1e-9;
            assert!(max_excess[j] <= excursion_bound, "{preview:?}/{margin}: joint {iq} went {} beyond (bound {excursion_bound})", max_excess[j]);
            assert!(max_acc[j] <= acc_bound, "{preview:?}/{margin}: joint {iq}: |q̈| reached {} rad/s² > {acc_bound}", max_acc[j]);
        }
        assert_eq!(infeasible_ticks, 0, "{preview:?}/{margin}: the limits (or contacts) were infeasible on {infeasible_ticks} ticks");
    }
}

/// The target's position in the camera frame.
fn in_camera(m: &Model, q: &[f64], target: &Vector3<f64>) -> Vector3<f64> {
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
    osid_rbd::frame_placement(m, &d, m.frame_id("head_camera").unwrap()).act_inv_point(target)
}

#[test]
fn gaze_target_behind_the_camera_is_turned_to_and_centred() {
    // The target is 1 m to the camera's right, 0.5 m below it and 5 cm behind it (z < 0 in the
    // camera frame, 93° off the optical axis). Stated bounds: every solve succeeds with finite
    // output; the reported image error stays bounded by tan θ_max ≈ 9.95 (the virtual target's,
    // see gaze.rs); the target is in front of the camera (z > 0) within 0.5 s, centred (image
    // error < 1e-3) within 3.5 s, and stays in front once centred.
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    let v0 = vec![0.0; m.nv];
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d, &q0).unwrap();
    let cam = osid_rbd::frame_placement(&m, &d, m.frame_id("head_camera").unwrap());
    let target = cam.act_point(&Vector3::new(1.0, 0.5, -0.05));
    assert!(in_camera(&m, &q0, &target).z < 0.0);
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: Formulation::Reduced, dt: TS, ..Default::default() });
    soles(&mut ctrl, 0.24, 0.136, Friction::Pyramid { mu: 0.7, generators: 4 });
    ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
    let c0 = osid_rbd::center_of_mass(&m, &mut d, &q0, None, None).unwrap();
    ctrl.push_task(Box::new(Com::new("com", c0, Gains::critical(20.0))), 2).unwrap();
    ctrl.push_task(Box::new(Gaze::new("gaze", "head_camera", target, Gains::critical(25.0))), 3).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", &m, &q0[7..].to_vec(), 1.0)), 4).unwrap();
    let gaze_outside = |c: &mut Controller| c.task_mut("gaze").unwrap().as_any_mut().and_then(|a| a.downcast_mut::<Gaze>()).unwrap().target_outside_view();
    let (mut q, mut v) = (q0.clone(), v0.clone());
    let mut in_front_at = None;
    let mut centred_at = None;
    let mut max_err: f64 = 0.0;
    let mut outside_ticks = 0;
    let mut last_err = f64::NAN;
    for tick in 0..4000 {
        let t = tick as f64 * TS;
        let out = ctrl.solve(&q, &v, t).unwrap_or_else(|e| panic!("solve failed at t = {t}: {e}")).clone();
        assert!(out.qdd.iter().chain(out.tau.iter()).chain(out.f.iter()).all(|x| x.is_finite()), "non-finite output at t = {t}");
        let g = out.tasks.iter().find(|r| r.name == "gaze").unwrap();
        let e = Vector2::new(g.error[0], g.error[1]).norm();
        assert!(e.is_finite());
        // The virtual target is used exactly when the target is > θ_max off the optical axis.
        let pc0 = in_camera(&m, &q, &target);
        let outside = pc0.z < 0.1 * pc0.norm();
        assert_eq!(gaze_outside(&mut ctrl), outside, "t = {t}: pc {pc0:?}");
        outside_ticks += outside as usize;
        max_err = max_err.max(e);
        last_err = e;
        step(&m, &mut q, &mut v, &out.qdd, TS);
        let pc = in_camera(&m, &q, &target);
        if pc.z > 0.0 && in_front_at.is_none() {
            in_front_at = Some(t + TS);
        }
        if let Some(t0) = in_front_at {
            let s = Vector2::new(pc.x / pc.z, pc.y / pc.z).norm();
            if s < 1e-3 && centred_at.is_none() {
                centred_at = Some(t + TS);
            }
            if centred_at.is_some() {
                assert!(pc.z > 0.0, "target behind the camera again at t = {t} (in front since {t0})");
            }
        }
    }
    println!(
        "gaze behind: {outside_ticks} ticks on the virtual target, in front at t = {in_front_at:?} s, centred (< 1e-3) at t = {centred_at:?} s, final image error {last_err:.2e}, max reported error {max_err:.3}"
    );
    let tf = in_front_at.expect("the target never came in front of the camera");
    assert!(tf <= 0.5, "in front only at t = {tf} s");
    let tc = centred_at.expect("the target was never centred");
    assert!(tc <= 3.5, "centred only at t = {tc} s");
    assert!(last_err < 1e-3, "final image error {last_err}");
    let tan_max = (1.0f64 - 0.01).sqrt() / 0.1;
    assert!(max_err <= tan_max + 1e-9, "reported image error {max_err} > tan θ_max = {tan_max}");
    assert!(outside_ticks > 0);
}
