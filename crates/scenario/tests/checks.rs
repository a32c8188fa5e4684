//! The scenario fields and end-of-run checks added for the armchair case study: smooth target
//! changes (`set_target` with `duration`, gaze turns), the joint-limit `margin` / `preview`, and
//! the checks `final_frame`, `load_sharing`, `com_in_support` and `max_unplanned_force`. Bad
//! values are reported at their line.
mod common;
use common::*;
use nalgebra::Vector3;
use osid_rbd::SE3;
use osid_scenario::build::{min_jerk_point, min_jerk_pose, rpy_matrix};
use osid_scenario::Session;

/// hrp2c standing on both feet (flat floor), limits, CoM and posture.
const STAND: &str = r#"duration = 0.1
[robot]
urdf = "robots/hrp2c/hrp2c.urdf"
[initial]
base_position = [0.0, 0.0, 0.705]
joints = { RLEG_JOINT2 = -0.2, RLEG_JOINT3 = 0.4, RLEG_JOINT4 = -0.2, LLEG_JOINT2 = -0.2, LLEG_JOINT3 = 0.4, LLEG_JOINT4 = -0.2 }
[[contacts]]
name = "right_foot"
frame = "r_sole"
size = [0.24, 0.136]
mu = 0.7
[[contacts]]
name = "left_foot"
frame = "l_sole"
size = [0.24, 0.136]
mu = 0.7
[[tasks]]
name = "limits"
type = "joint_position_limits"
level = 0
margin = 0.01
preview = 0.1
[[tasks]]
name = "com"
type = "com"
level = 1
[[tasks]]
name = "posture"
type = "posture"
level = 2
"#;

/// The error of `text` names the line holding `needle` and contains `msg`.
fn assert_error_at(text: &str, needle: &str, msg: &str) {
    let e = load(text).err().unwrap_or_else(|| panic!("expected an error for `{needle}`"));
    assert_eq!(line_of(&e), line_containing(text, needle), "{e}");
    assert!(e.to_string().contains(msg), "{e}");
}

#[test]
fn standing_passes_the_new_checks() {
    let text = format!(
        "{STAND}[checks]\nload_sharing = {{ min_contacts = 2, min_share = 0.4, window = 0.05 }}\ncom_in_support = {{ margin = 0.02 }}\nmax_unplanned_force = 1.0\n[[checks.final_frame]]\nframe = \"r_sole\"\nz = 0.0\ntol = 0.001\nxy_lo = [-0.1, -0.2]\nxy_hi = [0.1, 0.0]\nmin_force = 200.0\n"
    );
    let s = run(&text);
    assert!(s.passed(), "{}", s.report());
    let shares: f64 = s.load_share.values().sum();
    assert!((shares - 1.0).abs() < 0.01, "{:?}", s.load_share);
    assert!(s.load_share.values().all(|v| (v - 0.5).abs() < 0.05), "{:?}", s.load_share);
    assert!(s.min_com_support_margin.unwrap() > 0.05, "{:?}", s.min_com_support_margin);
    assert_eq!(s.com_left_support_at, None);
    assert_eq!(s.max_unplanned_force, 0.0);
    let (p, fz) = s.final_frames["r_sole"];
    assert!(p[2].abs() < 1e-3 && (fz - 0.5 * 58.0 * 9.81).abs() < 15.0, "{p:?} {fz}");
    for name in ["r_sole at the end", "weight shared at the end", "CoM in the support polygon", "no unplanned contact"] {
        assert!(s.checks.iter().any(|c| c.name == name && c.passed), "{name}: {}", s.report());
    }
}

#[test]
fn failed_new_checks_are_reported() {
    // The sole is not 5 cm up, one contact cannot carry 90 % while standing on two, and a 40 cm
    // margin is more than a foot is wide.
    let text = format!(
        "{STAND}[checks]\nload_sharing = {{ min_contacts = 1, min_share = 0.9 }}\ncom_in_support = {{ contacts = [\"right_foot\"], margin = 0.0 }}\n[[checks.final_frame]]\nframe = \"r_sole\"\nz = 0.05\n"
    );
    let s = run(&text);
    assert!(!s.passed());
    let failed: Vec<_> = s.checks.iter().filter(|c| !c.passed).map(|c| c.name.as_str()).collect();
    assert_eq!(failed, ["r_sole at the end", "weight shared at the end", "CoM in the support polygon"], "{}", s.report());
    // Over the right foot only, the CoM (between the feet) is outside from the first tick.
    assert_eq!(s.com_left_support_at, Some(0.0));
    assert!(s.min_com_support_margin.unwrap() < -0.005);
}

