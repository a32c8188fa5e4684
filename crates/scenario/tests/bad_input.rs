//! Scenario files with mistakes give errors that name the line (and nothing panics).
mod common;
use common::*;
use osid_scenario::{ScenarioError, Session, SessionOptions};

const BASE: &str = r#"duration = 0.02
[robot]
urdf = "robots/hrp2c/hrp2c.urdf"
[[contacts]]
name = "right_foot"
frame = "r_sole"
size = [0.24, 0.136]
[[tasks]]
name = "com"
type = "com"
level = 0
"#;

#[test]
fn base_scenario_loads() {
    let s = load(BASE).unwrap();
    assert_eq!(s.ticks(), 20);
}

#[test]
fn typo_in_task_type_names_the_line() {
    let text = format!("{BASE}[[tasks]]\nname = \"hand\"\ntype = \"se4\"\nlevel = 1\nframe = \"r_gripper\"\n");
    let e = load(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "se4"), "{e}");
    assert!(e.to_string().contains("unknown task type `se4`"), "{e}");
    assert!(e.to_string().starts_with("test.toml:"), "{e}");
}

#[test]
fn unknown_frame_names_the_line() {
    let text = format!("{BASE}[[tasks]]\nname = \"hand\"\ntype = \"se3\"\nlevel = 1\nframe = \"r_griper\"\n");
    let e = load(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "r_griper"), "{e}");
    assert!(e.to_string().contains("unknown frame `r_griper`"), "{e}");
    // A near name is suggested.
    assert!(e.to_string().contains("r_gripper"), "{e}");
}

#[test]
fn unknown_frame_in_a_contact_and_in_a_later_step() {
    let text = BASE.replace("frame = \"r_sole\"", "frame = \"r_soul\"");
    let e = load(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "r_soul"), "{e}");
    let text = format!(
        "{BASE}[[timeline]]\nat = 0.01\nadd_task = [ {{ name = \"g\", type = \"gaze\", level = 2, frame = \"head_camera\", follow = \"nowhere\" }} ]\n"
    );
    let e = load(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "nowhere"), "{e}");
}

#[test]
fn time_out_of_range_names_the_line() {
    let text = format!("{BASE}[[timeline]]\nat = 5.0\nphase = \"late\"\n");
    let e = parse(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "at = 5.0"), "{e}");
    assert!(e.to_string().contains("out of range"), "{e}");
    let text = format!("{BASE}[[timeline]]\nafter = -1.0\n");
    let e = parse(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "after = -1.0"), "{e}");
}

#[test]
fn unknown_field_is_a_parse_error_with_its_line() {
    let text = format!("{BASE}[[tasks]]\nname = \"p\"\ntype = \"posture\"\nlevel = 2\nkpp = 3.0\n");
    let e = parse(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "kpp"), "{e}");
    assert!(matches!(e, ScenarioError::Parse { .. }));
}

#[test]
fn references_to_undeclared_things() {
    let text = format!("{BASE}[[timeline]]\nat = 0.01\nremove_contact = [\"left_foot\"]\n");
    let e = parse(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "remove_contact"), "{e}");
    let text = format!("{BASE}[[timeline]]\nwhen = {{ task = \"hand\", error_below = 0.01 }}\n");
    let e = parse(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "when"), "{e}");
    let text = format!("{BASE}[[tasks]]\nname = \"com\"\ntype = \"posture\"\nlevel = 1\n");
    let e = parse(&text).err().unwrap();
    assert!(e.to_string().contains("duplicate task name"), "{e}");
}

