//! The task vocabulary: every [`TaskSpec`] type, written in TOML (the scenario files' form),
//! builds the same hierarchy rows as the task built with the Rust builders; a spec survives a
//! TOML round trip; misspelled fields and types, out-of-range values and a missing start state
//! are errors naming the field.
mod common;
use common::*;
use nalgebra::{Vector2, Vector3};
use osid_rbd::{Model, SE3};
use osid_tasks::spec::{min_jerk_pose, rpy_matrix};
use osid_tasks::tasks as tk;
use osid_tasks::*;
use std::sync::Arc;

const T0: f64 = 0.3;

/// The start state and the state of the compared tick (joints and velocities perturbed).
fn states(m: &Model) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q0 = hrp2c_standing(m);
    let (q, v) = perturbed(m, &q0, 7, 0.02, 0.2);
    (q0, q, v)
}

fn placement(m: &Model, q: &[f64], frame: &str) -> SE3 {
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
    osid_rbd::frame_placement(m, &d, m.frame_id(frame).unwrap())
}

fn com(m: &Model, q: &[f64]) -> Vector3<f64> {
    let mut d = m.create_data();
    osid_rbd::center_of_mass(m, &mut d, q, None, None).unwrap()
}

/// `(type, TOML table, the same task from the builders)` for every task type.
fn cases(m: &Arc<Model>, q0: &[f64]) -> Vec<(&'static str, String, Box<dyn Task>)> {
    let hand = placement(m, q0, "r_gripper");
    let cam = placement(m, q0, "head_camera");
    let goal = SE3::new(rpy_matrix([0.1, 0.2, 0.3]), Vector3::new(0.3, -0.2, 0.9));
    let c0 = com(m, q0);
    let names = m.actuated_joint_names();
    let start_of = |n: &str| q0[m.idx_q[m.joint_id(n).unwrap()]];
    let larm: Vec<String> = names.iter().filter(|n| n.starts_with("LARM_")).cloned().collect();
    let mut larm_target: Vec<f64> = larm.iter().map(|n| start_of(n)).collect();
    larm_target[1] = 0.4;
    let mut cp = tk::CapturePoint::boxed("t", Vector2::new(-0.1, -0.15), Vector2::new(0.12, 0.15));
    cp.preview = Some(0.02);
    let mut com_bound = tk::CapturePoint::boxed("t", Vector2::new(-0.1, -0.15), Vector2::new(0.12, 0.15));
    com_bound.preview = Some(0.2);
    com_bound.bounded = tk::Bounded::Com;
    let mut jpl = tk::JointPositionLimits::new("t");
    jpl.margin = 0.01;
    jpl.preview = Some(0.05);
    jpl.damping_ratio = 0.8;
    let mut jvl = tk::JointVelocityLimits::new("t");
    jvl.scale = 0.9;
    let mut tl = tk::TorqueLimits::new("t");
    tl.scale = 0.8;
    let mut tr = tk::TorqueRegularization::new("t");
    tr.reference = vec![0.5; m.nv - 6];
    let mut sc = tk::SelfCollision::new("t", m, q0, 2, 0.005, 0.3).unwrap();
    sc.kp = 200.0;
    sc.damping_ratio = 1.5;
    sc.max_rows = 12;
    assert!(sc.exclude("LLEG_*", "RLEG_*") > 0);
    let mut fr = tk::ForceRegularization::new("t");
    fr.contacts = vec!["left_foot".into()];
    let mut rate = tk::ForceRate::new("t", 4000.0);
    rate.contacts = vec!["right_foot".into()];
    let mut interp = tk::Interpolation::new("t", "l_gripper", placement(m, q0, "l_gripper").translation + Vector3::new(0.05, 0.0, 0.02), T0 + 0.5);
    interp.threshold = 0.01;
    let gaze_to = Vector3::new(0.8, 0.3, 0.7);
    vec![
        (
            "se3",
            r#"type = "se3"
               frame = "r_gripper"
               position = [0.3, -0.2, 0.9]
               rpy = [0.1, 0.2, 0.3]
               mask = ["x", "y", "z", "rz"]
               kp = 30.0
               duration = 1.5"#
                .into(),
            Box::new(
                tk::Se3::new("t", "r_gripper", goal, Gains::critical(30.0))
                    .with_mask([true, true, true, false, false, true])
                    .with_reference(min_jerk_pose(hand, goal, T0, 1.5)),
            ),
        ),
        (
            "com",
            r#"type = "com"
               offset = [0.01, 0.0, -0.02]
               mask = ["x", "z"]
               kp = 25.0
               kv = 7.0"#
                .into(),
            Box::new(tk::Com::new("t", c0 + Vector3::new(0.01, 0.0, -0.02), Gains::Fixed { kp: 25.0, kv: 7.0 }).with_mask([true, false, true])),
        ),
        (
            "angular_momentum",
            r#"type = "angular_momentum"
               target = [0.0, 0.1, 0.0]
               mask = ["x", "y"]
               kp = 5.0"#
                .into(),
            Box::new(tk::AngularMomentum::new("t", Vector3::new(0.0, 0.1, 0.0), 5.0).with_mask([true, true, false])),
        ),
        (
            "posture",
            r#"type = "posture"
               joints = ["LARM_*"]
               target = { LARM_JOINT1 = 0.4 }
               kp = 12.0"#
                .into(),
            Box::new(tk::Posture::new("t", larm.clone(), larm_target, vec![12.0; larm.len()], vec![2.0 * 12f64.sqrt(); larm.len()])),
        ),
        (
            "gaze",
            "type = \"gaze\"\nframe = \"head_camera\"\npoint = [0.8, 0.3, 0.7]\nkp = 10.0\nduration = 2.0".into(),
            Box::new(tk::Gaze::new("t", "head_camera", gaze_to, Gains::critical(10.0)).with_turn(tk::GazeTurn::new(&cam, gaze_to, T0, 2.0))),
        ),
        ("interpolation", "type = \"interpolation\"\nframe = \"l_gripper\"\noffset = [0.05, 0.0, 0.02]\nduration = 0.5\nthreshold = 0.01".into(), Box::new(interp)),
        ("capture_point", "type = \"capture_point\"\nlo = [-0.1, -0.15]\nhi = [0.12, 0.15]\npreview = 0.02".into(), Box::new(cp)),
        ("capture_point", "type = \"capture_point\"\npoint = \"com\"\nlo = [-0.1, -0.15]\nhi = [0.12, 0.15]\npreview = 0.2".into(), Box::new(com_bound)),
        (
            "joint_position_limits",
            "type = \"joint_position_limits\"\nmargin = 0.01\npreview = 0.05\ndamping_ratio = 0.8".into(),
            Box::new(jpl),
        ),
        ("joint_velocity_limits", "type = \"joint_velocity_limits\"\nscale = 0.9".into(), Box::new(jvl)),
        ("torque_limits", "type = \"torque_limits\"\nscale = 0.8".into(), Box::new(tl)),
        ("torque_regularization", format!("type = \"torque_regularization\"\nreference = {:?}", vec![0.5; m.nv - 6]), Box::new(tr)),
        ("force_regularization", "type = \"force_regularization\"\ncontacts = [\"left_foot\"]".into(), Box::new(fr)),
        ("force_rate", "type = \"force_rate\"\nmax_rate = 4000.0\ncontacts = [\"right_foot\"]".into(), Box::new(rate)),
        ("cop", "type = \"cop\"\ncontact = \"right_foot\"\ntarget = [0.01, -0.1, 0.0]".into(), Box::new(tk::CopTask::new("t", "right_foot", Vector3::new(0.01, -0.1, 0.0)))),
        ("normal_force", "type = \"normal_force\"\ncontact = \"left_foot\"\ntarget = 250.0".into(), Box::new(tk::NormalForceShare::new("t", "left_foot", 250.0))),
        ("self_collision", "type = \"self_collision\"\nmin_distance = 0.005\ninfluence = 0.3\nkp = 200.0\ndamping_ratio = 1.5\nhops = 2\nmax_rows = 12\nexclude = [[\"LLEG_*\", \"RLEG_*\"]]".into(), Box::new(sc)),
    ]
}

