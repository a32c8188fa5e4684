//! Writes a scenario's whole tick sequence, bit for bit, so that two builds can be compared with
//! `cmp`: per tick the time, the active-set iterations, the solver's `x`, `q̈`, `τ`, `f` and the
//! plant's `q` and `v`, as little-endian f64 (iterations as f64). Used to show that a refactor
//! changes no arithmetic.
//!
//! ```sh
//! cargo run --release -p osid-benches --example tick_dump -- scenarios/armchair.toml armchair.bin [reduced|full|reduced_explicit_force]
//! ```
use osid_scenario::{Scenario, Session, SessionOptions};
use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args.first().map(String::as_str).unwrap_or("scenarios/reach.toml");
    let out = args.get(1).map(String::as_str).unwrap_or("ticks.bin");
    let formulation = args.get(2).cloned();
    let sc = Scenario::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    let opts = SessionOptions { formulation, ..Default::default() };
    let mut s = Session::new(sc, opts).unwrap_or_else(|e| panic!("{e}"));
    let mut w = std::io::BufWriter::new(std::fs::File::create(out).unwrap());
    let mut ticks = 0usize;
    let put = |w: &mut std::io::BufWriter<std::fs::File>, v: &[f64]| {
        w.write_all(&(v.len() as u64).to_le_bytes()).unwrap();
        for x in v {
            w.write_all(&x.to_le_bytes()).unwrap();
        }
    };
    while s.step().unwrap_or_else(|e| panic!("{e}")) {
        let c = s.controller();
        let o = c.output();
        put(&mut w, &[s.time(), o.iterations as f64]);
        put(&mut w, c.last_x());
        put(&mut w, o.qdd.as_slice());
        put(&mut w, o.tau.as_slice());
        put(&mut w, o.f.as_slice());
        put(&mut w, s.q());
        put(&mut w, s.v());
        ticks += 1;
    }
    let summary = s.finish().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{path}: {ticks} ticks written to {out}; checks passed: {}", summary.passed());
}
