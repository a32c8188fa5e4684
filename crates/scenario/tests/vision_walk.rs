//! Walking over the rough_walk layouts with and without the vision-aided landing (§4.4.4,
//! `[walking] vision`): every landing's impact speed and peak normal force as the plant measured
//! them (`walk::impact`), on the stones and on the flat ground.
mod common;
use common::*;
use osid_scenario::walk::impact::{Impact, mean_max};
use osid_scenario::{RunSummary, Scenario, Session, SessionOptions};

fn scenario(vision: bool) -> Scenario {
    let text = std::fs::read_to_string(root().join("scenarios/walk_rough.toml")).unwrap().replace("../", "");
    let text = if vision { text.replace("[walking]\n", "[walking]\nvision = true\n") } else { text };
    Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap_or_else(|e| panic!("{e}"))
}

fn walk(seed: u64, vision: bool) -> RunSummary {
    Session::new(scenario(vision), SessionOptions { seed: Some(seed), ..Default::default() }).unwrap().run(|_| {}).unwrap()
}

/// The walk with the map fused during the run (the camera tilted 1.2 rad down, so it sees the
/// ground from ~0.1 m ahead of the head).
fn walk_during(seed: u64) -> RunSummary {
    let text = with_vision("vision_fusion = \"during\"\nvision_tilt = 1.2\n");
    let sc = Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap();
    Session::new(sc, SessionOptions { seed: Some(seed), ..Default::default() }).unwrap().run(|_| {}).unwrap()
}

/// The landings of a run up to its end (a fall or divergence ends it): those whose 100 ms window
/// closed.
fn landings(s: &RunSummary) -> Vec<Impact> {
    s.walking.as_ref().unwrap().impacts.iter().filter(|i| i.complete).cloned().collect()
}

/// Mean and max of impact speed and peak force, and the count, of `x`.
fn stats(x: &[&Impact]) -> ([f64; 4], usize) {
    let (vm, vx, n) = mean_max(x.iter().map(|i| i.speed));
    let (fm, fx, _) = mean_max(x.iter().map(|i| i.peak_force));
    ([vm, vx, fm, fx], n)
}

#[test]
#[ignore = "tool: the per-landing table (VISION_SEEDS, default 1-5)"]
fn vision_table() {
    let seeds: Vec<u64> = std::env::var("VISION_SEEDS").unwrap_or("1 2 3 4 5".into()).split_whitespace().map(|s| s.parse().unwrap()).collect();
    for &seed in &seeds {
        for vision in [false, true] {
            let s = walk(seed, vision);
            let w = s.walking.as_ref().unwrap();
            eprintln!("seed {seed} vision {vision}: steps {} | end {:.3} s {}", w.steps(), s.t_end, s.failure.as_deref().unwrap_or("").chars().take(120).collect::<String>());
            for i in &w.impacts {
                let case = w.landings.iter().find(|l| l.step == i.step && l.side == i.side).map_or("-", |l| l.case);
                eprintln!("  step {:2} {:5} t {:.3} speed {:.3} first {:6.0} peak {:7.0} height {:.3} stone {} complete {} case {case}", i.step, i.side, i.t, i.speed, i.first_force, i.peak_force, i.height, i.on_stone, i.complete);
            }
        }
    }
}

/// The landings of a run that the walking stack also landed (a landing record of the same step
/// and foot), up to the run's end, with their window complete; on a stone or not.
fn landed(s: &RunSummary, stone: bool) -> Vec<Impact> {
    let w = s.walking.as_ref().unwrap();
    let recorded = |i: &Impact| w.landings.iter().any(|l| l.step == i.step && l.side == i.side);
    landings(s).into_iter().filter(|i| recorded(i) && i.on_stone == stone).collect()
}