#[test]
fn bad_values() {
    for (from, to, needle) in [
        ("duration = 0.02", "duration = -1.0", "duration"),
        ("level = 0", "level = 0\nmask = [\"q\"]", "mask"),
        ("urdf = \"robots/hrp2c/hrp2c.urdf\"", "urdf = \"robots/none.urdf\"", "urdf"),
    ] {
        let text = BASE.replace(from, to);
        let e = load(&text).err().unwrap_or_else(|| panic!("{to} accepted"));
        assert_eq!(line_of(&e), line_containing(&text, needle), "{e}");
    }
    // An initial joint value outside the limits, and an unknown joint.
    let text = format!("{BASE}[initial]\njoints = {{ RARM_JOINT3 = 1.0 }}\n");
    let e = load(&text).err().unwrap();
    assert!(e.to_string().contains("outside its limits"), "{e}");
    let text = format!("{BASE}[initial]\njoints = {{ RARM_JOINT9 = 0.1 }}\n");
    let e = load(&text).err().unwrap();
    assert!(e.to_string().contains("unknown joint `RARM_JOINT9`"), "{e}");
    // A force_rate task needs a positive max_rate (at the line of the type when it is missing,
    // of the value otherwise), and only it takes one.
    for (rate, needle, at) in [
        ("", "missing field `max_rate`", "\"force_rate\""),
        ("max_rate = 0.0\n", "field `max_rate`: must be a positive number", "max_rate"),
        ("max_rate = -5.0\n", "field `max_rate`: must be a positive number", "max_rate"),
    ] {
        let text = format!("{BASE}[[tasks]]\nname = \"rate\"\ntype = \"force_rate\"\nlevel = 1\n{rate}");
        let e = load(&text).err().unwrap_or_else(|| panic!("force_rate with `{rate}` accepted"));
        assert_eq!(line_of(&e), line_containing(&text, at), "{e}");
        assert!(e.to_string().contains(needle), "{e}");
    }
    let text = BASE.replace("level = 0", "level = 0\nmax_rate = 100.0");
    let e = load(&text).err().unwrap();
    assert!(e.to_string().contains("unknown field `max_rate`"), "{e}");
    assert_eq!(line_of(&e), line_containing(&text, "max_rate"), "{e}");
    let ok = format!("{BASE}[[tasks]]\nname = \"rate\"\ntype = \"force_rate\"\nlevel = 1\nmax_rate = 4000.0\n");
    load(&ok).unwrap();
    // Its `contacts` must be declared contacts, and only it takes them.
    load(&format!("{ok}contacts = [\"right_foot\"]\n")).unwrap();
    let bad = format!("{ok}contacts = [\"right_foot\", \"left_hand\"]\n");
    let e = load(&bad).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&bad, "contacts = ["), "{e}");
    assert!(e.to_string().contains("force_rate: unknown contact `left_hand`"), "{e}");
    let e = load(&BASE.replace("level = 0", "level = 0\ncontacts = [\"right_foot\"]")).err().unwrap();
    assert!(e.to_string().contains("unknown field `contacts`"), "{e}");
}

#[test]
fn malformed_toml_is_an_error_with_a_line() {
    let text = format!("{BASE}[[tasks]\nname = 1\n");
    let e = parse(&text).err().unwrap();
    assert_eq!(line_of(&e), BASE.lines().count() + 1, "{e}");
}

