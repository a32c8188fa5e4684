//! The ladder on Romeo (example-robot-data's romeo.urdf, nv = 61, 40.5 kg; the thesis's ladder
//! robot, §4.1.2), `scenarios/ladder_romeo.toml` (built by `py/examples/ladder_romeo.py` from
//! `ladder.py`'s sequence), closed loop in the native simulator with torque control.
//!
//! It does not climb: the full timeline runs to t = 10.09 s, 12 of its 58 steps (both hands on
//! rung 2), with an unplanned contact of the right knee on rung 0 (531 N at 6.32 s) while the
//! left hand is raised, and diverges when the left hand's contact is added (the plant 175 N
//! above the controller). What bounds it: Romeo's wrists (yaw 0.862 N·m, pitch 0.6 N·m of
//! effort) let a hand lying on a rung 7.5 cm ahead of its wrist carry about 11.5 N; the
//! right wrist's yaw sits on its torque limit for as long as its hand is on the rung.
//!
//! This test runs its first 6 s (shortened for CI): the right hand is raised, placed on rung 2
//! and its contact added with the hand carrying load, without a fall, within the joint
//! limits, with normal forces ≥ 0 and no contact force jumping by more than 1 %·m·g per tick.
mod common;
use common::*;
use osid_scenario::SessionOptions;

#[test]
fn romeo_puts_its_right_hand_on_the_ladder() {
    let opts = SessionOptions { duration: Some(6.0), ..Default::default() };
    let s = run_file_with("scenarios/ladder_romeo.toml", opts);
    let report = s.report();
    assert!(s.failure.is_none(), "{report}");
    // Steps 1-7: raise the right hand, pre-grasp, wait, grasp, contact added on rung 2, raise
    // the left hand.
    assert!(s.steps_fired >= 7, "{} steps\n{report}", s.steps_fired);
    for name in ["did not fall", "joint limits respected", "normal forces ≥ 0", "no contact force jump"] {
        let c = check(&s, name);
        assert!(c.passed, "{name}: {}\n{report}", c.detail);
    }
    // The right hand lies on rung 2 with load (about 20 N at 6 s): Romeo's wrists bound it.
    let plant = s.final_contact_fz.get("r_gripper").copied().unwrap_or(0.0);
    assert!(plant >= 10.0, "r_gripper carries {plant} N\n{report}");
    for (body, fz) in &s.final_contact_fz {
        eprintln!("final {body}: {fz:.1} N");
    }
}
