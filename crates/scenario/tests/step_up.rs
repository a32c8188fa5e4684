//! Stepping up onto a platform (§4.4.1): `scenarios/walk_step_up.toml` with the platform of
//! `crates/sim/scenes/step_up.toml` raised to 1, 2, 3 and 4 cm. A foot that lands across the
//! platform's edge stands on its heel's corners and the edge; the plant loads any three of those
//! four coplanar points, and the stance's support grows to every point it reports touching
//! (`[walking] grow_support`). Without the growth the 1 and 2 cm platforms make the walk diverge:
//! the stance is held on a triangle of its support and the pattern generator's ZMP is kept in it.
mod common;
use common::*;
use osid_scenario::{RunSummary, Scenario, Session, SessionOptions};

/// walk_step_up.toml on a platform `height` high, the support growth on or off.
fn step_up(height: f64, grow: bool) -> RunSummary {
    let scene = std::fs::read_to_string(root().join("crates/sim/scenes/step_up.toml")).unwrap();
    let scene = scene
        .replace("size = [2.0, 1.0, 0.04]", &format!("size = [2.0, 1.0, {height}]"))
        .replace("position = [1.45, 0.0, 0.02]", &format!("position = [1.45, 0.0, {}]", 0.5 * height));
    let dir = std::env::temp_dir().join(format!("osid-step-up-{}-{height}-{grow}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("step_up.toml");
    std::fs::write(&scene_path, scene).unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/walk_step_up.toml")).unwrap();
    let text = text
        .replace("file = \"../crates/sim/scenes/step_up.toml\"", &format!("file = {:?}", scene_path.to_str().unwrap()))
        .replace("../", "");
    let text = if grow { text } else { text.replace("[walking]\n", "[walking]\ngrow_support = false\n") };
    let sc = Scenario::from_str(&text, std::path::Path::new("walk_step_up.toml"), &root()).unwrap_or_else(|e| panic!("{e}"));
    let s = Session::new(sc, SessionOptions::default()).unwrap().run(|_| {}).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let w = s.walking.as_ref().unwrap();
    eprintln!(
        "{:.0} cm, growth {grow}: {} steps, {} on the platform | flat {} one {} two {} | {}",
        100.0 * height, w.steps(), w.on_obstacle, w.flat, w.one_point, w.two_points, s.failure.as_deref().unwrap_or("no failure")
    );
    s
}

/// 1 to 4 cm: every check of the scenario passes (no fall, stance slip ≤ 1 cm, the plant's ZMP
/// in the soles' polygon on 99 % of the ticks, the legs apart, the stop in double support), at
/// least 20 steps of which 10 on the platform, and at least one landing across its edge (a
/// first touch on one or two points).
#[test]
fn walks_onto_platforms_from_1_to_4_cm() {
    for h in [0.01, 0.02, 0.03, 0.04] {
        let s = step_up(h, true);
        let w = s.walking.as_ref().unwrap();
        assert!(s.passed() && s.failure.is_none(), "{h} m:\n{}", s.report());
        assert!(w.steps() >= 20 && w.on_obstacle >= 10, "{h} m: {} steps, {} on the platform\n{}", w.steps(), w.on_obstacle, s.report());
        assert!(w.one_point + w.two_points >= 1, "{h} m: no landing across the edge\n{}", s.report());
    }
}

/// The growth's effect: without it the 1 and 2 cm platforms end the run before 10 steps.
#[test]
fn without_the_support_growth_low_platforms_fail() {
    for h in [0.01, 0.02] {
        let s = step_up(h, false);
        let w = s.walking.as_ref().unwrap();
        assert!(s.failure.is_some() && w.steps() < 10, "{h} m without growth: {} steps, {:?}", w.steps(), s.failure);
    }
}