#[test]
fn new_fields_report_their_line() {
    let checks = |body: &str| format!("{STAND}[checks]\n{body}\n");
    assert_error_at(&checks("load_sharing = { min_contacts = 2, min_share = 0.1, contacts = [\"right_fot\"] }"), "right_fot", "unknown contact `right_fot`");
    assert_error_at(&checks("load_sharing = { min_contacts = 3, min_share = 0.1 }"), "min_contacts = 3", "only 2 contacts");
    assert_error_at(&checks("load_sharing = { min_contacts = 1, min_share = 1.5 }"), "min_share = 1.5", "0 < min_share ≤ 1");
    assert_error_at(&checks("com_in_support = { contacts = [\"hand\"] }"), "\"hand\"", "unknown contact `hand`");
    assert_error_at(&checks("max_unplanned_force = -1.0"), "max_unplanned", "must be ≥ 0");
    assert_error_at(&checks("[[checks.final_frame]]\nframe = \"r_sol\"\nz = 0.0"), "\"r_sol\"", "unknown frame `r_sol`");
    assert_error_at(&checks("[[checks.final_frame]]\nframe = \"waist\"\nz = 0.0\ntol = -0.01"), "tol = -0.01", "tol must be positive");
    assert_error_at(&checks("[[checks.final_frame]]\nframe = \"waist\"\nz = 0.0\nxy_lo = [0.0, 0.0]"), "frame = \"waist\"", "both `xy_lo` and `xy_hi`");
    assert_error_at(&checks("[[checks.final_frame]]\nframe = \"waist\"\nz = 0.0\nbogus = 1"), "bogus", "unknown field `bogus`");
    // Task fields.
    let task = |body: &str| format!("{STAND}[[tasks]]\nname = \"extra\"\n{body}\n");
    assert_error_at(&task("type = \"torque_regularization\"\nlevel = 3\nmargin = 0.1"), "margin = 0.1", "unknown field `margin`");
    assert_error_at(&task("type=\"joint_position_limits\"\nlevel = 3\npreview = 0.0"), "preview = 0.0", "field `preview`: must be a positive");
    assert_error_at(&task("type = \"gaze\"\nlevel = 3\nframe = \"head_camera\"\nfollow = \"r_gripper\"\nduration = 1.0"), "duration = 1.0", "moves a `point` target");
    // A timeline `set_target` duration.
    let step = format!("{STAND}[[timeline]]\nat = 0.01\nset_target = [{{ task = \"com\", offset = [0.0, 0.0, -0.01], duration = -1.0 }}]\n");
    assert_error_at(&step, "duration = -1.0", "duration must be a positive");
    let step = format!("{STAND}[[timeline]]\nat = 0.01\nset_target = [{{ task = \"posture\", duration = 1.0 }}]\n");
    let e = load(&step).unwrap().run(|_| {}).expect_err("posture has no settable target");
    assert_eq!(line_of(&e), line_containing(&step, "task = \"posture\""), "{e}");
}

/// `set_target` with `duration`: the CoM reference moves along a minimum-jerk line, so the task's
/// error stays small (a step of the same size would give a 1 cm error on the first tick).
#[test]
fn smooth_com_target() {
    let text = format!("{STAND}[[timeline]]\nat = 0.01\nset_target = [{{ task = \"com\", offset = [0.0, 0.0, -0.01], duration = 0.3 }}]\n")
        .replace("duration = 0.1\n", "duration = 0.35\n");
    let mut session = load(&text).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..session.ticks() {
        assert!(session.step().unwrap());
        let e = session.controller().output().tasks.iter().find(|r| r.name == "com").map(|r| r.error.iter().map(|x| x * x).sum::<f64>().sqrt());
        worst = worst.max(e.unwrap_or(0.0));
    }
    assert!(worst < 2e-3, "CoM error {worst}");
    let s = session.finish().unwrap();
    assert!(s.passed(), "{}", s.report());
}

