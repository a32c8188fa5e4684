//! Standing closed loop with the controller's torques (contacts, limits, CoM, posture) for 10 s
//! of simulated time, in both backends, on hrp2c and TALOS (example-robot-data, installed into
//! the repo's .venv by scripts/test): the robot stays up, the feet stay down and do not slide, and
//! the simulator's total vertical contact force, averaged over the last second, equals m·g
//! within 0.1 %.
mod common;
use common::*;
use osid_scenario::{Scenario, Session, SessionOptions};
use std::path::{Path, PathBuf};

fn erd() -> PathBuf {
    osid_rbd::robot_data::robots_dir_from(&root()).expect("example-robot-data not found (run scripts/test, which installs it into .venv)")
}

const HRP2C: &str = r#"duration = 10.0
[robot]
urdf = "robots/hrp2c/hrp2c.urdf"
[initial]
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
[[tasks]]
name = "com"
type = "com"
level = 1
[[tasks]]
name = "posture"
type = "posture"
level = 2
[checks]
min_base_height = 0.6
always_in_contact = ["r_sole", "l_sole"]
slip_frames = ["r_sole", "l_sole"]
max_slip = 0.01
load_sharing = { min_contacts = 2, min_share = 0.3, window = 1.0 }
"#;

fn talos() -> String {
    let erd = erd();
    format!(
        r#"duration = 10.0
[robot]
urdf = "{urdf}"
package_dirs = ["{pkg}"]
[initial]
joints = {{ arm_left_1_joint = 0.25847, arm_left_2_joint = 0.173046, arm_left_4_joint = -0.525366, arm_left_7_joint = 0.1, arm_right_1_joint = -0.25847, arm_right_2_joint = -0.173046, arm_right_4_joint = -0.525366, arm_right_7_joint = 0.1, leg_left_3_joint = -0.411354, leg_left_4_joint = 0.859395, leg_left_5_joint = -0.448041, leg_right_3_joint = -0.411354, leg_right_4_joint = 0.859395, leg_right_5_joint = -0.448041, torso_2_joint = 0.006761 }}
[[contacts]]
name = "right_foot"
frame = "right_sole_link"
size = [0.2, 0.13]
mu = 0.7
[[contacts]]
name = "left_foot"
frame = "left_sole_link"
size = [0.2, 0.13]
mu = 0.7
[[tasks]]
name = "limits"
type = "joint_position_limits"
level = 0
[[tasks]]
name = "com"
type = "com"
level = 1
[[tasks]]
name = "posture"
type = "posture"
level = 2
[checks]
min_base_height = 0.9
always_in_contact = ["right_sole_link", "left_sole_link"]
slip_frames = ["right_sole_link", "left_sole_link"]
max_slip = 0.01
load_sharing = {{ min_contacts = 2, min_share = 0.3, window = 1.0 }}
"#,
        urdf = erd.join("talos_data/robots/talos_reduced.urdf").display(),
        pkg = erd.join("../..").display()
    )
}

/// `max_slip` (m) overrides the scenario's: rapier's contacts creep under a standing TALOS
/// (about 1.3 mm/s with its default solver: soft contact constraints, 8 PGS iterations), which
/// the native rigid PGS does not (0.01 mm in 10 s).
fn stand(text: &str, backend: &str, max_slip: f64) {
    let text = text.replace("max_slip = 0.01", &format!("max_slip = {max_slip}"));
    let sc = Scenario::from_str(&text, Path::new("standing.toml"), &root()).unwrap();
    let s = Session::new(sc, SessionOptions { backend: Some(backend.into()), ..Default::default() }).unwrap();
    let mass = s.model().total_mass();
    let summary = s.run(|_| {}).unwrap();
    println!("{backend}: {}", summary.report());
    assert_eq!(summary.ticks, 10_000);
    // The simulator's vertical contact forces on the soles, averaged over the last second: at
    // rest, momentum balance gives Σ f_z = m g on average. rapier's per-tick forces oscillate by
    // a few percent (its soft contacts), so a single tick is not a fair test.
    let share: f64 = summary.load_share.values().sum();
    let mg = mass * 9.81;
    println!("{backend}: mean Σ f_z / m g over the last second = {share:.5} (m g = {mg:.2} N)");
    assert_eq!(summary.load_share.len(), 2, "{:?}", summary.load_share);
    assert!((share - 1.0).abs() < 1e-3, "mean Σf_z / m g = {share}");
    assert!(summary.passed(), "{}", summary.report());
}

