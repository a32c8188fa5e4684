//! Walking over the rough_walk layouts with and without the vision-aided landing (§4.4.4,
//! `[walking] vision`): steps reached, landings on stones, the largest sensed normal force after
//! a contact is added, falls. A tool (the runs take minutes): `cargo test --release -p
//! osid-scenario --test vision_walk -- --ignored --nocapture` (VISION_SEEDS, default 1–5).
mod common;
use common::*;
use osid_scenario::{RunSummary, Scenario, Session, SessionOptions};

fn walk(seed: u64, vision: bool) -> RunSummary {
    let text = std::fs::read_to_string(root().join("scenarios/walk_rough.toml")).unwrap().replace("../", "");
    let text = if vision { text.replace("[walking]\n", "[walking]\nvision = true\n") } else { text };
    let sc = Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap_or_else(|e| panic!("{e}"));
    Session::new(sc, SessionOptions { seed: Some(seed), ..Default::default() }).unwrap().run(|_| {}).unwrap()
}

#[test]
#[ignore = "tool: the with/without-vision table"]
fn vision_table() {
    let seeds: Vec<u64> = std::env::var("VISION_SEEDS").unwrap_or("1 2 3 4 5".into()).split_whitespace().map(|s| s.parse().unwrap()).collect();
    for &seed in &seeds {
        for vision in [false, true] {
            let s = walk(seed, vision);
            let w = s.walking.as_ref().unwrap();
            let fell = s.failure.is_some() || s.min_base_height < 0.55;
            eprintln!(
                "seed {seed} vision {vision}: steps {} on stone {} | flat {} one {} two {} re-step {} | peak sensed {:.0} N, transient {:.0} N | fell {fell} {}",
                w.steps(), w.on_obstacle, w.flat, w.one_point, w.two_points, w.resteps, s.max_contact_sensed_peak, s.max_contact_transient,
                s.failure.as_deref().unwrap_or("")
            );
        }
    }
}

/// The option parses and the session builds its map (the fusion runs at build, not per tick).
#[test]
fn the_vision_option_builds_its_map() {
    let text = std::fs::read_to_string(root().join("scenarios/walk_rough.toml")).unwrap().replace("../", "");
    let text = text.replace("[walking]\n", "[walking]\nvision = true\n");
    let sc = Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap();
    assert!(Session::new(sc, SessionOptions { seed: Some(1), ..Default::default() }).is_ok());
    let bad = text.replace("vision = true", "vision = 3");
    assert!(Scenario::from_str(&bad, std::path::Path::new("walk_rough.toml"), &root()).is_err());
}
