//! Command line of the `osid` binary (clap): one subcommand per module.
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};
use osid_scenario::choice::Choice;

mod info;
mod plot;
mod recover;
mod run;

const EXAMPLES: &str = "Examples:
  osid info robots/hrp2c/hrp2c.urdf
  osid run scenarios/reach.toml --out run.mcap --plots plots --force
  osid run scenarios/walk_rough.toml --seed=3 --backend rapier
  osid plot run.mcap --out plots
  osid recover killed.mcap fixed.mcap

`osid <COMMAND> --help` lists the options of each command; `--opt value` and `--opt=value` both work.";

/// Whole-body inverse dynamics for humanoids: model checks, closed-loop scenario runs, figures
/// of a run log.
#[derive(Parser, Debug)]
#[command(name = "osid", version, arg_required_else_help = true, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print a model (joints, limits, bodies, masses, frames) and run a dynamics self-check.
    Info(info::InfoArgs),
    /// Run a scenario closed loop in the simulator, log every tick to MCAP (Foxglove), check it.
    Run(run::RunArgs),
    /// Render the figures of a run log (joints, forces, CoM, timing; walking, swing, stepping).
    Plot(plot::PlotArgs),
    /// Re-index a log cut by a crash, so that seeking MCAP readers open it.
    Recover(recover::RecoverArgs),
}

/// Parses the process's arguments (help, version and bad usage exit here, as clap does) and
/// runs the command; returns the process exit code.
pub fn run() -> Result<i32, String> {
    match Cli::parse().command {
        Command::Info(a) => info::run(a),
        Command::Run(a) => run::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Recover(a) => recover::run(a),
    }
}

/// A value parser that accepts the spellings of the scenario choice `T` (the scenario file's,
/// [`osid_scenario::choice`]: one spelling per value), less `skip`, plus `extra`; the help
/// lists them.
fn choice<T: Choice>(skip: &[&str], extra: &[&'static str]) -> impl TypedValueParser<Value = String> {
    let names = T::NAMES.iter().copied().filter(|n| !skip.contains(n)).chain(extra.iter().copied());
    PossibleValuesParser::new(names.collect::<Vec<_>>())
}
