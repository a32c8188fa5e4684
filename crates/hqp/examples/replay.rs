//! Replays a recorded sequence of hierarchies (e.g. the TALOS controller's, one per tick)
//! through one warm-started solver, as the controller does.
//!
//! `cargo run --release -p osid-hqp --example replay -- SEQ.bin [ticks] [out.bin|-] [ref.bin]`
//!
//! File format: [`osid_hqp::record`] (one record per tick).
//! `out.bin` receives each tick's `x` and slack norms; with `ref.bin` (an earlier
//! `out.bin`) the largest differences are printed. With `OSID_REPLAY_COLD=1` every tick is also
//! solved cold (a second solver without warm start), and the ticks where the warm solve is
//! lexicographically worse (the first level whose slack norm differs by more than
//! 1e-6·max(1, cold) is larger warm) are listed, up to the first damped level when the damping is anchored at the stage's start
//! (such a level's solution depends on where its stage starts, so warm and cold differ there by
//! design). `OSID_REPLAY_ANCHOR=reference` anchors it at the reference; `OSID_REPLAY_EACH=1`
//! prints every record. For instruction counts:
//! `valgrind --tool=callgrind --toggle-collect='*ActiveSetSolver*solve*' target/release/examples/replay SEQ.bin 400`.
use osid_hqp::{ActiveSetSolver, Options, Status};
use std::io::{Read, Write};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: replay SEQ.bin [ticks] [out.bin|-] [ref.bin]");
    let ticks: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(usize::MAX);
    let mut bytes = Vec::new();
    std::fs::File::open(path).unwrap().read_to_end(&mut bytes).unwrap();
    let hs = osid_hqp::record::read(&bytes, ticks).unwrap_or_else(|e| panic!("{path}: {e}"));
    let h0 = &hs[0];
    let n = h0.n();
    eprint!("{} hierarchies, n = {n}, levels:", hs.len());
    for l in h0.levels() {
        // columns touched by the level
        let mut used = vec![false; n];
        let mut ineq = 0;
        for i in 0..l.rows() {
            for (j, v) in l.row(i).iter().enumerate() {
                if *v != 0.0 {
                    used[j] = true;
                }
            }
            if l.lo()[i] != l.hi()[i] {
                ineq += 1;
            }
        }
        let last = used.iter().rposition(|&u| u).map(|v| v + 1).unwrap_or(0);
        eprint!(" [{} rows, {} ineq, {} cols used, last {}, damping {:.1e}]", l.rows(), ineq, used.iter().filter(|&&u| u).count(), last, l.damping());
    }
    eprintln!();
    // OSID_REPLAY_ANCHOR=reference: damped levels anchored at the reference (the scenario files'
    // `damping_anchor = "reference"`).
    let anchor = match std::env::var("OSID_REPLAY_ANCHOR").as_deref() {
        Ok("reference") => osid_hqp::DampingAnchor::Reference,
        _ => osid_hqp::DampingAnchor::Start,
    };
    // OSID_REPLAY_NO_WARM=1: every record solved cold by the main solver (its x is written out).
    let warm_start = std::env::var_os("OSID_REPLAY_NO_WARM").is_none();
    let opts = Options { damping_anchor: anchor, warm_start, ..Options::default() };
    let mut s = ActiveSetSolver::new(h0, opts);
    // OSID_REPLAY_COLD=1: also solve every tick cold and report ticks where the warm solve is
    // lexicographically worse (first level whose slack norm exceeds the cold one's).
    let check_cold = std::env::var_os("OSID_REPLAY_COLD").is_some();
    // OSID_REPLAY_EACH=1: every record's time, iterations and iterations per stage.
    let each = std::env::var_os("OSID_REPLAY_EACH").is_some();
    let mut cold = ActiveSetSolver::new(h0, Options { warm_start: false, ..opts });
    let mut worse = 0usize;
    let mut out: Vec<u8> = Vec::new();
    let mut t = Vec::with_capacity(hs.len());
    let mut its = 0usize;
    let mut per = vec![0usize; h0.num_levels() + 1];
    let mut not_opt = 0;
    for (k, h) in hs.iter().enumerate() {
        let t0 = Instant::now();
        let so = s.solve(h).unwrap();
        t.push(t0.elapsed().as_secs_f64() * 1e6);
        if each {
            eprintln!("record {k}: n {} {:.1} us {} it {:?}", h.n(), t[t.len() - 1], so.iterations, so.level_iterations);
        }
        if so.iterations > 100 || so.status != Status::Optimal {
            eprintln!("record {k}: {} iterations ({:?}), per stage {:?}", so.iterations, so.status, so.level_iterations);
        }
        its += so.iterations;
        if check_cold {
            let (wn, wit) = (so.slack_norms.clone(), so.iterations);
            let c = cold.solve(h).unwrap();
            for (lv, (a, b)) in wn.iter().zip(&c.slack_norms).enumerate() {
                // A damped level anchored at its stage's start minimizes ‖A x − b‖² + d²‖x − x₀‖²
                // from the x its stage starts at, which a warm and a cold solve reach
                // differently: from it on the two solutions are not comparable. (Anchored at
                // the reference it has one solution: the comparison goes on.)
                if anchor == osid_hqp::DampingAnchor::Start && h.levels()[lv].damping() > 0.0 {
                    break;
                }
                let tol = 1e-6 * b.max(1.0);
                if (a - b).abs() > tol {
                    if a > b {
                        worse += 1;
                        eprintln!("record {k}: warm worse at level {lv}: {a:.4e} vs cold {b:.4e} (warm {wit} it, cold {} it)", c.iterations);
                    }
                    break;
                }
            }
        }
        if so.status != Status::Optimal {
            not_opt += 1;
        }
        for (a, b) in per.iter_mut().zip(&so.level_iterations) {
            *a += b;
        }
        for v in so.x.iter().chain(so.slack_norms.iter()) {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    if check_cold {
        println!("warm lexicographically worse than cold on {worse} of {} ticks", hs.len());
    }
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let k = hs.len() as f64;
    println!(
        "solve median {:.1} us (p10 {:.1}), mean iterations {:.2}, per stage {:?}, not optimal {not_opt}",
        t[t.len() / 2],
        t[t.len() / 10],
        its as f64 / k,
        per.iter().map(|v| format!("{:.2}", *v as f64 / k)).collect::<Vec<_>>()
    );
    if let Some(o) = args.get(3).filter(|s| s.as_str() != "-") {
        std::fs::File::create(o).unwrap().write_all(&out).unwrap();
    }
    if let Some(r) = args.get(4) {
        let mut rb = Vec::new();
        std::fs::File::open(r).unwrap().read_to_end(&mut rb).unwrap();
        let per_tick = n + h0.num_levels();
        let (mut dx, mut ds) = (0.0f64, 0.0f64);
        let mut worst = 0;
        for tk in 0..hs.len().min(rb.len() / 8 / per_tick) {
            let get = |b: &[u8], i: usize| f64::from_le_bytes(b[(tk * per_tick + i) * 8..(tk * per_tick + i + 1) * 8].try_into().unwrap());
            let xn: f64 = (0..n).map(|i| get(&rb, i).powi(2)).sum::<f64>().sqrt().max(1.0);
            for i in 0..n {
                let d = (get(&out, i) - get(&rb, i)).abs() / xn;
                if d > dx {
                    dx = d;
                    worst = tk;
                }
            }
            for i in n..per_tick {
                let a = get(&rb, i);
                ds = ds.max((get(&out, i) - a).abs() / a.abs().max(1.0));
            }
        }
        println!("vs reference: max |Δx|/‖x‖ {dx:.2e} (tick {worst}), max slack-norm difference (relative) {ds:.2e}");
    }
}
