//! Push recovery with and without stepping (§4.5.2): a push on hrp2c's base that the standing
//! stack of scenarios/push_stand.toml cannot absorb fells it; scenarios/push_step.toml, the same
//! robot with its capture point bounded by the extended polygon, steps once towards the CP and
//! stays up.
mod common;
use common::*;
use osid_scenario::{RunSummary, Scenario, Session, SessionOptions};

/// `file` with its push replaced by `j` N·s at `deg` degrees about z (0: forward), run for
/// `duration` s.
fn pushed(file: &str, deg: f64, j: f64, duration: f64) -> RunSummary {
    let path = root().join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let (head, rest) = text.split_once("[[pushes]]").unwrap();
    let checks = &rest[rest.find("[checks]").unwrap()..];
    let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
    let push = format!("[[pushes]]\nbody = \"BODY\"\nat = 0.5\nduration = 0.1\nimpulse = [{}, {}, 0.0]\n\n", j * c, j * s);
    let text = format!("{head}{push}{checks}").replace("duration = 3.0", &format!("duration = {duration}"));
    let sc = Scenario::from_str(&text, &path, path.parent().unwrap()).unwrap();
    Session::new(sc, SessionOptions::default()).unwrap().run(|_| {}).unwrap()
}

/// Recovered: the run ends without a failure and the robot did not fall.
fn recovered(s: &RunSummary) -> bool {
    s.failure.is_none() && check(s, "did not fall").passed
}

/// Every plant check passed but the standing stack's "always in contact" (a step lifts a sole by
/// design).
fn clean(s: &RunSummary) -> bool {
    recovered(s) && s.checks.iter().filter(|c| !c.name.contains("always in contact")).all(|c| c.passed)
}

fn describe(s: &RunSummary) -> String {
    let st = s.stepping.as_ref();
    let t = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.3}"));
    format!(
        "min base {:.3}, lift {}, land {} at {:?} (CP margin {}, out of extended by {:.3}), foot {:?}, failure {:?}, failed: {:?}",
        s.min_base_height,
        t(st.and_then(|r| r.t_lift)),
        t(st.and_then(|r| r.t_land)),
        st.and_then(|r| r.landing).map(|l| [(l[0] * 1e3).round() / 1e3, (l[1] * 1e3).round() / 1e3]),
        t(st.and_then(|r| r.cp_margin_at_land)),
        st.map_or(0.0, |r| r.max_cp_outside_extended),
        st.and_then(|r| r.foot.clone()),
        s.failure,
        s.checks.iter().filter(|c| !c.passed).map(|c| c.name.clone()).collect::<Vec<_>>()
    )
}

/// Forward, backward and diagonally backward-left: a push that fells the standing stack is
/// recovered by one step (2.5 s of simulated time per run). Straight sideways the standing stack
/// recovers as much as the stepping one (35 vs 25–30 N·s): not tested here.
#[test]
fn a_step_recovers_pushes_the_standing_stack_cannot() {
    for (deg, j) in [(0.0, 40.0), (180.0, 40.0), (135.0, 30.0)] {
        let stand = pushed("scenarios/push_stand.toml", deg, j, 2.5);
        assert!(!recovered(&stand), "{deg}° {j} N·s: push_stand recovers\n{}", stand.report());
        let step = pushed("scenarios/push_step.toml", deg, j, 2.5);
        assert!(recovered(&step), "{deg}° {j} N·s: push_step falls: {}\n{}", describe(&step), step.report());
        let st = step.stepping.as_ref().expect("a step report");
        let (lift, land) = (st.t_lift.expect("a lift-off"), st.t_land.expect("a touchdown"));
        assert!(0.5 < lift && lift < land && land < 1.2, "{deg}° {j} N·s: {}", describe(&step));
        assert!(st.cp_margin_at_land.unwrap() >= 0.0, "{deg}° {j} N·s: {}", describe(&step));
    }
}