fn parse(toml_body: &str) -> TaskSpec {
    let text = format!("name = \"t\"\n{}", toml_body.lines().map(str::trim).collect::<Vec<_>>().join("\n"));
    toml::from_str(&text).unwrap_or_else(|e| panic!("{text}\n{e}"))
}

/// A controller on both feet with `task` at level 1 above a posture, solved twice (so that the
/// force-rate task has a previous tick) at the compared state.
fn solved(m: &Arc<Model>, q: &[f64], v: &[f64], task: Box<dyn Task>) -> Controller {
    let mut c = Controller::new(m.clone(), ControllerOptions::default());
    soles(&mut c, 0.24, 0.136, Friction::Pyramid { mu: 0.7, generators: 4 });
    c.push_task(task, 1).unwrap();
    c.push_task(Box::new(tk::Posture::new("posture", m.actuated_joint_names(), q[7..].to_vec(), vec![1.0; m.nv - 6], vec![2.0; m.nv - 6])), 2).unwrap();
    c.solve(q, v, T0 + 0.2).unwrap();
    c.solve(q, v, T0 + 0.2).unwrap();
    c
}

fn assert_same_rows(kind: &str, a: &Controller, b: &Controller) {
    let (ha, hb) = (a.last_hierarchy(), b.last_hierarchy());
    assert_eq!(ha.num_levels(), hb.num_levels(), "{kind}: levels");
    let n = ha.n();
    for (k, (la, lb)) in ha.levels().iter().zip(hb.levels()).enumerate() {
        assert_eq!(la.rows(), lb.rows(), "{kind}: level {k} rows");
        for i in 0..la.rows() {
            assert_eq!(la.row(i)[..n], lb.row(i)[..n], "{kind}: level {k} row {i}");
        }
        assert_eq!(la.lo(), lb.lo(), "{kind}: level {k} lower bounds");
        assert_eq!(la.hi(), lb.hi(), "{kind}: level {k} upper bounds");
    }
    assert_eq!(a.output().qdd, b.output().qdd, "{kind}: q̈");
}