/// A gaze added with `point` and `duration` starts with zero image error (its target starts on
/// the optical axis) and ends on the point.
#[test]
fn gaze_turns_smoothly_to_its_point() {
    let point = [1.0, 0.6, 0.6];
    let text = format!(
        "{STAND}[[timeline]]\nat = 0.0\nadd_task = [{{ name = \"gaze\", type = \"gaze\", level = 1, frame = \"head_camera\", point = {point:?}, kp = 10.0, duration = 0.05 }}]\n"
    );
    let mut session = load(&text).unwrap();
    session.step().unwrap();
    let err = |s: &Session| s.controller().output().tasks.iter().find(|r| r.name == "gaze").unwrap().error.clone();
    let e0 = err(&session);
    assert!(e0.iter().all(|x| x.abs() < 1e-9), "{e0:?}");
    for _ in 1..session.ticks() {
        assert!(session.step().unwrap());
    }
    // At the end the task looks at the requested point itself.
    let task = session.controller_mut().task_mut("gaze").unwrap();
    let g = task.as_any_mut().unwrap().downcast_mut::<osid_tasks::tasks::Gaze>().unwrap();
    assert!((g.target_point - Vector3::from(point)).norm() < 1e-12, "{:?}", g.target_point);
}

#[test]
fn min_jerk_pose_is_consistent() {
    let from = SE3::new(rpy_matrix([0.3, -0.2, 0.1]), Vector3::new(0.1, 0.2, 0.3));
    let to = SE3::new(rpy_matrix([3.0, 0.1, -1.0]), Vector3::new(-0.2, 0.4, 0.9));
    let (t0, d) = (1.0, 2.0);
    let r = min_jerk_pose(from, to, t0, d);
    let a = r.sample(t0 - 0.5);
    assert!((a.pos.translation - from.translation).norm() < 1e-15 && (a.pos.rotation - from.rotation).norm() < 1e-12);
    assert!(a.vel.linear.norm() + a.vel.angular.norm() + a.acc.linear.norm() + a.acc.angular.norm() == 0.0);
    let b = r.sample(t0 + d + 0.1);
    assert!((b.pos.translation - to.translation).norm() < 1e-15 && (b.pos.rotation - to.rotation).norm() < 1e-12);
    // Velocities and accelerations are the derivatives (central differences), world axes.
    let h = 1e-5;
    for t in [1.3, 1.9, 2.6] {
        let (m, p, c) = (r.sample(t - h), r.sample(t + h), r.sample(t));
        let v = (p.pos.translation - m.pos.translation) / (2.0 * h);
        let w = osid_rbd::spatial::log3(&(p.pos.rotation * m.pos.rotation.transpose())) / (2.0 * h);
        assert!((v - c.vel.linear).norm() < 1e-8, "{v} {}", c.vel.linear);
        assert!((w - c.vel.angular).norm() < 1e-8, "{w} {}", c.vel.angular);
        let acc = (p.vel.linear - m.vel.linear) / (2.0 * h);
        let alpha = (p.vel.angular - m.vel.angular) / (2.0 * h);
        assert!((acc - c.acc.linear).norm() < 1e-6 && (alpha - c.acc.angular).norm() < 1e-6);
        // A rotation matrix all along.
        assert!((c.pos.rotation * c.pos.rotation.transpose() - nalgebra::Matrix3::identity()).norm() < 1e-12);
    }
    let p = min_jerk_point(Vector3::new(0.0, 0.0, 1.0), Vector3::new(1.0, 2.0, 0.0), 0.0, 1.0);
    let mid = p.sample(0.5);
    assert!((mid.pos[0] - 0.5).abs() < 1e-15 && (mid.pos[1] - 1.0).abs() < 1e-15 && (mid.pos[2] - 0.5).abs() < 1e-15);
    assert_eq!(p.sample(1.0).vel.norm(), 0.0);
}

