//! The kinematic (velocity-level) mode on hrp2c: a reach converges, the joint bounds and velocity
//! limits hold at every step, the hierarchy is strict (against the null-space projector
//! solution), and the velocity rows are the derivative of the task functions (finite differences).
mod common;
use common::*;
use nalgebra::{DMatrix, DVector, Vector3};
use osid_rbd::{Model, SE3};
use osid_tasks::kinematic::POSITION_BOUNDS;
use osid_tasks::tasks::*;
use osid_tasks::*;

fn placement(m: &Model, q: &[f64], frame: &str) -> SE3 {
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
    osid_rbd::frame_placement(m, &d, m.frame_id(frame).unwrap())
}

fn gains() -> Gains {
    Gains::critical(1.0)
}

/// Both soles held where they are at the top task priority.
fn feet(k: &mut Kinematic, q: &[f64]) {
    let m = k.model().clone();
    for f in ["r_sole", "l_sole"] {
        k.push_task(Box::new(Se3::new(f, f, placement(&m, q, f), gains())), 0).unwrap();
    }
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn error_of<'a>(out: &'a KinematicOutput, name: &str) -> &'a [f64] {
    &out.tasks.iter().find(|t| t.name == name).unwrap().error
}

#[test]
fn a_reach_converges_with_the_feet_held() {
    let m = hrp2c();
    let mut q = hrp2c_standing(&m);
    let mut k = Kinematic::new(m.clone(), KinematicOptions::default()).unwrap();
    feet(&mut k, &q);
    let hand = placement(&m, &q, "r_wrist");
    let target = SE3::new(hand.rotation, hand.translation + Vector3::new(0.15, -0.05, 0.2));
    k.push_task(Box::new(Se3::new("hand", "r_wrist", target, gains()).with_mask([true, true, true, false, false, false])), 1).unwrap();
    // A third of the error per step: a full step is exact to first order only.
    k.set_gain("hand", 0.3).unwrap();
    let mut errs = vec![];
    for s in 0..60 {
        let out = k.step(&mut q, 0.0).unwrap();
        errs.push(norm(error_of(out, "hand")));
        // The feet drift by the step's second order and are brought back by the next.
        let feet = norm(error_of(out, "r_sole")).max(norm(error_of(out, "l_sole")));
        assert!(feet < 5e-3, "step {s}: a foot moved by {feet:.2e}");
    }
    // The reported error is the one before the step: measure at the final q.
    let out = k.solve(&q, 0.0).unwrap();
    let e = norm(error_of(out, "hand"));
    eprintln!("hand error per step: {:?} ... final {e:.2e}", &errs[..6]);
    assert!(errs[0] > 0.2, "the target should start far ({})", errs[0]);
    assert!(e < 1e-6, "the reach did not converge: {e:.3e}");
    assert!(norm(error_of(out, "r_sole")) < 1e-9 && norm(error_of(out, "l_sole")) < 1e-9);
}

/// The solver meets a bound to its feasibility tolerance (1e-12 relative to the row's scale), so
/// a bound is met to 1e-10 rad (at a step of 0.05 s, 2e-9 rad/s).
const TOL: f64 = 1e-10;

#[test]
fn joint_bounds_and_velocity_limits_hold_at_every_step() {
    let m = hrp2c();
    let mut q = hrp2c_standing(&m);
    let opts = KinematicOptions { dt: 0.05, velocity_limits: Some(0.5), ..Default::default() };
    let opts_dt = opts.dt;
    let mut k = Kinematic::new(m.clone(), opts).unwrap();
    feet(&mut k, &q);
    // Out of reach: behind the back and down. The arm runs into its joint limits.
    let hand = placement(&m, &q, "r_wrist");
    let target = SE3::new(hand.rotation, hand.translation + Vector3::new(-0.8, -0.6, -0.5));
    k.push_task(Box::new(Se3::new("hand", "r_wrist", target, gains())), 1).unwrap();
    let (lo, hi, vmax) = (m.lower_position_limit.clone(), m.upper_position_limit.clone(), m.velocity_limit.clone());
    let mut at_limit = 0;
    let mut at_vlimit = 0;
    for s in 0..200 {
        let out = k.step(&mut q, 0.0).unwrap();
        for j in 1..m.njoints {
            if m.nqs[j] != 1 {
                continue;
            }
            let (iq, iv) = (m.idx_q[j], m.idx_v[j]);
            assert!(q[iq] >= lo[iq] - TOL && q[iq] <= hi[iq] + TOL, "step {s}: joint {j} at {} outside [{}, {}]", q[iq], lo[iq], hi[iq]);
            let qd = out.qdot[iv];
            assert!(qd.abs() <= 0.5 * vmax[iv] + TOL / opts_dt, "step {s}: joint {j} at {qd} rad/s, limit {}", 0.5 * vmax[iv]);
            at_limit += ((q[iq] - lo[iq]).min(hi[iq] - q[iq]) < 1e-9) as usize;
            at_vlimit += (qd.abs() > 0.5 * vmax[iv] * (1.0 - 1e-9)) as usize;
        }
    }
    eprintln!("joint-steps on a position bound: {at_limit}, on a velocity limit: {at_vlimit}");
    assert!(at_limit > 0, "no joint reached its bound: the test shows nothing");
    assert!(at_vlimit > 0, "no joint reached its velocity limit: the test shows nothing");
}

