//! Capture-point stepping (§4.5, Fig. 4.39–4.41): hrp2c's right hand reaches for a ball beyond
//! arm's reach, with a fast initial arm motion, in three runs judged on the plant (the native
//! simulator's state and contact forces):
//!
//! 1. no CoM or capture-point control (`scenarios/cp_reach_free.toml`): the robot falls;
//! 2. the CoM bounded by the support polygon (`cp_reach_com.toml`): no fall, the hand stops short;
//! 3. the capture point bounded by the extended polygon, one step (`cp_reach_step.toml`): the hand
//!    reaches the ball within 2 cm, no fall, the stance sole does not slip, the plant never
//!    pulls; the step lifts off when the CP leaves the real support polygon, before the CoM does.
mod common;
use common::*;

#[test]
fn without_balance_control_the_robot_falls() {
    let s = run_file("scenarios/cp_reach_free.toml");
    assert!(!check(&s, "did not fall").passed, "{}", s.report());
    assert!(s.min_base_height < 0.6 && s.failure.is_some(), "{}", s.report());
}

#[test]
fn a_bounded_com_stops_short_of_the_ball() {
    let s = run_file("scenarios/cp_reach_com.toml");
    assert!(s.failure.is_none(), "{}", s.report());
    for c in ["did not fall", "slip of l_sole", "slip of r_sole"] {
        assert!(check(&s, c).passed, "{}", s.report());
    }
    let e = s.final_task_error["hand"];
    assert!(e > 0.05, "hand error {e:.3} m\n{}", s.report());
}

#[test]
fn the_capture_point_step_reaches_the_ball() {
    let s = run_file("scenarios/cp_reach_step.toml");
    assert!(s.passed(), "{}", s.report());
    assert!(s.final_task_error["hand"] < 0.02, "{}", s.report());
    let st = s.stepping.as_ref().expect("a step report");
    let (exit, lift, land) = (st.t_cp_exit.unwrap(), st.t_lift.unwrap(), st.t_land.unwrap());
    assert!(exit <= lift && lift < st.t_stage2.unwrap() && st.t_stage2.unwrap() < land, "{}", s.report());
    // The step starts when the CP leaves the real support polygon, before the CoM does.
    assert!(st.t_com_exit.is_none_or(|t| lift < t), "{}", s.report());
    // At touchdown the new support polygon contains the CP, which stays in it to the end.
    assert!(st.cp_margin_at_land.unwrap() >= 0.0 && st.t_cp_inside_new == Some(land), "{}", s.report());
    assert_eq!(st.foot.as_deref(), Some("right_foot"), "{}", s.report());
    // The plant never pulls (unilateral contact forces).
    assert!(s.min_sensed_normal_force.unwrap() >= -1e-6, "{}", s.report());
}

/// Bad `[stepping]` input is an error naming the line: a task that is not a capture point, a foot
/// that is not a rectangle contact, a negative reach.
#[test]
fn bad_stepping_sections_are_errors_with_lines() {
    let text = std::fs::read_to_string(root().join("scenarios/cp_reach_step.toml")).unwrap().replace("../robots/", "robots/").replace("../crates/", "crates/");
    for (from, to, needle) in [
        ("capture_point = \"balance\"", "capture_point = \"com_height\"", "is not a capture_point task"),
        ("feet = [\"right_foot\", \"left_foot\"]", "feet = [\"right_foot\", \"hand\"]", "is not an active rectangle contact"),
        ("reach = [0.40, 0.10]", "reach = [-0.40, 0.10]", "stepping.reach"),
    ] {
        let bad = text.replace(from, to);
        assert_ne!(bad, text, "{from}");
        let e = load(&bad).err().unwrap_or_else(|| panic!("{to}: accepted"));
        assert!(e.to_string().contains(needle), "{to}: {e}");
        assert!(line_of(&e) >= line_containing(&bad, "[stepping]"), "{to}: {e}");
    }
}
