//! The thesis's armchair case study (§4.1.1) as a closed-loop run in the native simulator,
//! torque control: `scenarios/armchair.toml` must sit hrp2c down with the weight shared over its
//! feet, hands and seat, and `scenarios/armchair_feet_only.toml` (the same motion with the feet as
//! the only contacts) must fail the way the thesis argues, with the CoM leaving the foot support
//! polygon. Both run the full timelines (about 19 s and 18 s of simulated time), without a log.
//! An out-of-reach armrest must end at the hand's wait with the hand task named (issue 7, bad
//! input): the capture-point balance constraint above the hand keeps the robot standing.
mod common;
use common::*;
use osid_scenario::{Scenario, Session, SessionOptions};
use std::time::Instant;

#[test]
fn hrp2c_sits_in_the_armchair() {
    let s = run_file("scenarios/armchair.toml");
    let report = s.report();
    assert!(s.passed(), "{report}");
    assert_eq!(s.steps_fired, s.steps_total, "{report}");
    // The solver converged on every tick (none at its iteration cap).
    assert!(s.iteration_limit_ticks == 0 && s.max_iterations <= 1000, "solver: {} ticks at the cap, max {} iterations\n{report}", s.iteration_limit_ticks, s.max_iterations);
    // Sits with the waist on the seat within 1 cm (seat top 0.42 m), inside the seat, loaded.
    let (p, fz) = s.final_frames["waist"];
    assert!((p[2] - 0.42).abs() <= 0.01, "waist at z = {} m\n{report}", p[2]);
    assert!((-0.48..=-0.12).contains(&p[0]) && p[1].abs() <= 0.15, "waist at {p:?}\n{report}");
    assert!(fz >= 50.0, "seat force {fz} N\n{report}");
    // No fall, no foot slip over 1 cm.
    assert!(s.min_base_height > 0.4, "{report}");
    for f in ["r_sole", "l_sole"] {
        assert!(s.max_slip[f] <= 0.01, "{f} slipped {} m\n{report}", s.max_slip[f]);
    }
    // Normal forces ≥ 0 throughout, joint limits never crossed.
    assert!(s.min_normal_force >= -1e-9, "{report}");
    assert!(s.max_limit_violation <= 1e-6, "{report}");
    // At the end the weight is shared: at least four contacts carry ≥ 5 % of m·g each, and the
    // five shares add up to the weight.
    let carrying = s.load_share.values().filter(|v| **v >= 0.05).count();
    assert!(carrying >= 4, "{:?}\n{report}", s.load_share);
    let total: f64 = s.load_share.values().sum();
    assert!((total - 1.0).abs() < 0.1, "shares add up to {total}\n{report}");
    // Nothing else touched the chair, and the CoM stayed in the support polygon of the contacts.
    assert!(check(&s, "no unplanned contact").passed, "{report}");
    assert!(s.min_com_support_margin.is_some_and(|m| m > 0.0), "{report}");
}

#[test]
fn feet_only_descent_fails() {
    let s = run_file("scenarios/armchair_feet_only.toml");
    let report = s.report();
    assert!(!s.passed(), "the feet-only descent should fail\n{report}");
    // The thesis's argument: the CoM leaves the foot support polygon…
    let com = check(&s, "CoM in the support polygon");
    assert!(!com.passed, "{report}");
    assert!(s.min_com_support_margin.is_some_and(|m| m < -0.05), "{report}");
    let t_out = s.com_left_support_at.expect("the CoM left the support polygon");
    // …during the descent (the sequence before it is the same as in the successful run)…
    assert!(t_out > 12.0, "CoM left the polygon at t = {t_out} s\n{report}");
    // …and the robot falls back into the chair: a body that is not a foot hits it, and the feet
    // slip and lose contact.
    assert!(!check(&s, "no unplanned contact").passed && s.max_unplanned_force > 200.0, "{report}");
    assert!(s.max_slip.values().any(|d| *d > 0.01), "{report}");
    // The end is not silent. The run is chaotic after the CoM leaves the polygon: on some
    // paths the robot falls (base below 0.4 m) and the run stops, and then the failure names
    // what the controller could not do (the tasks infeasible on the last tick, by name and
    // level) before the state leaves any physical range; on others it collapses into the chair
    // (the chest hits it, base ~0.5 m) and the run ends with a foot's contact lost.
    match &s.failure {
        Some(f) => {
            assert!((f.contains("fell") || f.contains("diverged")) && f.contains("infeasible: `"), "{f}");
            assert!(!s.infeasible.is_empty() && s.min_base_height > -1.0, "{report}");
        }
        None => {
            let lost = ["l_sole always in contact", "r_sole always in contact"].iter().any(|n| !check(&s, n).passed);
            assert!(lost, "{report}");
        }
    }
}

