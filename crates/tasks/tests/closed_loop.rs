//! Closed loop by kinematic integration (double integration of q̈, the way HRP-2 was driven):
//! task convergence at the rate the gains predict, joint limits never crossed, and contact
//! removal / addition without force jumps.
mod common;
use common::*;
use nalgebra::{DVector, Vector3};
use osid_rbd::{Model, SE3};
use osid_tasks::tasks::*;
use osid_tasks::*;
use std::sync::Arc;

fn com_of(m: &Model, q: &[f64]) -> Vector3<f64> {
    let mut d = m.create_data();
    osid_rbd::center_of_mass(m, &mut d, q, None, None).unwrap()
}

#[test]
fn com_task_converges_at_the_rate_of_its_gains() {
    // Critically damped CoM task, kp = ω², kv = 2ω, ω = 6 rad/s: e(t) = e0 (1 + ωt) e^{−ωt}.
    let m = hrp2c();
    let mut q = hrp2c_standing(&m);
    let mut v = vec![0.0; m.nv];
    let dt = 1e-3;
    let w: f64 = 6.0;
    let c0 = com_of(&m, &q);
    let target = c0 + Vector3::new(0.02, 0.0, 0.0);
    for form in [Formulation::Reduced, Formulation::Full] {
        let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, dt, ..Default::default() });
        soles(&mut ctrl, 0.24, 0.136, Friction::Unbounded);
        ctrl.push_task(Box::new(Com::new("com", target, Gains::Fixed { kp: w * w, kv: 2.0 * w })), 1).unwrap();
        ctrl.push_task(Box::new(Posture::all("posture", &m, &q[7..].to_vec(), 4.0)), 2).unwrap();
        let (mut qq, mut vv) = (q.clone(), v.clone());
        let mut worst: f64 = 0.0;
        for k in 0..1000 {
            let t = k as f64 * dt;
            let e = (com_of(&m, &qq) - target).x;
            let pred = -0.02 * (1.0 + w * t) * (-w * t).exp();
            worst = worst.max((e - pred).abs());
            let out = ctrl.solve(&qq, &vv, t).unwrap().clone();
            step(&m, &mut qq, &mut vv, &out.qdd, dt);
        }
        // Discretization error of semi-implicit Euler at 1 kHz: a few 1e-5 m on a 2 cm step.
        assert!(worst < 2e-4, "{form:?}: CoM error deviates from the critically damped prediction by {worst:.2e} m");
    }
    let _ = (&mut q, &mut v);
}