/// Seeds 1–5, vision off and on: every run still ends in a fall or divergence (the rough-ground
/// walking is work in progress, `tests/rough.rs`), so the landings compared are those before it.
/// On the stones, vision lowers the mean impact speed and the mean first-tick force (the impact
/// impulse) and their maxima; the 100 ms peak is printed (it holds the weight shifting onto the
/// foot, which vision does not change). On the flat ground both are the same landings.
#[test]
fn vision_lowers_the_impact_on_stones() {
    let (mut off, mut on, mut during) = (Vec::new(), Vec::new(), Vec::new());
    let (mut flat_off, mut flat_on) = (Vec::new(), Vec::new());
    for seed in 1..=5 {
        let (a, b, c) = (walk(seed, false), walk(seed, true), walk_during(seed));
        eprintln!("seed {seed}: steps off / before / during {} / {} / {}", a.walking.as_ref().unwrap().steps(), b.walking.as_ref().unwrap().steps(), c.walking.as_ref().unwrap().steps());
        off.extend(landed(&a, true));
        on.extend(landed(&b, true));
        during.extend(landed(&c, true));
        flat_off.extend(landed(&a, false));
        flat_on.extend(landed(&b, false));
    }
    let row = |name: &str, x: &[Impact]| {
        let (v, n) = stats(&x.iter().collect::<Vec<_>>());
        let (f1, f1x, _) = mean_max(x.iter().map(|i| i.first_force));
        eprintln!("| {name} | {n} | {:.3} | {:.3} | {f1:.0} | {f1x:.0} | {:.0} | {:.0} |", v[0], v[1], v[2], v[3]);
        (v, f1, f1x, n)
    };
    eprintln!("| landings | n | speed mean [m/s] | speed max | first-tick force mean [N] | max | 100 ms peak mean [N] | max |");
    let (v_off, f_off, fx_off, n_off) = row("stones, vision off", &off);
    let (v_on, f_on, fx_on, n_on) = row("stones, vision on", &on);
    let (v_during, f_during, _, n_during) = row("stones, vision fused during the run", &during);
    row("flat ground, vision off", &flat_off);
    row("flat ground, vision on", &flat_on);
    assert!(n_off >= 10 && n_on >= 5, "stone landings: {n_off} off, {n_on} on");
    assert!(v_on[0] < 0.6 * v_off[0], "mean impact speed on stones: {:.3} with vision, {:.3} without", v_on[0], v_off[0]);
    assert!(v_on[1] < v_off[1], "max impact speed on stones: {:.3} with vision, {:.3} without", v_on[1], v_off[1]);
    assert!(f_on < 0.6 * f_off, "mean first-tick force on stones: {f_on:.0} N with vision, {f_off:.0} N without");
    assert!(fx_on < fx_off, "max first-tick force on stones: {fx_on:.0} N with vision, {fx_off:.0} N without");
    assert!(v_on[2] < v_off[2], "mean 100 ms peak force on stones: {:.0} N with vision, {:.0} N without", v_on[2], v_off[2]);
    assert!(n_during >= 3 && v_during[0] < 0.6 * v_off[0] && f_during < 0.6 * f_off, "fused during the run: {n_during} stone landings, {:.3} m/s, {f_during:.0} N", v_during[0]);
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

fn with_vision(options: &str) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/walk_rough.toml")).unwrap().replace("../", "");
    text.replace("[walking]\n", &format!("[walking]\nvision = true\n{options}"))
}

/// Fusion during the run (`vision_fusion = "during"`, the worker thread): the walk runs with a
/// frame every 33 ms fused, its stone landings arrive slower than without vision (seed 1), and
/// the same run twice gives the same landings (the fixed latency: no dependence on scheduling).
#[test]
fn the_walk_with_fusion_during_the_run_runs_and_repeats() {
    let text = with_vision("vision_fusion = \"during\"\nvision_tilt = 1.2\n");
    let run = || {
        let sc = Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap();
        Session::new(sc, SessionOptions { seed: Some(1), ..Default::default() }).unwrap().run(|_| {}).unwrap()
    };
    let (a, b) = (run(), run());
    let w = a.walking.as_ref().unwrap();
    eprintln!("{}", a.report());
    let frames = (a.t_end / 0.033) as usize;
    assert!(w.vision_frames + 2 >= frames && w.vision_frames <= frames + 1, "{} frames in {} s", w.vision_frames, a.t_end);
    assert!(w.steps() >= 3, "{}", w.steps());
    assert_eq!(w.impacts, b.walking.as_ref().unwrap().impacts);
    let off = walk(1, false);
    let speed = |s: &RunSummary| stats(&landed(s, true).iter().collect::<Vec<_>>()).0[0];
    assert!(!landed(&a, true).is_empty());
    assert!(speed(&a) < speed(&off), "{} vs {}", speed(&a), speed(&off));
}

/// Bad vision options are errors naming them, at their line: a camera frame the model does not
/// have, a grid above the memory cap, a fusion mode that does not exist, a voxel ≤ 0.
#[test]
fn bad_vision_options_are_clear_errors() {
    let err = |options: &str| {
        let sc = Scenario::from_str(&with_vision(options), std::path::Path::new("walk_rough.toml"), &root()).and_then(|sc| Session::new(sc, SessionOptions::default()).map(|_| ()));
        format!("{}", sc.expect_err(options))
    };
    let e = err("vision_camera = \"eye_camera\"\n");
    assert!(e.contains("walk_rough.toml:") && e.contains("camera frame 'eye_camera' does not exist"), "{e}");
    let e = err("vision_voxel = 0.001\n");
    assert!(e.contains("TSDF grid of 2200 x 900 x 160 voxels") && e.contains("more than the cap of 268435456 bytes"), "{e}");
    let e = err("vision_fusion = \"sometimes\"\n");
    assert!(e.contains("vision_fusion") && e.contains("sometimes"), "{e}");
    let e = err("vision_voxel = -0.01\n");
    assert!(e.contains("vision_voxel must be finite and > 0"), "{e}");
}

