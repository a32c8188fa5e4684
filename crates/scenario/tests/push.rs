//! Pushes and model errors in closed loop (the plant side of push recovery, thesis §4.5):
//! the standing stack of scenarios/push_stand.toml recovers a small push on its base and falls
//! under a large one; `[sim] mass_scale` changes the plant's weight, not the controller's model;
//! each bad `[[pushes]]` / model-error value is an error naming its line.
mod common;
use common::*;
use osid_scenario::plant::NativePlant;
use osid_scenario::{RunSummary, Scenario, ScenarioError, Session, SessionOptions};

fn push_stand(impulse_x: f64, backend: Option<&str>) -> RunSummary {
    let path = root().join("scenarios/push_stand.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace("impulse = [5.0, 0.0, 0.0]", &format!("impulse = [{impulse_x}, 0.0, 0.0]"));
    let sc = Scenario::from_str(&text, &path, path.parent().unwrap()).unwrap();
    let opts = SessionOptions { backend: backend.map(String::from), ..Default::default() };
    Session::new(sc, opts).unwrap().run(|_| {}).unwrap()
}

#[test]
fn standing_stack_recovers_a_small_push_and_falls_under_a_large_one() {
    let small = push_stand(5.0, None);
    eprintln!("5 N·s: {}", small.report());
    assert!(small.passed(), "{}", small.report());
    let large = push_stand(60.0, None);
    eprintln!("60 N·s: {}", large.report());
    assert!(!large.passed());
    // Felled: the base drops below its bound, or the run ends before its duration (the solve
    // diverges once the soles have left the ground, before the base is low: what the sweeps
    // count as not recovered too).
    let fell = !check(&large, "did not fall").passed;
    let ended = large.failure.is_some() && large.t_end < 2.9;
    assert!(fell || ended, "{}", large.report());
}

#[test]
#[ignore = "measurement: bisects the smallest forward impulse on the base that fells the stack"]
fn smallest_falling_push() {
    let (mut lo, mut hi) = (5.0, 60.0);
    while hi - lo > 0.5 {
        let mid = 0.5 * (lo + hi);
        let s = push_stand(mid, None);
        let fell = !check(&s, "did not fall").passed;
        let lifted = !check(&s, "r_sole always in contact").passed || !check(&s, "l_sole always in contact").passed;
        eprintln!("{mid:.2} N·s: {}{}, min base height {:.3} m", if fell { "falls" } else { "recovers" }, if lifted { " (a sole lost contact)" } else { "" }, s.min_base_height);
        if fell { hi = mid } else { lo = mid }
    }
    eprintln!("push_stand: recovers {lo:.1} N·s, falls at {hi:.1} N·s (forward, base, 0.1 s)");
}

/// push_stand.toml without its push, `extra` inserted under `[sim]`.
fn standing_text(extra: &str) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/push_stand.toml")).unwrap();
    let text = text.split("[[pushes]]").next().unwrap().to_string() + "[checks]\nmin_base_height = 0.6\n";
    text.replace("mode = \"torque\"", &format!("mode = \"torque\"\n{extra}")).replace("duration = 3.0", "duration = 0.6")
}

/// (Σ sensed normal force at the end, the CoM task's final error, m g of the controller's
/// model, the plant's total mass / the controller's, the plant's / controller's rotational
/// inertia of the base).
fn standing(extra: &str) -> (f64, f64, f64, f64, f64) {
    let path = root().join("scenarios/stand.toml");
    let sc = Scenario::from_str(&standing_text(extra), &path, path.parent().unwrap()).unwrap();
    let mut s = Session::new(sc, SessionOptions::default()).unwrap();
    let nominal = s.model().clone();
    let plant = s.plant_mut::<NativePlant>().unwrap().simulator().model().clone();
    let mass_ratio = plant.total_mass() / nominal.total_mass();
    let inertia_ratio = plant.inertias[1].rotational[(0, 0)] / nominal.inertias[1].rotational[(0, 0)];
    let sum = s.run(|_| {}).unwrap();
    assert!(sum.passed(), "{}", sum.report());
    let mg = nominal.total_mass() * 9.81;
    (sum.final_contact_fz.values().sum::<f64>(), sum.final_task_error["com"], mg, mass_ratio, inertia_ratio)
}

