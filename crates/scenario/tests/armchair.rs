//! The thesis's armchair case study (§4.1.1) as a closed-loop run in the native simulator,
//! torque control: `scenarios/armchair.toml` must sit hrp2c down with the weight shared over its
//! feet, hands and seat, and `scenarios/armchair_feet_only.toml` (the same motion with the feet as
//! the only contacts) must fail the way the thesis argues, with the CoM leaving the foot support
//! polygon. Both run the full timelines (about 19 s and 18 s of simulated time), without a log.
use osid_scenario::{RunSummary, Scenario, Session, SessionOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(file: &str) -> RunSummary {
    let sc = Scenario::from_file(root().join(file)).unwrap_or_else(|e| panic!("{e}"));
    let t0 = Instant::now();
    let summary = Session::new(sc, SessionOptions::default()).unwrap().run(|_| {}).unwrap();
    eprintln!("{file}: {:.1} s of simulated time in {:.1} s\n{}", summary.t_end, t0.elapsed().as_secs_f64(), summary.report());
    summary
}

fn check<'a>(s: &'a RunSummary, name: &str) -> &'a osid_scenario::CheckResult {
    s.checks.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("no check `{name}` in\n{}", s.report()))
}

#[test]
fn hrp2c_sits_in_the_armchair() {
    let s = run("scenarios/armchair.toml");
    let report = s.report();
    assert!(s.passed(), "{report}");
    assert_eq!(s.steps_fired, s.steps_total, "{report}");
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
    let s = run("scenarios/armchair_feet_only.toml");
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
}