#[test]
fn joint_limits_never_crossed_in_10_s() {
    // A posture task pushes the right elbow and shoulder past their limits for 10 s at 200 Hz.
    let m = hrp2c();
    let mut q = hrp2c_standing(&m);
    let mut v = vec![0.0; m.nv];
    let dt = 5e-3;
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: Formulation::Reduced, dt, ..Default::default() });
    soles(&mut ctrl, 0.24, 0.136, Friction::Unbounded);
    ctrl.push_task(Box::new(JointPositionLimits::new("position_limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
    let mut target = q[7..].to_vec();
    let push = ["RARM_JOINT3", "RARM_JOINT0", "HEAD_JOINT0", "CHEST_JOINT1"];
    for name in push {
        let j = m.joint_id(name).unwrap();
        let i = m.idx_q[j];
        target[i - 7] = m.upper_position_limit[i] + 0.6;
    }
    let c0 = com_of(&m, &q);
    ctrl.push_task(Box::new(Com::new("com", c0, Gains::critical(30.0))), 2).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", &m, &target, 25.0)), 3).unwrap();
    let mut rows = vec![];
    let mut worst_excess: f64 = f64::NEG_INFINITY;
    let mut reached = vec![false; push.len()];
    for k in 0..2000 {
        let t = k as f64 * dt;
        let out = ctrl.solve(&q, &v, t).unwrap().clone();
        step(&m, &mut q, &mut v, &out.qdd, dt);
        for j in 1..m.njoints {
            let i = m.idx_q[j];
            if j == 1 {
                continue;
            }
            let (lo, hi) = (m.lower_position_limit[i], m.upper_position_limit[i]);
            worst_excess = worst_excess.max(q[i] - hi).max(lo - q[i]);
        }
        for (p, name) in push.iter().enumerate() {
            let i = m.idx_q[m.joint_id(name).unwrap()];
            if m.upper_position_limit[i] - q[i] < 0.02 {
                reached[p] = true;
            }
        }
        if k % 10 == 0 {
            let mut r = vec![t];
            for name in push {
                let i = m.idx_q[m.joint_id(name).unwrap()];
                r.push((q[i] - m.lower_position_limit[i]) / (m.upper_position_limit[i] - m.lower_position_limit[i]));
            }
            rows.push(r);
        }
    }
    assert!(worst_excess <= 1e-9, "a joint crossed its limit by {worst_excess:.3e} rad");
    assert!(reached.iter().all(|r| *r), "the pushed joints must reach their limits (within 2 cm): {reached:?}");
    // Normalized joint positions for the Fig. 4.3-style plot (tests/python renders it).
    let dir = repo().join("target/osid-test-output");
    std::fs::create_dir_all(&dir).unwrap();
    let mut s = format!("t,{}\n", push.join(","));
    for r in rows {
        s += &r.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(",");
        s += "\n";
    }
    std::fs::write(dir.join("joint_limits_normalized.csv"), s).unwrap();
}

/// Largest per-tick change of any contact's normal force over a run.
fn max_jump(history: &[(f64, Vec<(String, f64)>)], name: &str) -> f64 {
    let mut prev: Option<f64> = None;
    let mut worst: f64 = 0.0;
    for (_, cs) in history {
        let cur = cs.iter().find(|(n, _)| n == name).map(|(_, f)| *f).unwrap_or(0.0);
        if let Some(p) = prev {
            worst = worst.max((cur - p).abs());
        }
        prev = Some(cur);
    }
    worst
}

fn step_cycle(m: &Arc<Model>, ramp: f64) -> (f64, f64, Vec<(f64, Vec<(String, f64)>)>) {
    let mut q = hrp2c_standing(m);
    let mut v = vec![0.0; m.nv];
    let dt = 1e-3;
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: Formulation::Reduced, dt, ..Default::default() });
    ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
    ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, &q).unwrap();
    let rs = osid_rbd::frame_placement(m, &d, m.frame_id("r_sole").unwrap());
    let ls = osid_rbd::frame_placement(m, &d, m.frame_id("l_sole").unwrap());
    let c0 = com_of(m, &q);
    let c_right = Vector3::new(rs.translation.x, rs.translation.y * 0.75 + c0.y * 0.25, c0.z);
    // Horizontal CoM only: the height is left to the posture task (a fixed height with a lateral
    // shift would stretch the far leg to its knee limit).
    let mut com = Com::new("com", c0, Gains::critical(40.0)).with_mask([true, true, false]);
    com.reference = Reference::Function(Arc::new(move |t: f64| {
        // Over the right foot during [0.2, 1.0], hold until 2.4, then back to the middle by 3.2.
        let s = if t < 2.4 { ((t - 0.2) / 0.8).clamp(0.0, 1.0) } else { 1.0 - ((t - 2.4) / 0.8).clamp(0.0, 1.0) };
        let s = s * s * (3.0 - 2.0 * s);
        Sample::constant(DVector::from_column_slice((c0 + (c_right - c0) * s).as_slice()))
    }));
    ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0).unwrap();
    // The swing foot (priority 1, pushed later) ranks above the CoM (2): the CoM may not move the
    // swing foot, exactly as when the foot is a contact, so the switch does not change the motion.
    ctrl.push_task(Box::new(com), 2).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", m, &q[7..].to_vec(), 10.0)), 3).unwrap();
    ctrl.push_task(Box::new(ForceRegularization::new("forces")), 4).unwrap();
    let mut history = vec![];
    let (mut removed, mut readded) = (false, false);
    let mut swing_pushed = false;
    for k in 0..3500 {
        let t = k as f64 * dt;
        if t >= 1.0 && !removed {
            ctrl.remove_contact("left_foot", ramp, t).unwrap();
            removed = true;
        }
        // The controller drops the contact inside the solve of the tick at which its ramp ends: push
        // the swing task for that same tick.
        if removed && t >= 1.0 + ramp - 1e-9 && !swing_pushed {
            // Lift the foot 3 cm and put it back down by t = 2.0.
            let base = ls;
            let t0 = t;
            let mut swing = Se3::new("left_foot_task", "l_sole", base, Gains::critical(200.0));
            // Zero velocity and acceleration at lift-off and touchdown,
            // passed to the task as feed-forward so the foot lands at rest.
            let dur = 2.0 - t0;
            swing.reference = Reference::Function(Arc::new(move |t: f64| {
                let s = ((t - t0) / dur).clamp(0.0, 1.0);
                let pi = std::f64::consts::PI;
                let inside = t > t0 && t < t0 + dur;
                let _ = pi;
                // h = 3 cm · 64 s³(1−s)³: height, velocity and acceleration all vanish at both ends.
                let h = 0.03 * 64.0 * (s * (1.0 - s)).powi(3);
                let g = s * s * (1.0 - s) * (1.0 - s) * (1.0 - 2.0 * s);
                let dg = 2.0 * s * (1.0 - s).powi(2) * (1.0 - 2.0 * s) - 2.0 * s * s * (1.0 - s) * (1.0 - 2.0 * s) - 2.0 * s * s * (1.0 - s).powi(2);
                let hd = if inside { 0.03 * 192.0 * g / dur } else { 0.0 };
                let hdd = if inside { 0.03 * 192.0 * dg / (dur * dur) } else { 0.0 };
                let mut smp = Se3Sample::constant(SE3::new(base.rotation, base.translation + Vector3::new(0.0, 0.0, h)));
                smp.vel.linear.z = hd;
                smp.acc.linear.z = hdd;
                smp
            }));
            ctrl.push_task(Box::new(swing), 1).unwrap();
            swing_pushed = true;
        }
        if t >= 2.2 && !readded {
            ctrl.remove_task("left_foot_task").unwrap();
            ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136), ramp, t).unwrap();
            readded = true;
        }
        let out = ctrl.solve(&q, &v, t).unwrap().clone();
        history.push((t, out.contacts.iter().map(|c| (c.name.clone(), c.normal_forces.iter().sum::<f64>())).collect()));
        step(m, &mut q, &mut v, &out.qdd, dt);
    }
    (max_jump(&history, "left_foot"), max_jump(&history, "right_foot"), history)
}