#[test]
fn existing_output_is_not_overwritten_without_force() {
    let dir = std::env::temp_dir().join(format!("osid-scn-exists-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run.mcap");
    std::fs::write(&out, b"precious").unwrap();
    let opts = SessionOptions { out: Some(out.clone()), ..Default::default() };
    let e = Session::new(parse(BASE).unwrap(), opts).err().unwrap();
    assert!(e.to_string().contains("exists"), "{e}");
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    let opts = SessionOptions { out: Some(out.clone()), force: true, ..Default::default() };
    let s = Session::new(parse(BASE).unwrap(), opts).unwrap().run(|_| {}).unwrap();
    assert_eq!(s.ticks, 20);
    assert_ne!(std::fs::read(&out).unwrap(), b"precious");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn impossible_reach_reports_the_infeasible_task_by_name() {
    // A target 3 m in front: the hand task cannot converge; the step times out and the report
    // names the hand task and its slack (not a silent fall).
    let text = r#"duration = 1.0
[robot]
urdf = "robots/hrp2c/hrp2c.urdf"
[initial]
joints = { RLEG_JOINT2 = -0.2, RLEG_JOINT3 = 0.4, RLEG_JOINT4 = -0.2, LLEG_JOINT2 = -0.2, LLEG_JOINT3 = 0.4, LLEG_JOINT4 = -0.2, RARM_JOINT3 = -0.5 }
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
name = "vlimits"
type = "joint_velocity_limits"
level = 1
[[tasks]]
name = "com"
type = "com"
level = 2
[[tasks]]
name = "hand"
type = "se3"
level = 3
frame = "r_gripper"
position = [3.0, -0.25, 1.0]
mask = ["x", "y", "z"]
[[tasks]]
name = "posture"
type = "posture"
level = 4
[[timeline]]
when = { task = "hand", error_below = 0.01 }
timeout = 0.6
"#;
    let s = load(text).unwrap().run(|_| {}).unwrap();
    assert!(!s.passed());
    let f = s.failure.clone().unwrap();
    assert!(f.contains("timed out") && f.contains("task `hand`") && f.contains("slack norm"), "{f}");
    assert!(f.contains(&format!("test.toml:{}", line_containing(text, "when ="))), "{f}");
    assert!(s.infeasible.iter().any(|(n, _, sl)| n == "hand" && *sl > 0.1), "{:?}", s.infeasible);
    assert!(s.min_base_height > 0.6, "did not fall: {}", s.min_base_height);
}

#[test]
fn non_positive_solver_tolerance_names_the_line() {
    let text = format!("{BASE}[controller]\nhqp_tol_mult = -1e-9\n");
    let e = load(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "hqp_tol_mult"), "{e}");
    assert!(e.to_string().contains("hqp_tol_mult: must be finite and > 0"), "{e}");
    // A valid override loads.
    load(&format!("{BASE}[controller]\nhqp_tol_feas = 1e-10\nhqp_tol_mult = 1e-9\n")).unwrap();
}

#[test]
fn unknown_damping_anchor_names_the_line() {
    let text = format!("{BASE}[controller]\nlevel_damping = {{ 0 = 0.01 }}\ndamping_anchor = \"origin\"\n");
    let e = load(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "damping_anchor"), "{e}");
    assert!(e.to_string().contains("damping_anchor: `origin` is not one of `start`, `reference`"), "{e}");
    for a in ["start", "reference"] {
        load(&format!("{BASE}[controller]\nlevel_damping = {{ 0 = 0.01 }}\ndamping_anchor = \"{a}\"\n")).unwrap();
    }
}

#[test]
fn map_warm_start_is_a_bool() {
    let text = format!("{BASE}[controller]\nmap_warm_start = \"yes\"\n");
    let e = load(&text).err().unwrap();
    assert_eq!(line_of(&e), line_containing(&text, "map_warm_start"), "{e}");
    for (v, expect) in [("false", false), ("true", true)] {
        let s = load(&format!("{BASE}[controller]\nmap_warm_start = {v}\n")).unwrap();
        assert_eq!(s.controller().options.map_warm_start, expect);
    }
    assert!(load(BASE).unwrap().controller().options.map_warm_start);
}

#[test]
fn choices_have_one_spelling_and_a_bad_one_names_the_line() {
    for (section, field, bad, expected) in [
        ("controller", "formulation", "reduced_explicit", "formulation: `reduced_explicit` is not one of `reduced`, `full`, `reduced_explicit_force`"),
        ("sim", "backend", "mujoco", "backend: `mujoco` is not one of `native`, `rapier`, `external`"),
        ("sim", "mode", "position", "mode: `position` is not one of `torque`, `kinematic`"),
    ] {
        let text = format!("{BASE}[{section}]\n{field} = \"{bad}\"\n");
        let e = load(&text).err().unwrap();
        assert_eq!(line_of(&e), line_containing(&text, bad), "{e}");
        assert!(e.to_string().contains(expected), "{e}");
    }
    for f in ["reduced", "full", "reduced_explicit_force"] {
        load(&format!("{BASE}[controller]\nformulation = \"{f}\"\n")).unwrap();
    }
    // The session options' overrides take the same names.
    let opts = SessionOptions { backend: Some("mujoco".into()), ..Default::default() };
    let e = Session::new(parse(BASE).unwrap(), opts).err().unwrap();
    assert!(e.to_string().contains("backend: `mujoco` is not one of"), "{e}");
}