#[test]
fn hrp2c_stands_native() {
    stand(HRP2C, "native", 0.001);
}

#[test]
fn hrp2c_stands_rapier() {
    stand(HRP2C, "rapier", 0.005);
}

#[test]
fn talos_stands_native() {
    stand(&talos(), "native", 0.001);
}

#[test]
fn talos_stands_rapier() {
    stand(&talos(), "rapier", 0.02);
}

/// A `force_rate` task with `contacts` bounds only those contacts' forces: 3 rows per selected
/// contact (its resultant along the contact frame's n, t₁, t₂), none on the first tick (no
/// previous force yet), each row bounding its component to ± rate·dt around the last tick's.
#[test]
fn force_rate_bounds_only_the_named_contacts() {
    let spec = |contacts: &str| {
        HRP2C.replace("duration = 10.0", "duration = 0.01").replace(
            "[[tasks]]\nname = \"limits\"",
            &format!("[[tasks]]\nname = \"rate\"\ntype = \"force_rate\"\nlevel = 9\nmax_rate = 1000.0\n{contacts}\n[[tasks]]\nname = \"limits\""),
        )
    };
    for (contacts, named) in [("", &["right_foot", "left_foot"][..]), ("contacts = [\"left_foot\"]", &["left_foot"]), ("contacts = [\"right_foot\", \"left_foot\"]", &["right_foot", "left_foot"])] {
        let rows = 3 * named.len();
        let text = spec(contacts);
        assert!(text.contains("type = \"force_rate\""), "the base scenario changed");
        let sc = Scenario::from_str(&text, Path::new("rate.toml"), &root()).unwrap_or_else(|e| panic!("{e}"));
        let mut s = Session::new(sc, SessionOptions::default()).unwrap();
        assert!(s.step().unwrap());
        let lvl = |s: &Session| s.controller().last_hierarchy().levels().iter().find(|l| l.name() == "priority 9").map(|l| l.rows()).unwrap();
        assert_eq!(lvl(&s), 0, "{contacts}: rows on the first tick");
        let prev: Vec<_> = s.controller().output().contacts.iter().map(|c| (c.name.clone(), c.force)).collect();
        assert!(s.step().unwrap());
        let h = s.controller().last_hierarchy();
        let l = h.levels().iter().find(|l| l.name() == "priority 9").unwrap();
        assert_eq!(l.rows(), rows, "{contacts}");
        for i in 0..l.rows() {
            assert!((l.hi()[i] - l.lo()[i] - 2.0).abs() < 1e-9, "{contacts}: row {i} [{}, {}]", l.lo()[i], l.hi()[i]);
        }
        // The hierarchy's bounds are in the decision variable (the formulation's maps shift
        // them); their width is 2 · 1000 N/s · 1 ms, and the solved forces of the named contacts
        // moved by at most 1 N along each axis (the level is feasible: standing still).
        for c in &s.controller().output().contacts {
            if named.contains(&c.name.as_str()) {
                let f0 = prev.iter().find(|(n, _)| *n == c.name).unwrap().1;
                let d = c.force - f0;
                assert!(d.amax() <= 1.0 + 1e-9, "{contacts}: {} moved by {d:?}", c.name);
            }
        }
    }
}

/// `urdf = "example-robot-data:<path under robots/>"` finds the robot in the repository's .venv
/// (where scripts/test installs example-robot-data); a wrong path is an error naming the file.
#[test]
fn a_robot_is_found_by_its_example_robot_data_name() {
    let text = talos().replacen(&format!("urdf = \"{}\"", erd().join("talos_data/robots/talos_reduced.urdf").display()), "urdf = \"example-robot-data:talos_data/robots/talos_reduced.urdf\"", 1);
    let text: String = text.lines().filter(|l| !l.starts_with("package_dirs")).collect::<Vec<_>>().join("\n");
    assert!(text.contains("example-robot-data:"));
    let sc = Scenario::from_str(&text, Path::new("standing.toml"), &root()).unwrap();
    let s = Session::new(sc, SessionOptions::default()).unwrap();
    assert_eq!(s.model().nv, 38);
    let bad = text.replace("talos_reduced.urdf", "talos_nope.urdf");
    let sc = Scenario::from_str(&bad, Path::new("standing.toml"), &root()).unwrap();
    let e = Session::new(sc, SessionOptions::default()).err().expect("an error").to_string();
    assert!(e.contains("talos_nope.urdf") && e.contains("not found"), "{e}");
}
