//! The self-collision task against finite differences of the distance it bounds (parry's, between
//! the two closest shapes): the row is the distance's Jacobian (`ḋ = a q̇`, 1e-9; measured 1e-12 at a generic configuration), and with
//! `kp = 0` the bound is minus the drift, so that `a q̈ − lo` is `d̈` (1e-5 at rest, where the
//! terms the task neglects, quadratic in `q̇`, vanish). The pairs skip tree neighbours and the
//! shapes that touch at the start. In closed loop, the hands driven into each other stop at the
//! safety distance.
mod common;
use common::*;
use osid_rbd::Model;
use osid_tasks::tasks::SelfCollision;
use osid_tasks::*;

/// The start pose with the left leg turned in (hip yaw, ankle roll) and the right hip rolled in:
/// the legs' shapes no longer face each other (at the start they are parallel, 14–30 mm apart,
/// where the witness points are not unique and the distance has no derivative).
fn legs_crossed(m: &Model) -> Vec<f64> {
    let mut q = hrp2c_standing(m);
    for (name, val) in [("LLEG_JOINT0", 0.15), ("LLEG_JOINT5", 0.05), ("RLEG_JOINT1", -0.08)] {
        q[m.idx_q[m.joint_id(name).unwrap()]] = val;
    }
    q
}

/// The closest pair's row and bound at `(q, v)` (one row, `kp = 0`), and its distance.
fn row(m: &Model, task: &mut SelfCollision, q: &[f64], v: &[f64]) -> (Vec<f64>, f64, f64) {
    let mut data = m.create_data();
    osid_rbd::forward_kinematics_drift(m, &mut data, q, v).unwrap();
    let layout = ContactLayout::default();
    let ctx = TaskContext { model: m, data: &data, q, v, t: 0.0, dt: 1e-3, contacts: &layout, previous: &[] };
    let mut rows = TaskRows::default();
    task.compute(&ctx, &mut rows).unwrap();
    assert_eq!(rows.rows(), 1);
    (rows.a.row(0).iter().copied().collect(), rows.lo[0], task.error()[0])
}

fn distance(m: &Model, task: &mut SelfCollision, q: &[f64]) -> f64 {
    row(m, task, q, &vec![0.0; m.nv]).2
}

fn moved(m: &Model, q: &[f64], dq: &[f64], s: f64) -> Vec<f64> {
    let d: Vec<f64> = dq.iter().map(|x| x * s).collect();
    let mut out = vec![0.0; m.nq];
    osid_rbd::integrate(m, q, &d, &mut out).unwrap();
    out
}

fn task(m: &Model, q0: &[f64]) -> SelfCollision {
    let mut t = SelfCollision::new("self_collision", m, q0, 3, 0.01, 0.3).unwrap();
    t.kp = 0.0;
    t.max_rows = 1;
    t
}

#[test]
fn pairs_skip_tree_neighbours_and_start_contacts() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    let t = SelfCollision::new("sc", &m, &q0, 3, 0.01, 0.05).unwrap();
    let pairs: Vec<(&str, &str)> = t.pairs().collect();
    let has = |a: &str, b: &str| pairs.iter().any(|&(x, y)| (x == a && y == b) || (x == b && y == a));
    assert!(has("LLEG_LINK5", "RLEG_LINK5"), "the feet are a pair");
    assert!(has("LARM_LINK5", "LLEG_LINK2"), "the hand and the thigh are a pair");
    assert!(!has("LLEG_LINK2", "LLEG_LINK3"), "a knee's two links are not");
    assert!(!has("BODY", "LLEG_LINK0"), "the waist and the hip are not");
    let mut legs_apart = SelfCollision::new("sc", &m, &q0, 3, 0.01, 0.05).unwrap();
    assert!(legs_apart.exclude("LLEG_*", "RLEG_*") > 10);
    assert!(!legs_apart.pairs().any(|(a, b)| a.starts_with("LLEG") && b.starts_with("RLEG")));
    assert!(legs_apart.pairs().any(|(a, b)| (a, b) == ("LARM_LINK5", "LLEG_LINK2") || (b, a) == ("LARM_LINK5", "LLEG_LINK2")));
    let spec: TaskSpec = toml::from_str("name = \"sc\"\ntype = \"self_collision\"\nexclude = [[\"LLEG_*\", \"TAIL\"]]").unwrap();
    let err = spec.build(&m, Some(Start { q: &q0, t: 0.0 })).err().expect("an exclusion matching nothing is an error");
    assert!(err.to_string().contains("exclude"), "{err}");
    let close = SelfCollision::new("sc", &m, &q0, 0, 0.01, 0.05).unwrap();
    assert!(close.pairs().count() > pairs.len(), "fewer hops skipped, more pairs");
}

#[test]
fn the_row_is_the_distance_jacobian() {
    let m = hrp2c();
    let q = legs_crossed(&m);
    let mut t = task(&m, &hrp2c_standing(&m));
    let (_, v) = perturbed(&m, &q, 3, 0.0, 0.5);
    let (a, _, d) = row(&m, &mut t, &q, &v);
    assert!(d < 0.3 && d > 0.01, "a pair within the influence distance: {d}");
    let jv: f64 = a.iter().zip(&v).map(|(x, y)| x * y).sum();
    let h = 1e-4;
    let fd = (distance(&m, &mut t, &moved(&m, &q, &v, h)) - distance(&m, &mut t, &moved(&m, &q, &v, -h))) / (2.0 * h);
    assert!((fd - jv).abs() < 1e-9, "ḋ: finite differences {fd}, row {jv}");
    assert!(jv.abs() > 1e-2, "the test moves the pair: ḋ = {jv}");
}