#[test]
fn contact_removal_and_addition_without_force_jumps() {
    let m = hrp2c();
    let mg = m.total_mass() * 9.81;
    // Stated bound: no contact's total normal force changes by more than 1% of m·g in one 1-ms
    // tick during a remove → swing → add cycle with 0.3 s ramps.
    let bound = 0.01 * mg;
    let (jl, jr, hist) = step_cycle(&m, 0.3);
    println!("largest per-tick change of the total normal force: left {jl:.2} N, right {jr:.2} N (bound {bound:.2} N)");
    assert!(jl <= bound && jr <= bound, "force jump left {jl:.2} N, right {jr:.2} N > bound {bound:.2} N");
    // The left foot really carried weight before and after, and nothing during the swing.
    let at = |t: f64| hist.iter().find(|(tt, _)| (*tt - t).abs() < 5e-4).unwrap().1.clone();
    let left = |t: f64| at(t).iter().find(|(n, _)| n == "left_foot").map(|x| x.1).unwrap_or(0.0);
    assert!(left(0.1) > 0.3 * mg && left(3.4) > 0.3 * mg, "left foot load before {:.1} / after {:.1}", left(0.1), left(3.4));
    assert!(left(1.6).abs() < 1e-6, "left foot must carry nothing while swinging: {:.3}", left(1.6));
    // Without ramps the same cycle jumps (the ramps are what keeps the forces continuous).
    let (jl0, jr0, _) = step_cycle(&m, 0.0);
    println!("without ramps: left {jl0:.2} N, right {jr0:.2} N");
    assert!(jl0 > 3.0 * bound, "instant switching should jump: {jl0:.2} N");
}

/// hrp2c on both feet; at t = 0.1 s the CoM target steps 3 cm towards the right foot (a step
/// reference, stiff gains), with a [`ForceRate`] level between the limits and the CoM or
/// without. Returns, over 1 s, the largest per-tick change of a contact's normal force and of its
/// resultant (norm), the largest slack of the rate level, and the final CoM error.
fn com_step(rate: Option<f64>) -> (f64, f64, f64, f64) {
    let m = hrp2c();
    let mut q = hrp2c_standing(&m);
    let mut v = vec![0.0; m.nv];
    let dt = 1e-3;
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: Formulation::Reduced, dt, ..Default::default() });
    soles(&mut ctrl, 0.24, 0.136, Friction::Pyramid { mu: 0.7, generators: 4 });
    let c0 = com_of(&m, &q);
    let target = c0 + Vector3::new(0.0, -0.03, 0.0);
    let mut com = Com::new("com", c0, Gains::critical(40.0)).with_mask([true, true, false]);
    com.reference = Reference::Function(Arc::new(move |t: f64| Sample::constant(DVector::from_column_slice((if t < 0.1 { c0 } else { target }).as_slice()))));
    ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0).unwrap();
    if let Some(r) = rate {
        ctrl.push_task(Box::new(ForceRate::new("force_rate", r)), 1).unwrap();
    }
    ctrl.push_task(Box::new(com), 2).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", &m, &q[7..].to_vec(), 10.0)), 3).unwrap();
    ctrl.push_task(Box::new(ForceRegularization::new("forces")), 4).unwrap();
    let (mut jn, mut jf, mut slack) = (0.0f64, 0.0f64, 0.0f64);
    let mut prev: Vec<(f64, Vector3<f64>)> = vec![];
    for k in 0..1000 {
        let out = ctrl.solve(&q, &v, k as f64 * dt).unwrap().clone();
        assert!(out.status != Some(SolveStatus::IterationLimit));
        let cur: Vec<(f64, Vector3<f64>)> = out.contacts.iter().map(|c| (c.normal_forces.iter().sum(), c.force)).collect();
        if !prev.is_empty() {
            for (a, b) in prev.iter().zip(&cur) {
                jn = jn.max((b.0 - a.0).abs());
                jf = jf.max((b.1 - a.1).norm());
            }
        }
        prev = cur;
        if let Some(r) = out.tasks.iter().find(|r| r.name == "force_rate") {
            slack = slack.max(r.slack_norm);
        }
        step(&m, &mut q, &mut v, &out.qdd, dt);
    }
    (jn, jf, slack, (com_of(&m, &q) - target).xy().norm())
}

