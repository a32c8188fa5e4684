//! Rough ground (§4.4.1): `scenarios/walk_rough.toml` on seeded stone layouts, compliance on and
//! off; each landing's first-touch case counted, the falls counted.
mod common;
use common::*;
use osid_scenario::{RunSummary, Scenario, Session, SessionOptions};

/// One seeded run of walk_rough.toml, `compliance` on or off, `duration` seconds.
fn rough(seed: u64, compliance: bool, duration: f64) -> RunSummary {
    let text = std::fs::read_to_string(root().join("scenarios/walk_rough.toml")).unwrap();
    let text = text.replace("duration = 16.0", &format!("duration = {duration}")).replace("../", "");
    let text = if compliance { text } else { text.replace("[walking]\n", "[walking]\ncompliance = false\n") };
    let text = match std::env::var("ROUGH_RESTEP") {
        Ok(v) => text.replace("restep_tilt = 0.15\n", &format!("restep_tilt = {v}\n")).replace("restep_tilt = none\n", ""),
        Err(_) => text,
    };
    let sc = Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap_or_else(|e| panic!("{e}"));
    Session::new(sc, SessionOptions { seed: Some(seed), ..Default::default() }).unwrap().run(|_| {}).unwrap()
}

/// A row of the per-seed table: steps, landings on a stone, first-touch cases, fall.
fn row(seed: u64, compliance: bool, s: &RunSummary) -> (usize, usize, bool) {
    let w = s.walking.as_ref().unwrap();
    let fell = s.failure.is_some() || s.min_base_height < 0.55;
    eprintln!(
        "seed {seed} compliance {compliance}: steps {} on stone {} | flat {} one {} two {} re-step {} | fell {fell} {}",
        w.steps(), w.on_obstacle, w.flat, w.one_point, w.two_points, w.resteps, s.failure.as_deref().unwrap_or("")
    );
    (w.steps(), w.on_obstacle, fell)
}

#[test]
#[ignore = "tool: the per-seed table (ROUGH_SEEDS, ROUGH_DURATION, ROUGH_OFF)"]
fn rough_table() {
    let seeds: Vec<u64> = std::env::var("ROUGH_SEEDS").unwrap_or("1 2 3 4 5".into()).split_whitespace().map(|s| s.parse().unwrap()).collect();
    let d: f64 = std::env::var("ROUGH_DURATION").ok().and_then(|v| v.parse().ok()).unwrap_or(16.0);
    let modes: &[bool] = if std::env::var_os("ROUGH_OFF").is_some() { &[true, false] } else { &[true] };
    for &c in modes {
        for &seed in &seeds {
            row(seed, c, &rough(seed, c, d));
        }
    }
}

/// Steps landed per seed 1–5 with compliance and re-steps on, as measured at this commit (the
/// issue asks for ≥ 10 without a fall: not reached; seeds 1 and 4 pass 10 steps (14, 15), then
/// diverge; seeds 2, 3, 5 diverge or fall before; seed 2 took 6 before the stance's support
/// growth, `[walking] grow_support`). Seed 4 took 17 before the simulator's
/// sticking polish (`osid_sim::contact_solver`): the same contact conditions met exactly, a
/// different split of each sole's load between its corners, and that chaotic run diverges two
/// steps earlier; the other nine runs are unchanged.
const REACHED: [usize; 5] = [14, 9, 6, 15, 9];
/// Steps landed per seed 1–5 with compliance off (all fall).
const REACHED_OFF: [usize; 5] = [4, 2, 2, 6, 7];

/// The five seeded layouts, compliance on and off: every landing logged with its case; the
/// steps reached on and off (one step of slack per seed for floating-point drift across
/// machines), a landing on a stone in every layout and at least 30 % of them on a stone in all,
/// re-steps taken, and more steps with compliance than without. The requirement itself
/// (≥ 10 steps, no fall) is not met yet: the runs are counted as falls here and the table
/// printed.
#[test]
fn rough_seeds_with_compliance_walk_farther_than_without() {
    let (mut on, mut off, mut resteps, mut fell_off, mut on_stones) = (0, 0, 0, 0, 0);
    for seed in 1..=5u64 {
        let s = rough(seed, true, 16.0);
        let (steps, stones, _) = row(seed, true, &s);
        let w = s.walking.as_ref().unwrap();
        assert_eq!(w.landings.len(), w.flat + w.one_point + w.two_points + w.resteps, "every landing has its case");
        assert!(steps + 1 >= REACHED[seed as usize - 1], "seed {seed}: {steps} steps (reached {})\n{}", REACHED[seed as usize - 1], s.report());
        assert!(stones >= 1, "seed {seed}: no landing on a stone\n{}", s.report());
        (on, resteps, on_stones) = (on + steps, resteps + w.resteps, on_stones + stones);
        let s = rough(seed, false, 16.0);
        let (steps, _, fell) = row(seed, false, &s);
        let reached = REACHED_OFF[seed as usize - 1];
        assert!(steps.abs_diff(reached) <= 1, "seed {seed}, compliance off: {steps} steps (reached {reached})\n{}", s.report());
        (off, fell_off) = (off + steps, fell_off + fell as usize);
    }
    eprintln!("compliance on: {on} steps ({on_stones} on a stone), {resteps} re-steps; off: {off} steps, {fell_off} of 5 fell");
    assert!(10 * on_stones >= 3 * on, "{on_stones} of {on} landings on a stone");
    assert!(resteps >= 2, "{resteps} re-steps");
    assert!(on >= off + 5, "compliance on {on} steps, off {off}");
}