#[test]
fn at_rest_the_bound_is_the_distance_acceleration() {
    let m = hrp2c();
    let q = legs_crossed(&m);
    let mut t = task(&m, &hrp2c_standing(&m));
    let zero = vec![0.0; m.nv];
    let (_, qdd) = perturbed(&m, &q, 5, 0.0, 2.0);
    let (a, lo, _) = row(&m, &mut t, &q, &zero);
    assert!(lo.abs() < 1e-12, "no drift at rest: {lo}");
    // q(t) = q ⊕ ½ t² q̈ at rest: d(t) = d(0) + ½ t² d̈ + O(t⁴).
    let h = 1e-3;
    let fd = 2.0 * (distance(&m, &mut t, &moved(&m, &q, &qdd, 0.5 * h * h)) - distance(&m, &mut t, &q)) / (h * h);
    let aq: f64 = a.iter().zip(&qdd).map(|(x, y)| x * y).sum();
    assert!((fd - aq).abs() < 1e-5 * (1.0 + fd.abs()), "d̈: finite differences {fd}, row {aq}");
}

#[test]
fn the_terms_the_bound_neglects_are_small_against_its_stiffness() {
    // With q̇ ≠ 0 the bound keeps the drift of the witness points fixed on their links and
    // neglects the normal's rotation and the points' sliding (terms quadratic in q̇, as the drift
    // is). Along q ⊕ t q̇ (q̈ = 0, 0.5 rad/s on every joint) the mismatch with the distance's
    // second difference is a few cm/s² (measured 0.03): at the default kp (100 /s²) it moves
    // the distance held by a fraction of a millimetre.
    let m = hrp2c();
    let q = legs_crossed(&m);
    let mut t = task(&m, &hrp2c_standing(&m));
    let (_, v) = perturbed(&m, &q, 3, 0.0, 0.5);
    let (_, lo, _) = row(&m, &mut t, &q, &v);
    let h = 1e-4;
    let fd = (distance(&m, &mut t, &moved(&m, &q, &v, h)) - 2.0 * distance(&m, &mut t, &q) + distance(&m, &mut t, &moved(&m, &q, &v, -h))) / (h * h);
    let mismatch = fd + lo;
    assert!(lo.abs() > 1e-3, "the test has a drift: {lo}");
    assert!(mismatch.abs() / 100.0 < 1e-3, "d̈ {fd} against the drift {}: the mismatch would move the distance by {} m", -lo, mismatch / 100.0);
}

/// Both hands driven to the same point in front of the chest on both feet, integrated ideally
/// at 1 kHz for 2 s: the least distance between the robot's paired shapes over the motion.
fn hands_together(with_task: bool, rows: usize) -> f64 {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    let mut ctrl = Controller::new(m.clone(), ControllerOptions::default());
    soles(&mut ctrl, 0.24, 0.136, Friction::Pyramid { mu: 0.7, generators: 4 });
    if with_task {
        let mut sc = SelfCollision::new("self_collision", &m, &q0, 3, 0.01, 0.1).unwrap();
        sc.max_rows = rows;
        ctrl.push_task(Box::new(sc), 1).unwrap();
    }
    let mut d0 = m.create_data();
    osid_rbd::forward_kinematics(&m, &mut d0, &q0).unwrap();
    let right = osid_rbd::frame_placement(&m, &d0, m.frame_id("r_gripper").unwrap());
    let left = osid_rbd::frame_placement(&m, &d0, m.frame_id("l_gripper").unwrap());
    let pos = [false, true, false, false, false, false];
    let gains = Gains::critical(10.0);
    let mid = 0.5 * (left.translation + right.translation);
    ctrl.push_task(Box::new(tasks::Se3::new("left_hand", "l_gripper", osid_rbd::SE3::new(left.rotation, mid), gains).with_mask(pos)), 2).unwrap();
    ctrl.push_task(Box::new(tasks::Se3::new("right_hand", "r_gripper", osid_rbd::SE3::new(right.rotation, mid), gains).with_mask(pos)), 2).unwrap();
    ctrl.push_task(Box::new(tasks::Posture::new("posture", m.actuated_joint_names(), q0[7..].to_vec(), vec![1.0; m.nv - 6], vec![2.0; m.nv - 6])), 3).unwrap();
    let mut probe = SelfCollision::new("probe", &m, &q0, 3, 0.01, 0.3).unwrap();
    probe.kp = 0.0;
    probe.max_rows = 1;
    let (mut q, mut v) = (q0.clone(), vec![0.0; m.nv]);
    let mut least = f64::INFINITY;
    for k in 0..2000 {
        let qdd = ctrl.solve(&q, &v, k as f64 * 1e-3).unwrap().qdd.clone();
        step(&m, &mut q, &mut v, &qdd, 1e-3);
        let d = distance(&m, &mut probe, &q);
        least = least.min(d);
    }
    least
}

#[test]
fn hands_driven_together_stop_at_the_safety_distance() {
    let free = hands_together(false, 0);
    assert!(free < 0.0, "without the task the hands interpenetrate: {free}");
    // The defaults (48 rows, kp = 400, ζ = 1, 10 cm influence) keep 9.94 mm. The legs' faces,
    // 14–30 mm apart, take up to eight rows per pair: 8 rows in all let the hands to 7.7 mm.
    let kept = hands_together(true, 48);
    eprintln!("closest: {free:.4} m without the task, {kept:.5} m with it");
    assert!(kept > 0.01 - 1e-3, "with it they stay 1 cm apart (1 mm tolerance): {kept}");
}
