//! The default run log stays under 1.5 MB per simulated second (the 3D topics at 100 Hz, plot
//! numbers with 6 significant digits), measured on the armchair's first 6 s (standing, reaching
//! for the armrests, the first descent): the exact log (every topic at every tick, numbers in
//! full) is written beside it for the ratio.
mod common;
use common::*;
use osid_scenario::SessionOptions;

fn log_bytes_per_second(exact_log: bool) -> f64 {
    let out = std::env::temp_dir().join(format!("osid-log-size-{}-{exact_log}.mcap", std::process::id()));
    let duration = 6.0;
    let opts = SessionOptions { out: Some(out.clone()), force: true, duration: Some(duration), exact_log, ..Default::default() };
    let s = run_file_with("scenarios/armchair.toml", opts);
    assert!(s.ticks >= 5999, "{}", s.report());
    let bytes = std::fs::metadata(&out).unwrap().len();
    let log = osid_capture::LogReader::open(&out).unwrap();
    assert!(!log.truncated());
    std::fs::remove_file(&out).unwrap();
    bytes as f64 / duration
}

#[test]
fn default_log_is_at_most_1_5_mb_per_simulated_second() {
    let small = log_bytes_per_second(false);
    let exact = log_bytes_per_second(true);
    eprintln!("armchair 0–6 s: {:.3} MB/s by default, {:.3} MB/s exact", small / 1e6, exact / 1e6);
    assert!(small <= 1.5e6, "{:.3} MB per simulated second", small / 1e6);
    assert!(exact >= 3.0 * small, "exact {exact} against default {small}");
}
