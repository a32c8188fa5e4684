//! The thesis's ladder case study (§4.1.2) as a closed-loop run in the native simulator, torque
//! control, with the library's defaults (critically damped joint-limit braking, osid-hqp's
//! default tolerances): `scenarios/ladder.toml` (built by `py/examples/ladder.py`) must take
//! hrp2c's hands to rung 3 then 4 and its feet to rung 0 then rung 1, each limb's contact removed
//! before it moves and added when it lands, without a fall, with normal forces ≥ 0 and without
//! an unplanned contact (no body other than the declared contacts' touches the ladder with more
//! than 20 N: the head, arms and shins stay off the rungs and rails). The full timeline (about
//! 51 s of simulated time) runs, without a log. The same climb, checked by hand, also passes
//! with osid-hqp's former tolerances (`hqp_tol_feas = 1e-10`, `hqp_tol_mult = 1e-9`).
//!
//! Force continuity: no contact's vertical controller force changes by more than the tasks
//! issue's bound, 1 %·m·g per tick (5.69 N; the scenario's `max_force_jump` check), in a window
//! around each of the 14 switches (0.1 s before an addition, which holds the limb's touchdown, to
//! 0.1 s after its ramp, and 0.1 s before a removal's ramp to 0.1 s after the contact left) and
//! over the whole run. The stack's `force_rate` level (4 N per tick per axis) is what holds it:
//! without it the ticks a contact entered or left the set jumped by up to 17.4 N, at 5 of the 14
//! switches.
mod common;
use common::*;
use osid_scenario::{Scenario, Session, SessionOptions};

/// hrp2c's mass (robots/hrp2c/README.md) times g.
const WEIGHT: f64 = 58.0 * 9.81;

