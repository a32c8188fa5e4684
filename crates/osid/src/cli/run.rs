//! `osid run <scenario.toml> --out run.mcap [--plots DIR] [--force] [--backend native|rapier]
//! [--mode torque|kinematic] [--formulation reduced|full|reduced_explicit_force] [--duration S] [--seed N]
//! [--quiet]`: runs a scenario closed loop, logs every tick to MCAP, prints the run summary and
//! exits 0 when every check passed, 1 when the run failed or a check failed.
use osid_scenario::{Scenario, Session, SessionOptions};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

/// The MuJoCo plant lives in the Python package (the `mujoco` bindings): this command only says
/// where.
const MUJOCO: &str = "--backend mujoco: the MuJoCo plant runs from Python (osid.mujoco, the `mujoco` package): \
                      `python -m osid run SCENARIO --backend mujoco [--out run.mcap]` (pip install 'osid[mujoco]')";

/// The command line of `osid run`.
struct RunArgs {
    scenario: PathBuf,
    opts: SessionOptions,
    plots: Option<PathBuf>,
    quiet: bool,
}

fn parse(args: &[String]) -> Result<RunArgs, String> {
    let mut scenario: Option<PathBuf> = None;
    let mut opts = SessionOptions::default();
    let mut plots: Option<PathBuf> = None;
    let mut quiet = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = |name: &str| it.next().cloned().ok_or_else(|| format!("{name} needs a value"));
        match a.as_str() {
            "--out" | "-o" => opts.out = Some(val("--out")?.into()),
            "--plots" => plots = Some(val("--plots")?.into()),
            "--force" | "-f" => opts.force = true,
            "--backend" => {
                let b = val("--backend")?;
                if b == "mujoco" {
                    return Err(MUJOCO.into());
                }
                opts.backend = Some(b)
            }
            "--mode" => opts.mode = Some(val("--mode")?),
            "--formulation" => opts.formulation = Some(val("--formulation")?),
            "--duration" => {
                let d = val("--duration")?;
                opts.duration = Some(d.parse::<f64>().ok().filter(|x| *x > 0.0).ok_or(format!("--duration: not a positive number: {d}"))?);
            }
            "--seed" => {
                let d = val("--seed")?;
                opts.seed = Some(d.parse::<u64>().map_err(|_| format!("--seed: not a non-negative integer: {d}"))?);
            }
            "--quiet" | "-q" => quiet = true,
            s if s.starts_with('-') => return Err(format!("run: unknown option {s}")),
            s => {
                if scenario.is_some() {
                    return Err("run: one scenario file".into());
                }
                scenario = Some(s.into())
            }
        }
    }
    let scenario = scenario.ok_or("usage: osid run <scenario.toml> --out run.mcap [--plots DIR] [--force]")?;
    Ok(RunArgs { scenario, opts, plots, quiet })
}

pub fn run(args: &[String]) -> Result<i32, String> {
    let RunArgs { scenario: path, opts, plots, quiet } = parse(args)?;
    if let Some(out) = &opts.out
        && out.exists()
        && !opts.force
    {
        return Err(format!("{} exists; pass --force to overwrite it", out.display()));
    }
    let sc = Scenario::from_file(&path).map_err(|e| e.to_string())?;
    let session = Session::new(sc, opts.clone()).map_err(|e| e.to_string())?;
    let tty = std::io::stderr().is_terminal();
    let summary = session
        .run(progress_printer(quiet, tty))
        .map_err(|e| e.to_string())?;
    if tty && !quiet {
        eprintln!();
    }
    print!("{}", summary.report());
    if let (Some(dir), Some(out)) = (&plots, &opts.out) {
        super::plot::render(out, dir)?;
    } else if plots.is_some() {
        return Err("--plots needs --out (the figures are rendered from the log)".into());
    }
    Ok(if summary.passed() { 0 } else { 1 })
}

/// The run's progress on stderr: a bar on a terminal, a line per tenth otherwise, nothing when
/// quiet.
fn progress_printer(quiet: bool, tty: bool) -> impl FnMut(osid_scenario::Progress) {
    let mut last_decile = usize::MAX;
    move |p| {
        if quiet {
            return;
        }
        let frac = p.tick as f64 / p.ticks.max(1) as f64;
        if tty {
            let n = (frac * 40.0) as usize;
            eprint!("\r[{}{}] {:3.0}%  t = {:.2} s", "#".repeat(n), " ".repeat(40 - n.min(40)), 100.0 * frac, p.t);
            let _ = std::io::stderr().flush();
        } else if (frac * 10.0) as usize != last_decile {
            last_decile = (frac * 10.0) as usize;
            eprintln!("  {:3.0}%  t = {:.2} s", 100.0 * frac, p.t);
        }
    }
}