/// Rows of a task's velocity form at `q` (placements and CoM Jacobian computed as the mode does).
fn velocity_rows(m: &Model, task: &mut dyn Task, q: &[f64], rate: f64) -> TaskRows {
    task.check(m).unwrap();
    let mut d = m.create_data();
    let zero = vec![0.0; m.nv];
    osid_rbd::forward_kinematics_v(m, &mut d, q, &zero).unwrap();
    osid_rbd::jacobian_com_from_placements(m, &mut d);
    let layout = ContactLayout::default();
    let ctx = TaskContext { model: m, data: &d, q, v: &zero, t: 0.0, dt: 0.01, contacts: &layout, previous: &[] };
    let mut rows = TaskRows::default();
    task.compute_velocity(&ctx, rate, &mut rows).unwrap();
    rows
}

fn pinv(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.clone().pseudo_inverse(1e-10).unwrap()
}

#[test]
fn a_lower_task_does_not_disturb_a_higher_one() {
    // Without bounds, equality levels: the hierarchy's solution is the null-space projector
    // recursion q̇ = q̇₁ + N₁ (J₂ N₁)⁺ (b₂ − J₂ q̇₁) (min-norm at each level, unique here).
    let m = hrp2c();
    let (q, _) = perturbed(&m, &hrp2c_standing(&m), 7, 0.05, 0.0);
    let opts = KinematicOptions { position_bounds: false, ..Default::default() };
    let hand = placement(&m, &q, "r_wrist");
    let hand_task = || Box::new(Se3::new("hand", "r_wrist", SE3::new(hand.rotation, hand.translation + Vector3::new(0.1, 0.0, 0.1)), gains()));
    // The lower task pulls the same hand elsewhere (through the whole posture).
    let far: Vec<f64> = q[7..].iter().map(|x| x + 0.4).collect();
    let posture = || Box::new(Posture::all("posture", &m, &far, 1.0));
    let mut k = Kinematic::new(m.clone(), opts.clone()).unwrap();
    feet(&mut k, &q);
    k.push_task(hand_task(), 1).unwrap();
    k.push_task(posture(), 2).unwrap();
    let qd = k.solve(&q, 0.0).unwrap().qdot.clone();
    // The levels' rows, stacked.
    let rate = 1.0 / opts.dt;
    let mut levels: Vec<(DMatrix<f64>, DVector<f64>)> = vec![];
    let mut f1: Vec<TaskRows> = ["r_sole", "l_sole"].iter().map(|f| velocity_rows(&m, &mut Se3::new(f, f, placement(&m, &q, f), gains()), &q, rate)).collect();
    let h = velocity_rows(&m, hand_task().as_mut(), &q, rate);
    let mut p = posture();
    p.check(&m).unwrap();
    let pr = velocity_rows(&m, p.as_mut(), &q, rate);
    let feet_a = DMatrix::from_rows(&f1.iter_mut().flat_map(|r| (0..r.rows()).map(|i| r.a.row(i).clone_owned()).collect::<Vec<_>>()).collect::<Vec<_>>());
    let feet_b = DVector::from_iterator(12, f1.iter().flat_map(|r| r.lo.iter().copied()));
    levels.push((feet_a, feet_b));
    levels.push((h.a.clone(), h.lo.clone()));
    levels.push((pr.a.clone(), pr.lo.clone()));
    let mut x = DVector::zeros(m.nv);
    let mut n = DMatrix::identity(m.nv, m.nv);
    for (a, b) in &levels {
        let an = a * &n;
        let an_p = pinv(&an);
        x += &n * &an_p * (b - a * &x);
        n = &n - &an_p * &an;
    }
    let diff = (&qd - &x).norm();
    eprintln!("|q̇ − projector solution| = {diff:.2e}, |q̇| = {:.3}", qd.norm());
    assert!(diff < 1e-8 * (1.0 + qd.norm()), "not the strict hierarchy: {diff:.3e}");
    // The hand's rows hold exactly although the posture below asks otherwise...
    let (a1, b1) = &levels[1];
    assert!((a1 * &qd - b1).norm() < 1e-9);
    // ...and the posture is disturbed (it is met in least squares only).
    let (a2, b2) = &levels[2];
    assert!((a2 * &qd - b2).norm() > 1e-2);
    // Removing the lower task leaves the higher levels met: the hand's rows are the same residual.
    k.remove_task("posture").unwrap();
    let qd1 = k.solve(&q, 0.0).unwrap().qdot.clone();
    assert!((a1 * &qd1 - b1).norm() < 1e-9);
}