#[test]
fn hrp2c_climbs_two_rungs() {
    let sc = Scenario::from_file(root().join("scenarios/ladder.toml")).unwrap_or_else(|e| panic!("{e}"));
    let ramps: Vec<(String, f64)> = sc.spec.contacts.iter().map(|c| (c.name.get_ref().clone(), c.ramp)).collect();
    let t0 = std::time::Instant::now();
    let mut sess = Session::new(sc, SessionOptions { keep_history: true, ..Default::default() }).unwrap();
    while sess.step().unwrap_or_else(|e| panic!("{e}")) {}
    let h = sess.history().expect("history").clone();
    let s = sess.finish().unwrap();
    let report = s.report();
    eprintln!("scenarios/ladder.toml: {:.1} s of simulated time in {:.1} s\n{report}", s.t_end, t0.elapsed().as_secs_f64());

    // Every step of the sequence fired: hands to rung 3, feet to rung 0, hands to rung 4, feet
    // to rung 1, each contact added only once the simulator reported the limb touching.
    assert_eq!(s.steps_fired, s.steps_total, "{report}");
    assert!(s.failure.is_none(), "{report}");
    for name in [
        "did not fall",
        "timeline completed",
        "joint limits respected",
        "normal forces ≥ 0",
        "r_sole at the end",
        "l_sole at the end",
        "no unplanned contact",
    ] {
        let c = check(&s, name);
        assert!(c.passed, "{name}: {}\n{report}", c.detail);
    }
    // The solver converged on every tick: none ended at the iteration cap, and none took more
    // than 1,000 active-set iterations (the cold solves after a change of the contact set take
    // up to about 280). Before osid-hqp's anti-cycling pin, three ticks of this climb spun at the
    // cap (3,000: a drop / re-add pair of one friction row on the damped posture level).
    assert!(s.iteration_limit_ticks == 0 && s.max_iterations <= 1000, "solver: {} ticks at the cap, max {} iterations\n{report}", s.iteration_limit_ticks, s.max_iterations);
    // Two rungs climbed: both soles on rung 1 (top 0.44 m), loaded.
    for f in ["r_sole", "l_sole"] {
        let (p, fz) = s.final_frames[f];
        assert!((p[2] - 0.44).abs() <= 0.01 && fz >= 50.0, "{f} at {p:?} with {fz} N\n{report}");
    }
    // The weight ends on the four limbs (simulator): both feet and both hands carry load.
    for (body, fz) in &s.final_contact_fz {
        eprintln!("final {body}: {fz:.1} N");
    }
    for body in ["r_sole", "l_sole", "r_gripper", "l_gripper"] {
        let fz = s.final_contact_fz.get(body).copied().unwrap_or(0.0);
        assert!(fz >= 50.0, "{body} carries {fz} N at the end\n{report}");
    }

    // Force continuity. The jump of a tick is the largest change of a contact's vertical
    // controller force (a contact absent from the set counts as 0 N, so entering or leaving the
    // set with a force is a jump).
    let n = h.t.len();
    let fz = |c: &Vec<f64>, k: usize| if c[k].is_nan() { 0.0 } else { c[k] };
    let mut jump = vec![(0.0f64, String::new()); n];
    for (name, c) in &h.contact_fz {
        for k in 1..n {
            let j = (fz(c, k) - fz(c, k - 1)).abs();
            if j > jump[k].0 {
                jump[k] = (j, name.clone());
            }
        }
    }
    // The switch windows, from the force history: a contact enters the set at its addition
    // (its ramp starts) and leaves it when its removal ramp ends.
    let margin = 0.1;
    let mut windows: Vec<(String, f64, f64)> = Vec::new();
    for (name, c) in &h.contact_fz {
        let ramp = ramps.iter().find(|(k, _)| k == name).map(|r| r.1).expect("contact in the scenario");
        for k in 1..n {
            if c[k - 1].is_nan() && !c[k].is_nan() {
                windows.push((format!("{name} added at {:.3} s", h.t[k]), h.t[k] - margin, h.t[k] + ramp + margin));
            }
            if !c[k - 1].is_nan() && c[k].is_nan() {
                windows.push((format!("{name} removed, left the set at {:.3} s", h.t[k]), h.t[k] - ramp - margin, h.t[k] + margin));
            }
        }
    }
    windows.sort_by(|a, b| a.1.total_cmp(&b.1));
    // The sequence switches 14 times: 2 hand additions, 2 foot removals and 2 additions to
    // rung 0, 2 hand removals and 2 additions to rung 4, 2 foot removals and 2 additions to rung 1.
    assert_eq!(windows.len(), 14, "{windows:?}");
    let bound = 0.01 * WEIGHT;
    let mut worst_switch = (0.0, 0.0, String::new());
    for (what, a, b) in &windows {
        let (mut m, mut at, mut on) = (0.0, 0.0, String::new());
        for k in 0..n {
            if h.t[k] >= *a && h.t[k] <= *b {
                if jump[k].0 > m {
                    (m, at, on) = (jump[k].0, h.t[k], jump[k].1.clone());
                }
            }
        }
        eprintln!("switch {what}: max jump {m:.2} N/tick on {on} at {at:.3} s");
        assert!(m <= bound, "{what}: force jump {m:.2} N/tick on {on} at {at:.3} s (> 1 %·m·g = {bound:.2} N)\n{report}");
        if m > worst_switch.0 {
            worst_switch = (m, at, on);
        }
    }
    let (k, (m, on)) = jump.iter().enumerate().max_by(|a, b| a.1 .0.total_cmp(&b.1 .0)).unwrap();
    eprintln!(
        "force jumps: at the switches max {:.2} N/tick on {} at {:.3} s; over the run max {m:.2} N/tick on {on} at {:.3} s",
        worst_switch.0, worst_switch.2, worst_switch.1, h.t[k]
    );
    assert!(*m <= bound, "force jump {m:.2} N/tick on {on} at {:.3} s (> 1 %·m·g = {bound:.2} N)\n{report}", h.t[k]);
    // The scenario's own check (its normal-force sums against these vertical forces) agrees.
    let c = check(&s, "no contact force jump");
    assert!(c.passed, "{}\n{report}", c.detail);
}
