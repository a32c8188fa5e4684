//! `osid run`: runs a scenario closed loop, logs every tick to MCAP, prints the run summary and
//! exits 0 when every check passed, 1 when the run failed or a check failed.
use super::choice;
use indicatif::{ProgressBar, ProgressStyle};
use osid_scenario::{Backend, Mode, Progress, Scenario, Session, SessionOptions};
use osid_tasks::Formulation;
use std::io::IsTerminal;
use std::path::PathBuf;

/// The MuJoCo plant lives in the Python package (the `mujoco` bindings): this command only says
/// where.
const MUJOCO: &str = "--backend mujoco: the MuJoCo plant runs from Python (osid.mujoco, the `mujoco` package): \
                      `python -m osid run SCENARIO --backend mujoco [--out run.mcap]` (pip install 'osid[mujoco]')";

/// `osid run`: the scenario file and the overrides of its settings. Backend, mode and
/// formulation are spelled as in the scenario file.
#[derive(clap::Args, Debug)]
#[command(after_help = "MuJoCo: `python -m osid run SCENARIO --backend mujoco` (the Python package).")]
pub struct RunArgs {
    /// The scenario file (TOML; scenarios/README.md).
    #[arg(value_name = "SCENARIO.TOML")]
    scenario: PathBuf,
    /// Write the run log (MCAP, for Foxglove and `osid plot`) to this file.
    #[arg(short, long, value_name = "RUN.MCAP")]
    out: Option<PathBuf>,
    /// Render the figures of the log into this directory after the run (needs --out).
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Overwrite an existing --out file.
    #[arg(short, long)]
    force: bool,
    /// The plant (default: the scenario's `backend`); `mujoco` runs from Python.
    #[arg(long, value_name = "NAME", value_parser = choice::<Backend>(&["external"], &["mujoco"]))]
    backend: Option<String>,
    /// How the controller drives the robot (default: the scenario's `mode`).
    #[arg(long, value_name = "MODE", value_parser = choice::<Mode>(&[], &[]))]
    mode: Option<String>,
    /// The controller's formulation (default: the scenario's `formulation`).
    #[arg(long, value_name = "NAME", value_parser = choice::<Formulation>(&[], &[]))]
    formulation: Option<String>,
    /// Run for S seconds instead of the scenario's duration.
    #[arg(long, value_name = "S", value_parser = positive)]
    duration: Option<f64>,
    /// Reseed the scene's random generators (overrides `[scene] seed`).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Log every topic at every tick with numbers in full (default: the 3D topics at 100 Hz,
    /// plot numbers with 6 significant digits; about 4× smaller).
    #[arg(long)]
    exact_log: bool,
    /// No progress output.
    #[arg(short, long)]
    quiet: bool,
}

fn positive(s: &str) -> Result<f64, String> {
    s.parse::<f64>().ok().filter(|x| *x > 0.0).ok_or(format!("not a positive number: {s}"))
}

impl RunArgs {
    fn session_options(&self) -> Result<SessionOptions, String> {
        if self.backend.as_deref() == Some("mujoco") {
            return Err(MUJOCO.into());
        }
        if self.plots.is_some() && self.out.is_none() {
            return Err("--plots needs --out (the figures are rendered from the log)".into());
        }
        Ok(SessionOptions {
            out: self.out.clone(),
            force: self.force,
            backend: self.backend.clone(),
            mode: self.mode.clone(),
            formulation: self.formulation.clone(),
            duration: self.duration,
            seed: self.seed,
            exact_log: self.exact_log,
            ..Default::default()
        })
    }
}

pub fn run(args: RunArgs) -> Result<i32, String> {
    let opts = args.session_options()?;
    if let Some(out) = &opts.out
        && out.exists()
        && !opts.force
    {
        return Err(format!("{} exists; pass --force to overwrite it", out.display()));
    }
    let sc = Scenario::from_file(&args.scenario).map_err(|e| e.to_string())?;
    let session = Session::new(sc, opts.clone()).map_err(|e| e.to_string())?;
    let mut progress = Reporter::new(args.quiet, std::io::stderr().is_terminal());
    let summary = session.run(|p| progress.tick(p));
    progress.finish();
    let summary = summary.map_err(|e| e.to_string())?;
    print!("{}", summary.report());
    if let (Some(dir), Some(out)) = (&args.plots, &opts.out) {
        super::plot::render(out, dir)?;
    }
    Ok(if summary.passed() { 0 } else { 1 })
}

/// The run's progress on stderr: a bar on a terminal (indicatif), a line per tenth otherwise
/// (logs, CI), nothing when quiet.
enum Reporter {
    Quiet,
    Bar(ProgressBar),
    Lines { decile: usize },
}

impl Reporter {
    fn new(quiet: bool, tty: bool) -> Reporter {
        match (quiet, tty) {
            (true, _) => Reporter::Quiet,
            (false, true) => {
                let bar = ProgressBar::new(0);
                let style = ProgressStyle::with_template("[{bar:40}] {percent:>3}%  {msg}  ({elapsed} elapsed, ~{eta} left)");
                if let Ok(style) = style {
                    bar.set_style(style.progress_chars("#>-"));
                }
                Reporter::Bar(bar)
            }
            (false, false) => Reporter::Lines { decile: usize::MAX },
        }
    }

    fn tick(&mut self, p: Progress) {
        match self {
            Reporter::Quiet => {}
            Reporter::Bar(bar) => {
                bar.set_length(p.ticks as u64);
                bar.set_position(p.tick as u64);
                bar.set_message(format!("t = {:.2} s", p.t));
            }
            Reporter::Lines { decile } => {
                let frac = p.tick as f64 / p.ticks.max(1) as f64;
                if (frac * 10.0) as usize != *decile {
                    *decile = (frac * 10.0) as usize;
                    eprintln!("  {:3.0}%  t = {:.2} s", 100.0 * frac, p.t);
                }
            }
        }
    }

    fn finish(&self) {
        if let Reporter::Bar(bar) = self {
            bar.finish();
        }
    }
}