#[test]
fn out_of_reach_armrest_reports_the_hand_task_by_name() {
    // Issue 7, bad input: scenarios/armchair.toml with the left pre-grasp pose moved out of
    // reach (y = 0.28 → 0.9 m, 0.62 m further left than the armrest, ~0.75 m from the shoulder)
    // and the first reach shortened (the pre-grasp 1.0 s after the look-left step instead of
    // 2.5 s, its reference reaching the pose in 1.5 s instead of 3, then a 1.0 s wait instead of
    // 3), so that the run is about 4 s of simulated time. Stated outcome: no fall and no foot slip
    // over 1 cm; the wait times out and the run ends there (t < 5 s, before the 6 s duration),
    // with a failure message naming the hand task, its level and its slack, and `infeasible`
    // holding the hand task with a slack norm > 0.5 (m/s², rad/s²).
    let path = root().join("scenarios/armchair.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let edits = [
        ("duration = 25.0", "duration = 6.0"),
        ("after = 2.5\nphase = \"pre-grasp left\"", "after = 1.0\nphase = \"pre-grasp left\""),
        (
            "frame = \"l_gripper\", position = [-0.13, 0.28, 0.72], rpy = [3.141592653589793, 0.0, 0.0], kp = 15.0, duration = 3.0",
            "frame = \"l_gripper\", position = [-0.13, 0.9, 0.72], rpy = [3.141592653589793, 0.0, 0.0], kp = 15.0, duration = 1.5",
        ),
        (
            "[[timeline]]\nafter = 3.0\n\n[[timeline]]\nwhen = { task = \"hand\", error_below = 0.01 }\ntimeout = 3.0",
            "[[timeline]]\nafter = 1.5\n\n[[timeline]]\nwhen = { task = \"hand\", error_below = 0.01 }\ntimeout = 1.0",
        ),
    ];
    let mut text = text;
    for (from, to) in edits {
        assert!(text.contains(from), "scenarios/armchair.toml no longer contains {from:?}");
        text = text.replacen(from, to, 1);
    }
    // The 1-based line of the `when` is the 0-based index of the `timeout` line below it.
    let when_line = text.lines().position(|l| l.contains("timeout = 1.0")).unwrap();
    let sc = Scenario::from_str(&text, &path, &root().join("scenarios")).unwrap_or_else(|e| panic!("{e}"));
    let t0 = Instant::now();
    let s = Session::new(sc, SessionOptions::default()).unwrap().run(|_| {}).unwrap();
    let report = s.report();
    eprintln!("out-of-reach armrest: {:.2} s of simulated time in {:.1} s\n{report}\ninfeasible: {:?}", s.t_end, t0.elapsed().as_secs_f64(), s.infeasible);
    assert!(!s.passed(), "{report}");
    // Not a fall.
    // (The scenario bends the waist 10 cm, to a base height of about 0.59 m; a fall ends below
    // 0.35 m.)
    assert!(s.min_base_height > 0.5, "fell: base down to {} m\n{report}", s.min_base_height);
    for fr in ["r_sole", "l_sole"] {
        assert!(s.max_slip[fr] <= 0.01, "{fr} slipped {} m\n{report}", s.max_slip[fr]);
    }
    // Not silent: the timeout names the hand task, its level and slack, and the `when` line.
    let f = s.failure.clone().unwrap_or_else(|| panic!("no failure reported\n{report}"));
    assert!(f.contains("timed out") && f.contains("task `hand` (level 3) stayed infeasible, slack norm"), "{f}");
    assert!(f.contains(&format!("armchair.toml:{when_line}:")), "the message should name the `when` line {when_line}: {f}");
    let hand = s.infeasible.iter().find(|(n, _, _)| n == "hand").unwrap_or_else(|| panic!("hand not in {:?}", s.infeasible));
    assert!(hand.1 == 3 && hand.2 > 0.5, "{hand:?}");
    // It ended at the timeout, not at the duration.
    assert!(s.t_end < 5.0 && s.steps_fired < s.steps_total, "t_end {} s, {}/{} steps\n{report}", s.t_end, s.steps_fired, s.steps_total);
}