/// A posture `mask` holds only the joints it names (exact names or `PREFIX*`); a pattern that
/// matches no joint is an error at its line.
#[test]
fn posture_joints_select_joints() {
    let text = format!(
        "{STAND}[[tasks]]\nname = \"arms\"\ntype = \"posture\"\nlevel = 2\njoints = [\"LARM_*\", \"RARM_JOINT0\"]\n"
    );
    let mut s = load(&text).unwrap();
    s.step().unwrap();
    let arms = s.controller().output().tasks.iter().find(|r| r.name == "arms").unwrap().error.len();
    assert_eq!(arms, 7 + 1, "7 left-arm joints and RARM_JOINT0");
    let bad = format!("{STAND}[[tasks]]\nname = \"arms\"\ntype = \"posture\"\nlevel = 2\njoints = [\"LARM*\", \"NECK_*\"]\n");
    let e = match load(&bad) {
        Err(e) => e,
        Ok(_) => panic!("a pattern matching no joint must be rejected"),
    };
    assert!(e.to_string().contains("`NECK_*` matches no actuated joint"), "{e}");
    assert_eq!(line_of(&e), line_containing(&bad, "NECK_*"), "{e}");
}

/// `max_force_jump` bounds each contact's per-tick change of total normal force, with a
/// contact added from zero counted as a jump: a contact added without a ramp fails a tight
/// bound, and the check names the contact.
#[test]
fn force_jump_check_names_the_contact() {
    // Lift nothing: remove the left foot with a long ramp, then add it back with none.
    let base = STAND.replace("[[contacts]]\nname = \"left_foot\"\nframe = \"l_sole\"\nsize = [0.24, 0.136]\nmu = 0.7", "[[contacts]]\nname = \"left_foot\"\nframe = \"l_sole\"\nsize = [0.24, 0.136]\nmu = 0.7\nramp = 0.001");
    assert_ne!(base, STAND);
    let text = format!("{base}[checks]\nmax_force_jump = 5.0\n[[timeline]]\nat = 0.02\nremove_contact = [\"left_foot\"]\n[[timeline]]\nat = 0.05\nadd_contact = [\"left_foot\"]\n")
        .replace("duration = 0.1\n", "duration = 0.08\n");
    let s = run(&text);
    let c = s.checks.iter().find(|c| c.name == "no contact force jump").expect("check present");
    assert!(!c.passed, "{}", c.detail);
    assert!(c.detail.contains("left_foot") || c.detail.contains("right_foot"), "{}", c.detail);
    assert!(s.max_force_jump > 5.0, "{}", s.max_force_jump);
    // A smooth stand stays within the bound.
    let quiet = format!("{STAND}[checks]\nmax_force_jump = 5.0\n");
    let s = run(&quiet);
    let c = s.checks.iter().find(|c| c.name == "no contact force jump").unwrap();
    assert!(c.passed, "{}", c.detail);
}

/// `max_contact_transient` compares the plant's sensed normal force on an added contact's body
/// with the controller's: a foot removed from the controller's contacts (ramped to zero, still on
/// the floor) and added back follows the controller's ramp within a few newtons in the rigid
/// native simulator, which a 1 N bound catches, naming the contact; a run that adds no contact
/// has no transient.
#[test]
fn contact_transient_compares_the_plant_with_the_plan() {
    // The removal ramps the foot's force down over its 0.1 s ramp; it is added back after that.
    let text = format!("{STAND}[checks]\nmax_contact_transient = 1.0\n[[timeline]]\nat = 0.02\nremove_contact = [\"left_foot\"]\n[[timeline]]\nat = 0.15\nadd_contact = [\"left_foot\"]\n")
        .replace("duration = 0.1\n", "duration = 0.2\n");
    let s = run(&text);
    let c = s.checks.iter().find(|c| c.name == "soft contact additions").expect("check present");
    assert!(!c.passed && c.detail.contains("on left_foot"), "{}", c.detail);
    assert!((1.0..50.0).contains(&s.max_contact_transient) && s.max_contact_sensed_peak >= s.max_contact_transient, "{}", s.report());
    let s = run(&format!("{STAND}[checks]\nmax_contact_transient = 50.0\n"));
    let c = s.checks.iter().find(|c| c.name == "soft contact additions").unwrap();
    assert!(c.passed && s.contact_transient_at.is_none(), "{}", c.detail);
    assert!(s.min_sensed_normal_force.is_some_and(|f| f >= 0.0), "{:?}", s.min_sensed_normal_force);
}