/// Central finite differences of a task's error along `δ` against its rows: `A δ = de/dε`
/// (the target at the current pose, so the orientation error's derivative is exactly ω).
fn fd_check(m: &Model, task: &mut dyn Task, q: &[f64], delta: &[f64]) -> f64 {
    task.check(m).unwrap();
    let rows = velocity_rows(m, task, q, 0.0);
    let eps = 1e-6;
    let mut err = |s: f64| {
        let dq: Vec<f64> = delta.iter().map(|d| d * s).collect();
        let mut qe = vec![0.0; m.nq];
        osid_rbd::integrate(m, q, &dq, &mut qe).unwrap();
        velocity_rows(m, task, &qe, 0.0);
        DVector::from_column_slice(task.error())
    };
    let fd = (err(eps) - err(-eps)) / (2.0 * eps);
    let ad = &rows.a * DVector::from_column_slice(delta);
    (fd - &ad).norm() / (1.0 + ad.norm())
}

#[test]
fn the_velocity_rows_are_the_derivative_of_the_task_function() {
    let m = hrp2c();
    let (q, _) = perturbed(&m, &hrp2c_standing(&m), 3, 0.2, 0.0);
    let (_, delta) = perturbed(&m, &q, 11, 0.0, 1.0);
    assert!(norm(&delta) > 0.5);
    let here = placement(&m, &q, "l_wrist");
    let mut com = Com::new("com", Vector3::zeros(), gains());
    let mut cases: Vec<(&str, Box<dyn Task>)> = vec![
        ("se3 world", Box::new(Se3::new("w", "l_wrist", here, gains()))),
        ("se3 local", Box::new(Se3::new("l", "l_wrist", here, gains()).with_axes(Se3Frame::Local))),
        ("se3 local masked", Box::new(Se3::new("lm", "l_wrist", here, gains()).with_axes(Se3Frame::Local).with_mask([false, true, true, true, false, false]))),
        ("posture", Box::new(Posture::all("p", &m, &vec![0.1; m.nv - 6], 1.0))),
    ];
    for (what, t) in cases.iter_mut() {
        let r = fd_check(&m, t.as_mut(), &q, &delta);
        eprintln!("{what}: relative FD mismatch {r:.2e}");
        assert!(r < 1e-7, "{what}: rows are not the derivative ({r:.3e})");
    }
    let r = fd_check(&m, &mut com, &q, &delta);
    eprintln!("com: relative FD mismatch {r:.2e}");
    assert!(r < 1e-7);
    // And the check can fail: the rows of another frame do not match this task's error.
    let mut wrong = Se3::new("x", "l_wrist", here, gains());
    wrong.check(&m).unwrap();
    let mut other = Se3::new("y", "r_wrist", placement(&m, &q, "r_wrist"), gains());
    other.check(&m).unwrap();
    let rows_other = velocity_rows(&m, &mut other, &q, 0.0);
    let rows_here = velocity_rows(&m, &mut wrong, &q, 0.0);
    assert!((&rows_other.a - &rows_here.a).norm() > 0.1);
}

#[test]
fn bad_input_is_a_typed_error() {
    let m = hrp2c();
    assert!(Kinematic::new(m.clone(), KinematicOptions { dt: 0.0, ..Default::default() }).is_err());
    let mut k = Kinematic::new(m.clone(), KinematicOptions::default()).unwrap();
    assert!(matches!(k.push_task(Box::new(Se3::new("x", "no_such_frame", SE3::identity(), gains())), 1), Err(TaskError::UnknownFrame(f)) if f == "no_such_frame"));
    assert!(matches!(k.push_task(Box::new(TorqueLimits::new("tau")), 1), Err(TaskError::InvalidTask { .. })));
    assert!(k.push_task(Box::new(JointPositionLimits::new(POSITION_BOUNDS)), 1).is_err());
    // A motion task without a velocity form is refused at the solve, by name.
    let cam = placement(&m, &hrp2c_standing(&m), "head_camera");
    k.push_task(Box::new(Gaze::new("gaze", "head_camera", cam.act_point(&Vector3::new(0.0, 0.0, 1.0)), gains())), 1).unwrap();
    let e = k.solve(&hrp2c_standing(&m), 0.0).unwrap_err();
    assert!(e.to_string().contains("gaze"), "{e}");
    assert!(k.set_gain("nope", 1.0).is_err() && k.set_weight("gaze", -1.0).is_err());
    assert!(k.solve(&[0.0; 3], 0.0).is_err());
}