/// The reconstructed surface in the run's MCAP log (`/vision/surface`, `foxglove.PointCloud`,
/// `x y z` as `f32`): during the run, one cloud a second from the first published map on (2.5 s:
/// at 0.03, 1.03, 2.03 s), growing as frames are fused, with points on the stones' tops; before
/// the run, one cloud; without vision, no such topic.
#[test]
fn the_surface_is_in_the_log() {
    use osid_capture::foxglove::messages::PointCloud;
    let clouds = |options: Option<&str>, name: &str| {
        let text = match options {
            Some(o) => with_vision(o),
            None => std::fs::read_to_string(root().join("scenarios/walk_rough.toml")).unwrap().replace("../", ""),
        };
        let sc = Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap();
        let out = std::env::temp_dir().join(format!("osid-vision-surface-{name}-{}.mcap", std::process::id()));
        let opts = SessionOptions { out: Some(out.clone()), force: true, duration: Some(2.5), seed: Some(1), ..Default::default() };
        Session::new(sc, opts).unwrap().run(|_| {}).unwrap();
        let log = osid_capture::LogReader::open(&out).unwrap();
        let has_topic = log.topics().iter().any(|t| t.topic == "/vision/surface");
        let c: Vec<(f64, PointCloud)> = if has_topic { log.decode("/vision/surface").unwrap() } else { Vec::new() };
        std::fs::remove_file(&out).ok();
        c
    };
    let points = |c: &PointCloud| -> Vec<[f32; 3]> {
        assert_eq!((c.point_stride, c.fields.len(), c.frame_id.as_str()), (12, 3, "world"));
        c.data.chunks_exact(12).map(|b| std::array::from_fn(|k| f32::from_le_bytes(b[4 * k..4 * k + 4].try_into().unwrap()))).collect()
    };
    let during = clouds(Some("vision_fusion = \"during\"\nvision_tilt = 1.2\n"), "during");
    let times: Vec<f64> = during.iter().map(|(t, _)| *t).collect();
    assert_eq!(times.len(), 3, "{times:?}");
    assert!((times[0] - 0.03).abs() < 1e-6 && (times[1] - 1.03).abs() < 1e-6, "{times:?}");
    let n: Vec<usize> = during.iter().map(|(_, c)| points(c).len()).collect();
    assert!(n[0] > 1000 && n[2] >= n[0], "{n:?}");
    let last = points(&during[2].1);
    assert!(last.iter().any(|p| p[2] > 0.015) && last.iter().all(|p| p[2] > -0.06 && p[2] < 0.1));
    assert_eq!(clouds(Some(""), "before").len(), 1);
    assert!(clouds(None, "off").is_empty());
}

/// The fraction of a run's landed steps whose first touch was flat, and of those on a stone.
fn flat_and_on_stone(s: &RunSummary) -> (usize, usize, usize) {
    let w = s.walking.as_ref().unwrap();
    (w.flat, w.on_obstacle, w.steps())
}

/// Footholds chosen on the reconstructed map (`foothold = true` with `vision = true`: each
/// footstep moved by at most 8 cm along and 4 cm out to where the map shows the sole on one
/// level, pinned in the pattern generator): on seeds 1–5 more first touches are flat than
/// walking blind (measured: 36 of 43, 84 %, against 30 of 52, 58 %) while at least 30 % of the
/// landings are still on a stone (14 of 43). Every run still ends in a fall (`tests/rough.rs`).
#[test]
fn footholds_on_the_map_land_flatter() {
    let text = with_vision("foothold = true\n");
    let (mut on, mut off) = ((0, 0, 0), (0, 0, 0));
    for seed in 1..=5 {
        let sc = Scenario::from_str(&text, std::path::Path::new("walk_rough.toml"), &root()).unwrap();
        let a = Session::new(sc, SessionOptions { seed: Some(seed), ..Default::default() }).unwrap().run(|_| {}).unwrap();
        let b = walk(seed, false);
        let (x, y) = (flat_and_on_stone(&a), flat_and_on_stone(&b));
        eprintln!("seed {seed}: footholds on the map: {} flat, {} on a stone, of {}; blind: {} flat, {} on a stone, of {}", x.0, x.1, x.2, y.0, y.1, y.2);
        on = (on.0 + x.0, on.1 + x.1, on.2 + x.2);
        off = (off.0 + y.0, off.1 + y.1, off.2 + y.2);
    }
    let frac = |a: usize, n: usize| a as f64 / n.max(1) as f64;
    assert!(on.2 >= 30 && off.2 >= 30, "steps: {} with footholds, {} blind", on.2, off.2);
    assert!(frac(on.0, on.2) >= 0.8, "flat first touches with footholds: {} of {}", on.0, on.2);
    assert!(frac(on.0, on.2) > frac(off.0, off.2) + 0.15, "flat: {}/{} with footholds, {}/{} blind", on.0, on.2, off.0, off.2);
    assert!(frac(on.1, on.2) >= 0.3, "on a stone with footholds: {} of {}", on.1, on.2);
}
