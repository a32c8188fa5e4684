//! Per-tick controller time along a whole closed-loop scenario (thesis Fig. 4.6), with the
//! machine's noise taken out: the scenario runs `K` times (no log, no plots), every run is the
//! same sequence of controller problems (the native simulator and the controller are
//! deterministic; the runs' active-set iteration counts are checked to agree tick by tick), and
//! each tick's time is the minimum over the runs. One run's maximum on a shared 2-core machine is
//! mostly the scheduler (a tick of 8 iterations measured at 29 ms once); the per-tick minimum is
//! what the controller costs.
//!
//! ```sh
//! cargo run --release -p osid-benches --example case_timing -- scenarios/armchair.toml [runs=3] [reduced|full] [threshold_us=500]
//! ```
//! Prints the median, p99, p99.9 and max of the per-tick minimum of `Timings::total_us` (and of
//! its solve part), the ticks above the threshold with their time, active-set iterations, number
//! of variables and whether the contact set changed on that tick, and a JSON line.
use osid_scenario::{Scenario, Session, SessionOptions};
use std::time::Instant;

struct Tick {
    t: f64,
    total: f64,
    solve: f64,
    iterations: usize,
    n: usize,
}

fn run(path: &str, formulation: Option<&str>) -> Vec<Tick> {
    let sc = Scenario::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    let opts = SessionOptions { formulation: formulation.map(str::to_string), ..Default::default() };
    let mut s = Session::new(sc, opts).unwrap_or_else(|e| panic!("{e}"));
    let mut ticks = Vec::new();
    while s.step().unwrap_or_else(|e| panic!("{e}")) {
        let o = s.controller().output();
        ticks.push(Tick { t: s.time(), total: o.timings.total_us, solve: o.timings.solve_us, iterations: o.iterations, n: o.n_variables });
    }
    ticks
}

fn pct(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    s[((p / 100.0) * (s.len() - 1) as f64).round() as usize]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.first().map(String::as_str).unwrap_or("scenarios/armchair.toml");
    let runs: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(3).max(1);
    let formulation = args.get(2).map(String::as_str).filter(|f| *f == "reduced" || *f == "full");
    let threshold: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(500.0);
    let mut best: Vec<Tick> = Vec::new();
    for r in 0..runs {
        let t0 = Instant::now();
        let ticks = run(path, formulation);
        eprintln!("run {}/{runs}: {} ticks in {:.1} s", r + 1, ticks.len(), t0.elapsed().as_secs_f64());
        if r == 0 {
            best = ticks;
            continue;
        }
        assert_eq!(ticks.len(), best.len(), "run {} has {} ticks, run 1 {}: the runs differ", r + 1, ticks.len(), best.len());
        for (b, k) in best.iter_mut().zip(&ticks) {
            assert!(b.iterations == k.iterations && b.n == k.n, "t = {} s: run {} took {} iterations, run 1 {}: the runs differ", k.t, r + 1, k.iterations, b.iterations);
            b.total = b.total.min(k.total);
            b.solve = b.solve.min(k.solve);
        }
    }
    let total: Vec<f64> = best.iter().map(|t| t.total).collect();
    let solve: Vec<f64> = best.iter().map(|t| t.solve).collect();
    let stats = |v: &[f64]| (pct(v, 50.0), pct(v, 99.0), pct(v, 99.9), v.iter().cloned().fold(0.0, f64::max));
    let (m, p99, p999, mx) = stats(&total);
    let (sm, sp99, sp999, smx) = stats(&solve);
    println!("{path}: {} ticks, per-tick minimum over {runs} runs", best.len());
    println!("  tick  median {m:.1} µs, p99 {p99:.1}, p99.9 {p999:.1}, max {mx:.1}");
    println!("  solve median {sm:.1} µs, p99 {sp99:.1}, p99.9 {sp999:.1}, max {smx:.1}");
    let over: Vec<usize> = (0..best.len()).filter(|&k| best[k].total > threshold).collect();
    println!("  {} ticks above {threshold} µs", over.len());
    for &k in &over {
        let b = &best[k];
        let switch = k > 0 && best[k - 1].n != b.n;
        println!("    t = {:.3} s: {:.1} µs (solve {:.1}), {} iterations, {} variables{}", b.t, b.total, b.solve, b.iterations, b.n, if switch { ", contact set changed" } else { "" });
    }
    let iters: Vec<f64> = best.iter().map(|t| t.iterations as f64).collect();
    println!(
        "{{\"scenario\": \"{path}\", \"runs\": {runs}, \"ticks\": {}, \"median_us\": {m:.2}, \"p99_us\": {p99:.2}, \"p999_us\": {p999:.2}, \"max_us\": {mx:.2}, \"solve_median_us\": {sm:.2}, \"solve_max_us\": {smx:.2}, \"ticks_over\": {}, \"threshold_us\": {threshold}, \"iterations_mean\": {:.2}, \"iterations_max\": {}}}",
        best.len(),
        over.len(),
        iters.iter().sum::<f64>() / iters.len() as f64,
        best.iter().map(|t| t.iterations).max().unwrap_or(0)
    );
}