#[test]
fn force_rate_bounds_the_per_tick_change_of_the_contact_forces() {
    // Without the bound the step of the CoM target moves weight between the feet at once.
    let (jn0, jf0, _, e0) = com_step(None);
    // 2000 N/s = 2 N per 1-ms tick, per axis of each sole's frame.
    let (jn, jf, slack, e) = com_step(Some(2000.0));
    println!("without ForceRate: max jump {jn0:.2} N normal, {jf0:.2} N resultant, CoM error {e0:.2e} m");
    println!("with 2000 N/s: max jump {jn:.4} N normal, {jf:.4} N resultant, rate slack {slack:.1e}, CoM error {e:.2e} m");
    assert!(jn0 > 10.0, "the unbounded step should jump: {jn0:.2} N");
    // The bound holds to the solver's tolerance: the normal per axis (2 N), the resultant within
    // √3 · 2 N (three axes at their bound).
    assert!(jn <= 2.0 + 1e-9, "normal-force jump {jn} N > 2 N");
    assert!(jf <= 3f64.sqrt() * 2.0 + 1e-9, "resultant jump {jf} N");
    assert!(slack < 1e-9, "the rate level is feasible here: slack {slack}");
    // The motion still gets there (the CoM, below the rate level, is only slowed down).
    assert!(e < 1e-3, "CoM error at 1 s: {e} m");
}

/// A contact entering on a ramp has a zero normal-force cap on its first tick. Its points'
/// forces are then written as the equalities n·f = t₁·f = t₂·f = 0 (the other facet rows free),
/// not as the pyramid's facets all meeting at the apex, which made the active set swap
/// degenerate facets at zero step length. The next tick has the facets back.
#[test]
fn zero_cap_contact_rows_are_equalities() {
    let m = hrp2c();
    let q = hrp2c_standing(&m);
    let v = vec![0.0; m.nv];
    let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: Formulation::Reduced, dt: 1e-3, ..Default::default() });
    let pyramid = Friction::Pyramid { mu: 0.7, generators: 4 };
    ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.24, 0.136).with_friction(pyramid), 0.0, 0.0).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", &m, &q[7..].to_vec(), 10.0)), 1).unwrap();
    ctrl.solve(&q, &v, 0.0).unwrap();
    ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136).with_friction(pyramid), 0.5, 0.001).unwrap();
    // Level 0: right foot rows first (4 points × (1 + 4 facets)), then the left foot's.
    let per = 5;
    let left_rows = |h: &osid_hqp::Hierarchy| {
        let l = &h.levels()[0];
        (4 * per..8 * per).map(|i| (l.lo()[i], l.hi()[i], l.row(i).iter().any(|x| *x != 0.0))).collect::<Vec<_>>()
    };
    let out = ctrl.solve(&q, &v, 0.001).unwrap().clone();
    let left = out.contacts.iter().find(|c| c.name == "left_foot").unwrap();
    assert_eq!(left.cap, Some(0.0));
    assert!(left.forces.iter().all(|f| f.norm() < 1e-9), "{:?} slack {} status {:?}", left.forces, out.contact_slack, out.status);
    let rows = left_rows(ctrl.last_hierarchy());
    for k in 0..4 {
        let p = &rows[per * k..per * (k + 1)];
        // (bounds as placed on x: shifted by the force map's offset)
        assert!(p[..3].iter().all(|&(lo, hi, nz)| lo == hi && nz), "point {k}: {p:?}");
        assert!(p[3..].iter().all(|&(lo, hi, nz)| lo == f64::NEG_INFINITY && hi == f64::INFINITY && !nz), "point {k}: {p:?}");
    }
    ctrl.solve(&q, &v, 0.002).unwrap();
    let rows = left_rows(ctrl.last_hierarchy());
    for k in 0..4 {
        let p = &rows[per * k..per * (k + 1)];
        assert!(p[0].0 < p[0].1 && p[0].1.is_finite() && p[1..].iter().all(|&(lo, hi, nz)| lo.is_finite() && hi == f64::INFINITY && nz), "point {k}: {p:?}");
    }
}