/// Without a push the standing robot does not step.
#[test]
fn a_small_push_takes_no_step() {
    let s = pushed("scenarios/push_step.toml", 0.0, 5.0, 1.5);
    assert!(s.passed(), "{}", s.report());
    assert!(s.stepping.as_ref().unwrap().t_lift.is_none(), "{}", describe(&s));
}

#[test]
#[ignore = "measurement: the largest recovered impulse per direction, with and without stepping"]
fn sweep_table() {
    let dirs: Vec<f64> = std::env::var("DIRS").map(|d| d.split(',').map(|x| x.parse().unwrap()).collect()).unwrap_or((0..8).map(|k| 45.0 * k as f64).collect());
    let files: Vec<String> = std::env::var("FILES").map(|d| d.split(',').map(String::from).collect()).unwrap_or(vec!["scenarios/push_stand.toml".into(), "scenarios/push_step.toml".into()]);
    let dur: f64 = std::env::var("DUR").map(|d| d.parse().unwrap()).unwrap_or(3.0);
    for file in &files {
        for &d in &dirs {
            let (mut best, mut best_clean, mut dirty) = (0.0, 0.0, false);
            for j in (1..=12).map(|k| 5.0 * k as f64) {
                let s = pushed(file, d, j, dur);
                let ok = recovered(&s);
                eprintln!("{file} {d:>5.0}° {j:>4.0} N·s: {} {}", if ok { "ok  " } else { "FAIL" }, describe(&s));
                if !ok {
                    break;
                }
                best = j;
                dirty |= !clean(&s);
                if !dirty {
                    best_clean = j;
                }
            }
            eprintln!("TABLE {file} {d:.0}° largest recovered {best:.0} N·s (every other check passed up to {best_clean:.0} N·s)");
        }
    }
}

#[test]
#[ignore = "debugging aid: one run's report and the joints nearest their limits, every 50 ms"]
fn trace_one() {
    let var = |k: &str, d: &str| std::env::var(k).unwrap_or(d.into());
    let (file, deg, j): (String, f64, f64) = (var("FILE", "scenarios/push_step.toml"), var("DEG", "90").parse().unwrap(), var("J", "35").parse().unwrap());
    let path = root().join(&file);
    let text = std::fs::read_to_string(&path).unwrap();
    let (head, rest) = text.split_once("[[pushes]]").unwrap();
    let checks = &rest[rest.find("[checks]").unwrap()..];
    let push = format!("[[pushes]]\nbody = \"BODY\"\nat = 0.5\nduration = 0.1\nimpulse = [{}, {}, 0.0]\n\n", j * deg.to_radians().cos(), j * deg.to_radians().sin());
    let sc = Scenario::from_str(&format!("{head}{push}{checks}").replace("duration = 3.0", "duration = 2.5"), &path, path.parent().unwrap()).unwrap();
    let mut s = Session::new(sc, SessionOptions::default()).unwrap();
    let m = s.model().clone();
    while s.step().unwrap() {
        if s.ended() {
            break;
        }
        let k = (s.time() * 1000.0).round() as usize;
        if k % 50 == 0 && k >= 450 {
            let q = s.q();
            let mut near: Vec<(f64, String)> = (1..m.names.len()).filter(|&i| m.idx_q[i] >= 7 && m.idx_q[i] < q.len()).map(|i| {
                let iq = m.idx_q[i];
                let (lo, hi) = (m.lower_position_limit[iq], m.upper_position_limit[iq]);
                ((q[iq] - lo).min(hi - q[iq]), m.names[i].clone())
            }).collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            eprintln!("t {:.2} base z {:.3} xy {:.3} {:.3}; nearest limits {:?}", s.time(), q[2], q[0], q[1], &near[..3].iter().map(|(d, n)| format!("{n} {d:.3}")).collect::<Vec<_>>());
        }
    }
    let sum = s.finish().unwrap();
    eprintln!("{}\n{}", describe(&sum), sum.report());
}