/// The same scenario on the independent engine (rapier), run in CI (about 85 s on 2 cores, the
/// README's claim): every check of the scenario passes there too, the feet's slip within 1 cm
/// and the soft landing included. The slip needs rapier's friction in its biased pass
/// (`RapierOptions::friction_in_bias_pass`, our default): with rapier's own default the feet slid
/// 16.6 / 17.3 mm while the controller asked them for under 1 N of tangential force on 280 N.
/// The landing needs the descent to level the pelvis roll (`waist_roll`): left free, rapier
/// brought the seat block down rolled 1.3–1.4° onto one corner, and the block's roll onto its face
/// struck the seat with a one-tick 2 kN spike (224 N above the controller's ramp now, ≤ 300 N).
#[test]
fn hrp2c_sits_in_the_armchair_on_rapier() {
    let s = run_file_with("scenarios/armchair.toml", SessionOptions { backend: Some("rapier".into()), ..Default::default() });
    let report = s.report();
    eprintln!("{report}");
    assert!(s.passed() && s.failure.is_none(), "{report}");
    for name in ["did not fall", "timeline completed", "joint limits respected", "waist at the end", "weight shared at the end", "no unplanned contact", "normal forces ≥ 0", "slip of r_sole", "slip of l_sole", "soft contact additions"] {
        let c = check(&s, name);
        assert!(c.passed, "{name}: {}\n{report}", c.detail);
    }
    for f in ["r_sole", "l_sole"] {
        assert!(s.max_slip[f] <= 0.01, "{f} slipped {} m\n{report}", s.max_slip[f]);
    }
}

/// The same scenario in the full formulation (over `(q̈, τ, f)`, solved as `x = (q̈, f)`), run in CI (about 6 s in release,
/// under a minute in the test profile). Every check passes: the waist + CoM level's
/// damping is anchored at the stage's start, which is the same physical point in both
/// formulations (the last tick's (q̈, τ, f), mapped into the variables and carried through the
/// levels above). Anchored at the regularization's target
/// `x = 0` it pulled the full formulation's torques and forces towards zero, and the robot fell
/// at 2.9 s.
#[test]
fn hrp2c_sits_in_the_armchair_full_formulation() {
    let s = run_file_with("scenarios/armchair.toml", SessionOptions { formulation: Some("full".into()), ..Default::default() });
    let report = s.report();
    eprintln!("{report}");
    assert!(s.passed(), "{report}");
    assert_eq!(s.steps_fired, s.steps_total, "{report}");
    let (p, fz) = s.final_frames["waist"];
    assert!((p[2] - 0.42).abs() <= 0.01 && fz >= 50.0, "waist at {p:?}, seat force {fz} N\n{report}");
    let carrying = s.load_share.values().filter(|v| **v >= 0.05).count();
    assert!(carrying >= 4, "{:?}\n{report}", s.load_share);
}