#[test]
fn every_task_type_in_toml_builds_the_rows_of_the_rust_builders() {
    let m = hrp2c();
    let (q0, q, v) = states(&m);
    let cases = cases(&m, &q0);
    let mut covered: Vec<&str> = cases.iter().map(|c| c.0).collect();
    covered.dedup(); // a type may have several cases (the capture point's `point = "com"`)
    assert_eq!(covered, TASK_TYPES, "every task type has a case, in the enum's order");
    for (kind, body, builder) in cases {
        let spec = parse(&body);
        assert_eq!(spec.type_name(), kind);
        let from_spec = spec.build(&m, Some(Start { q: &q0, t: T0 })).unwrap_or_else(|e| panic!("{kind}: {e}"));
        let (a, b) = (solved(&m, &q, &v, from_spec), solved(&m, &q, &v, builder));
        let rows = a.last_hierarchy().total_rows();
        assert!(rows > 0, "{kind}: no rows");
        assert_same_rows(kind, &a, &b);
    }
}

#[test]
fn a_spec_survives_a_toml_round_trip() {
    let m = hrp2c();
    let (q0, _, _) = states(&m);
    for (kind, body, _) in cases(&m, &q0) {
        let spec = parse(&body);
        let text = toml::to_string(&spec).unwrap();
        let back: TaskSpec = toml::from_str(&text).unwrap_or_else(|e| panic!("{kind}: {text}\n{e}"));
        assert_eq!(back, spec, "{kind}");
    }
}

#[test]
fn misspelled_fields_and_types_are_errors_naming_them() {
    let e = toml::from_str::<TaskSpec>("name = \"t\"\ntype = \"com\"\nkpp = 3.0").unwrap_err();
    assert!(e.message().contains("unknown field `kpp`"), "{e}");
    let e = toml::from_str::<TaskSpec>("name = \"t\"\ntype = \"comm\"").unwrap_err();
    assert!(e.message().contains("unknown variant `comm`"), "{e}");
    let e = toml::from_str::<TaskSpec>("name = \"t\"\ntype = \"se3\"").unwrap_err();
    assert!(e.message().contains("missing field `frame`"), "{e}");
}

#[test]
fn invalid_values_name_the_field() {
    let m = hrp2c();
    let q0 = hrp2c_standing(&m);
    let start = Some(Start { q: &q0, t: 0.0 });
    for (body, field) in [
        ("type = \"com\"\nkp = -1.0", "kp"),
        ("type = \"se3\"\nframe = \"r_gripper\"\nmask = [\"x\", \"w\"]", "mask"),
        ("type = \"se3\"\nframe = \"r_gripper\"\nmask = []", "mask"),
        ("type = \"se3\"\nframe = \"r_gripper\"\nduration = 0.0", "duration"),
        ("type = \"se3\"\nframe = \"r_gripper\"\nrotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]", "rotation"),
        ("type = \"joint_position_limits\"\nmargin = -0.1", "margin"),
        ("type = \"force_rate\"\nmax_rate = 0.0", "max_rate"),
        ("type = \"gaze\"\nframe = \"head_camera\"", "point"),
        ("type = \"capture_point\"\nlo = [0.1, 0.0]\nhi = [0.0, 0.1]", "hi"),
        ("type = \"posture\"\njoints = [\"NOPE_*\"]", "joints"),
        ("type = \"posture\"\ntarget = [0.0, 1.0]", "target"),
        ("type = \"posture\"\nkp = [1.0, 2.0]", "kp"),
    ] {
        match parse(body).build(&m, start) {
            Err(TaskError::InvalidField { field: f, .. }) => assert_eq!(f, field, "{body}"),
            Err(e) => panic!("{body}: {e}"),
            Ok(_) => panic!("{body}: accepted"),
        }
    }
    let e = parse("type = \"se3\"\nframe = \"no_such_frame\"").build(&m, start).err().unwrap();
    assert_eq!(e, TaskError::UnknownFrame("no_such_frame".into()));
}

#[test]
fn a_target_relative_to_the_start_needs_the_start_state() {
    let m = hrp2c();
    let spec = parse("type = \"se3\"\nframe = \"r_gripper\"\noffset = [0.0, 0.0, 0.1]");
    assert!(spec.needs_start());
    let e = spec.build(&m, None).err().unwrap();
    assert!(e.to_string().contains("start state"), "{e}");
    // An absolute target needs none.
    let abs = parse("type = \"se3\"\nframe = \"r_gripper\"\nposition = [0.3, -0.2, 0.9]\nrpy = [0.0, 0.0, 0.0]");
    assert!(!abs.needs_start());
    abs.build(&m, None).unwrap();
}