#[test]
fn mass_scale_changes_the_plant_not_the_controller() {
    let (sensed0, com0, mg, m0, i0) = standing("");
    let (sensed, com, _, m1, i1) = standing("mass_scale = 1.1\ninertia_scale = 0.9");
    eprintln!("m g = {mg:.1} N; nominal: sensed {sensed0:.1} N, CoM error {com0:.2e} m; mass_scale 1.1, inertia_scale 0.9: sensed {sensed:.1} N, CoM error {com:.2e} m");
    assert!(m0 == 1.0 && i0 == 1.0);
    assert!((m1 - 1.1).abs() < 1e-12 && (i1 - 0.9).abs() < 1e-12, "plant/controller mass {m1}, inertia {i1}");
    assert!((sensed0 / mg - 1.0).abs() < 0.01, "{sensed0}");
    assert!((sensed / (1.1 * mg) - 1.0).abs() < 0.01, "the plant weighs 1.1 m g: {sensed} N");
    // The controller, unaware of the extra 10 %, lets the CoM sag until its PD asks for the
    // missing 0.1 g (≈ 0.1 g / kp = 4.9 cm at kp = 20 in steady state; 0.6 s in, part of it).
    assert!(com0 < 1e-3 && com > 1e-2, "CoM error nominal {com0}, with the model error {com}");
}

/// push_stand.toml without its push (the pushes are appended last).
fn base() -> String {
    let text = std::fs::read_to_string(root().join("scenarios/push_stand.toml")).unwrap();
    text.split("[[pushes]]").next().unwrap().to_string()
}

/// Builds the session of scenario text placed in scenarios/.
fn load(text: &str) -> Result<Session, ScenarioError> {
    let path = root().join("scenarios/test.toml");
    Session::new(Scenario::from_str(text, &path, path.parent().unwrap())?, SessionOptions::default())
}

/// `text`'s error: at the last line containing `needle` (the pushes come last), its message
/// containing `what`.
fn fails_at(text: &str, needle: &str, what: &str) {
    let e = load(text).err().unwrap_or_else(|| panic!("no error for\n{text}"));
    let line = text.lines().enumerate().filter(|(_, l)| l.contains(needle)).last().unwrap().0 + 1;
    assert_eq!(line_of(&e), line, "{e}");
    assert!(e.to_string().contains(what), "{e}");
}

fn with_push(fields: &str) -> String {
    format!("{}[[pushes]]\n{fields}\n", base())
}

#[test]
fn bad_pushes_name_their_line() {
    let ok = "body = \"BODY\"\nat = 0.01\nimpulse = [1.0, 0.0, 0.0]";
    assert!(load(&with_push(ok)).is_ok());
    fails_at(&with_push("body = \"BODDY\"\nat = 0.01\nimpulse = [1.0, 0.0, 0.0]"), "BODDY", "unknown frame `BODDY`");
    for d in ["0.0", "-0.1", "nan", "inf"] {
        fails_at(&with_push(&format!("{ok}\nduration = {d}")), &format!("duration = {d}"), "duration must be a positive number");
    }
    for i in ["[nan, 0.0, 0.0]", "[0.0, inf, 0.0]", "[0.0, 0.0, -inf]"] {
        fails_at(&with_push(&ok.replace("[1.0, 0.0, 0.0]", i)), "impulse", "impulse must be finite");
    }
    for at in ["3.0", "5.0", "-0.1", "nan"] {
        fails_at(&with_push(&ok.replace("at = 0.01", &format!("at = {at}"))), "at =", "out of range");
    }
    fails_at(&with_push(&format!("{ok}\npoint = [0.0, nan, 0.0]")), "point", "point must be finite");
    fails_at(&with_push(&format!("{ok}\nforce = 3.0")), "force", "unknown field `force`");
    // A plant without dynamics cannot be pushed.
    fails_at(&with_push(ok).replace("mode = \"torque\"", "mode = \"kinematic\""), "BODY", "cannot be pushed");
}

#[test]
fn bad_model_errors_name_their_line() {
    for key in ["mass_scale", "inertia_scale"] {
        for v in ["0.0", "-1.0", "nan", "inf"] {
            let text = base().replace("mode = \"torque\"", &format!("mode = \"torque\"\n{key} = {v}"));
            fails_at(&text, key, "must be finite and > 0");
        }
    }
    let ok = base().replace("mode = \"torque\"", "mode = \"torque\"\nmass_scale = 1.2\ninertia_scale = 0.8");
    assert!(load(&ok).is_ok());
}

#[test]
fn a_kinematic_plant_refuses_pushes() {
    let e: ScenarioError = load(&with_push("body = \"BODY\"\nat = 0.01\nimpulse = [1.0, 0.0, 0.0]").replace("mode = \"torque\"", "mode = \"kinematic\"")).err().unwrap();
    assert!(matches!(e, ScenarioError::Invalid { .. }), "{e}");
}

#[test]
fn rapier_takes_the_pushes_too() {
    let small = push_stand(5.0, Some("rapier"));
    eprintln!("rapier 5 N·s: {}", small.report());
    assert!(small.passed(), "{}", small.report());
    let large = push_stand(60.0, Some("rapier"));
    eprintln!("rapier 60 N·s: {}", large.report());
    assert!(!large.passed(), "{}", large.report());
}
