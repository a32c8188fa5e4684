//! Runs a scenario and, at the given ticks, writes the controller's hierarchy to a text file
//! (the format of `crates/hqp/tests/controller_cases.rs`) and compares the dedicated solver
//! (warm, as the controller ran it, and cold) with the Clarabel cascade on it.
//!
//! ```sh
//! cargo run --release -p osid --example dump_hqp -- scenarios/ladder.toml OUT_DIR TICK [TICK…] [--mode kinematic] [--log run.mcap] [--record FROM]
//! ```
//! `--record FROM` also writes every tick's hierarchy from tick `FROM` to the last `TICK` into
//! `OUT_DIR/seq_FROM.bin` ([`osid::hqp::record`]), with each tick's controller iterations in
//! `OUT_DIR/seq_FROM.iters`, for `osid-hqp`'s `examples/replay.rs`.
use osid::hqp::cascade::{self, CascadeOptions};
use osid::hqp::Hierarchy;
use osid::scenario::{Scenario, Session, SessionOptions};
use std::io::Write;
use std::path::Path;

fn write_case(h: &Hierarchy, path: &Path) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    let n = h.n();
    writeln!(f, "n {n}")?;
    for l in h.levels() {
        writeln!(f, "level {} {}", l.rows(), l.name())?;
        for i in 0..l.rows() {
            let fmt = |x: f64| if x == f64::INFINITY { "inf".to_string() } else if x == f64::NEG_INFINITY { "-inf".to_string() } else { format!("{x:e}") };
            write!(f, "{} {}", fmt(l.lo()[i]), fmt(l.hi()[i]))?;
            for v in l.row(i) {
                write!(f, " {v:e}")?;
            }
            writeln!(f)?;
        }
    }
    Ok(())
}

fn fmt_v(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>().join(" ")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut mode = None;
    let mut log = None;
    let mut from: Option<usize> = None;
    let mut pos = vec![];
    let mut i = 0;
    while i < args.len() {
        if args[i] == "--mode" {
            mode = Some(args[i + 1].clone());
            i += 2;
        } else if args[i] == "--record" {
            from = Some(args[i + 1].parse().expect("--record FROM: a tick"));
            i += 2;
        } else if args[i] == "--log" {
            log = Some(std::path::PathBuf::from(&args[i + 1]));
            i += 2;
        } else {
            pos.push(args[i].clone());
            i += 1;
        }
    }
    let path = Path::new(&pos[0]);
    let out = Path::new(&pos[1]);
    std::fs::create_dir_all(out).unwrap();
    let ticks: Vec<usize> = pos[2..].iter().map(|s| s.parse().unwrap()).collect();
    let last = *ticks.iter().max().unwrap();
    let sc = Scenario::from_file(path).unwrap();
    let mut s = Session::new(sc, SessionOptions { mode, out: log, force: true, ..Default::default() }).unwrap();
    let (mut seq, mut iters) = (Vec::new(), String::new());
    for tick in 0..=last {
        if !s.step().unwrap() {
            println!("the run ended at tick {tick} (t = {:.3} s)", s.time());
            break;
        }
        if from.is_some_and(|f| tick >= f) {
            osid::hqp::record::write(s.controller().last_hierarchy(), &mut seq);
            iters.push_str(&format!("{tick} {}\n", s.controller().output().iterations));
        }
        if ticks.contains(&tick) {
            let h = s.controller().last_hierarchy().clone();
            let file = out.join(format!("case_{tick}.txt"));
            write_case(&h, &file).unwrap();
            let warm: Vec<f64> = s.controller().output().tasks.iter().map(|t| t.slack_norm).collect();
            let cold = osid::hqp::solve(&h).unwrap();
            let casc = cascade::solve(&h, &CascadeOptions::default());
            println!("tick {tick}: n {} levels {} → {}", h.n(), h.num_levels(), file.display());
            println!("  controller task slacks: {}", fmt_v(&warm));
            println!("  cold active set: {} ({} it, {:?})", fmt_v(&cold.slack_norms), cold.iterations, cold.status);
            for (k, act) in cold.active.iter().enumerate() {
                let l = h.level(k);
                let ineq: Vec<String> = act.iter().filter(|r| l.lo()[r.row] != l.hi()[r.row]).map(|r| format!("{}{:?}", r.row, r.bound)).collect();
                if !ineq.is_empty() {
                    println!("    level {k} ({}): active inequalities {}", l.name(), ineq.join(" "));
                }
            }
            match casc {
                Ok(c) => println!("  cascade:         {}", fmt_v(&c.slack_norms)),
                Err(e) => println!("  cascade failed: {e}"),
            }
        }
    }
    if let Some(f) = from {
        let p = out.join(format!("seq_{f}.bin"));
        std::fs::write(&p, &seq).unwrap();
        std::fs::write(out.join(format!("seq_{f}.iters")), &iters).unwrap();
        println!("recorded ticks {f}..={last} → {}", p.display());
    }
}
