//! Walking (§4.4): `scenarios/walk.toml` in the native simulator and in rapier, torque control — hrp2c walks
//! 2 m forward, turns left by more than 90° and stops in double support, judged on the plant
//! (the ZMP of the simulator's contact forces, the soles' slip from the simulated state, the
//! legs' distance from their collision shapes); TALOS walks 1.5 m and stops with the same stack. Bad input: a command beyond the step limits is
//! clipped with a warning and the robot walks on; an obstacle taller than the step height ends
//! the run with a report naming the step.
mod common;
use common::*;
use osid_scenario::{Scenario, Session, SessionOptions};

#[test]
fn hrp2c_walks_turns_and_stops_on_the_native_simulator() {
    let s = run_file("scenarios/walk.toml");
    let report = s.report();
    assert!(s.passed(), "{report}");
    let w = s.walking.as_ref().expect("a walking report");
    assert!(w.steps() >= 20, "{} steps\n{report}", w.steps());
    assert!(w.heading.to_degrees() >= 90.0, "turned {:.1}°\n{report}", w.heading.to_degrees());
    assert!(w.stopped_at.is_some(), "{report}");
    assert!(w.max_stance_slip <= 0.01, "{report}");
    // The ZMP from the simulator's contact forces inside the loaded soles on ≥ 99 % of ticks.
    assert!(s.zmp_inside_fraction.unwrap() >= 0.99, "{report}");
    // Velocity tracking, measured over each steady step (reported; bounded loosely here).
    assert!(w.velocity_steps >= 10 && w.velocity_error_mean < 0.1, "{report}");
    // The legs never closer than 5 mm (the native simulator has no self-collision).
    assert!(s.min_leg_distance.unwrap().0 >= 0.005, "{report}");
    // Forward 2 m or more before the turn: the CoM path is longer than that.
    assert!(w.distance >= 2.0, "{report}");
    // The measured margins the README quotes, with room: slip 0.5 mm, ZMP 19 mm inside,
    // velocity error 0.036 m/s, heading 103°.
    assert!(w.max_stance_slip <= 0.002 && s.min_zmp_margin.unwrap() >= 0.01, "{report}");
    assert!(w.velocity_error_mean <= 0.06 && w.heading.to_degrees() >= 100.0 && w.distance >= 3.0, "{report}");
}

#[test]
fn hrp2c_walks_turns_and_stops_on_rapier() {
    let s = run_file_with("scenarios/walk.toml", SessionOptions { backend: Some("rapier".into()), ..Default::default() });
    assert!(s.passed(), "{}", s.report());
    let w = s.walking.as_ref().unwrap();
    assert!(w.steps() >= 20 && w.heading.to_degrees() >= 90.0 && w.stopped_at.is_some(), "{}", s.report());
}

/// TALOS (example-robot-data) walks with the same stack from its scenario file alone.
#[test]
fn talos_walks_and_stops_on_the_native_simulator() {
    let s = run_file("scenarios/walk_talos.toml");
    assert!(s.passed(), "{}", s.report());
    let w = s.walking.as_ref().unwrap();
    assert!(w.steps() >= 10 && w.stopped_at.is_some() && w.distance >= 1.5, "{}", s.report());
    assert!(w.max_stance_slip <= 0.002 && s.zmp_inside_fraction.unwrap() >= 0.99, "{}", s.report());
}

fn walk_text(duration: f64, commands: &str, scene: &str) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/walk.toml")).unwrap();
    let text = text.replace("duration = 22.0", &format!("duration = {duration}"));
    let start = text.find("commands = [").unwrap();
    let end = start + text[start..].find("]\n").unwrap() + 2;
    let text = format!("{}commands = {commands}\n{}", &text[..start], &text[end..]);
    let text = text.replace("../robots/", "robots/");
    text.replace("file = \"../crates/sim/scenes/flat.toml\"", &format!("file = {scene:?}"))
}

fn run_text(text: &str) -> osid_scenario::RunSummary {
    let sc = Scenario::from_str(text, std::path::Path::new("walk_variant.toml"), &root()).unwrap_or_else(|e| panic!("{e}"));
    let s = Session::new(sc, SessionOptions::default()).unwrap().run(|_| {}).unwrap();
    eprintln!("{}", s.report());
    s
}

#[test]
fn a_command_beyond_the_step_limits_is_clipped_not_a_fall() {
    let text = walk_text(5.0, "[ { at = 0.5, vx = 2.0 } ]", "crates/sim/scenes/flat.toml");
    let text = text.replace("min_steps = 20", "min_steps = 4").replace("walking_stopped = true", "walking_stopped = false");
    let s = run_text(&text);
    let w = s.walking.as_ref().unwrap();
    assert!(w.clipped >= 1, "{}", s.report());
    assert!(s.failure.is_none() && s.min_base_height > 0.55, "{}", s.report());
}

#[test]
fn an_obstacle_taller_than_the_step_ends_the_run_naming_the_step() {
    let scene = std::env::temp_dir().join(format!("osid-walk-wall-{}.toml", std::process::id()));
    std::fs::write(
        &scene,
        "name = \"wall\"\nfriction = 0.8\n[[object]]\nname = \"ground\"\ntype = \"plane\"\n\
         [[object]]\nname = \"wall\"\ntype = \"box\"\nsize = [0.3, 0.6, 0.08]\nposition = [0.55, 0.0, 0.04]\n",
    )
    .unwrap();
    let text = walk_text(6.0, "[ { at = 0.5, vx = 0.2 } ]", scene.to_str().unwrap());
    let s = run_text(&text);
    let f = s.failure.clone().unwrap_or_default();
    assert!(f.contains("step ") && f.contains("taller than the step height"), "{}", s.report());
    let _ = std::fs::remove_file(scene);
}
