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
        "min base {:.3}, lift {}, land {}, foot {:?}, failed: {:?}",
        s.min_base_height,
        t(st.and_then(|r| r.t_lift)),
        t(st.and_then(|r| r.t_land)),
        st.and_then(|r| r.foot.clone()),
        s.checks.iter().filter(|c| !c.passed).map(|c| c.name.clone()).collect::<Vec<_>>()
    )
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
