//! Logging overhead per tick on the flagship closed loop (scenarios/reach.toml: hrp2c, two feet,
//! limits, CoM, hand, gaze, posture; native simulator, torque control), measured in the same run:
//!
//! * `tick/no_log`: one closed-loop tick (controller solve + simulator step + bookkeeping);
//! * `tick/mcap`: the same with the MCAP recorder (the control path fills a recycled frame and
//!   queues it; encoding, compression and writing happen on the writer thread);
//! * `controller_only`: the controller solve alone (the denominator of the 10 % target).
//!
//! The run starts after 3 s of simulated time (hand and gaze tasks active, steady state).
//! `cargo bench -p osid-benches --bench logging`
use criterion::{Criterion, criterion_group, criterion_main};
use osid_scenario::{Scenario, Session, SessionOptions};
use std::time::{Duration, Instant};

fn session(out: Option<std::path::PathBuf>) -> Session {
    let root = osid_benches::repo_root();
    let path = root.join("scenarios/reach.toml");
    // Endless: drop the stop step, long duration.
    let text = std::fs::read_to_string(&path).unwrap().replace("stop = true", "").replace("duration = 5.0", "duration = 10000.0");
    let sc = Scenario::from_str(&text, &path, &root.join("scenarios")).unwrap();
    let mut s = Session::new(sc, SessionOptions { out, force: true, ..Default::default() }).unwrap();
    for _ in 0..3000 {
        s.step().unwrap();
    }
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("logging");
    g.sample_size(30).measurement_time(Duration::from_secs(6));
    let mut plain = session(None);
    g.bench_function("tick/no_log", |b| b.iter(|| plain.step().unwrap()));
    let dir = std::env::temp_dir().join(format!("osid-bench-logging-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut logged = session(Some(dir.join("bench.mcap")));
    g.bench_function("tick/mcap", |b| b.iter(|| logged.step().unwrap()));
    // Controller alone at a fixed state.
    let (q, v) = (plain.q().to_vec(), plain.v().to_vec());
    let t0 = plain.time();
    g.bench_function("controller_only", |b| {
        b.iter_custom(|n| {
            let ctrl = plain.controller_mut();
            let start = Instant::now();
            for k in 0..n {
                ctrl.solve(&q, &v, t0 + k as f64 * 1e-9).unwrap();
            }
            start.elapsed()
        })
    });
    g.finish();
    drop(logged);
    std::fs::remove_dir_all(&dir).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
