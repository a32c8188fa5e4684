//! Command dispatch of the `osid` binary.
mod info;
mod plot;
mod run;

const USAGE: &str = "usage:
  osid info <model.urdf> [--fixed-base] [--package-dir DIR]...
      Print the model (joints, limits, bodies, masses, frames) and run a dynamics self-check.
  osid run <scenario.toml> --out run.mcap [--plots DIR] [--force] [--backend native|rapier]
           [--mode torque|kinematic] [--formulation reduced|full|reduced_explicit_force] [--duration S] [--seed N]
      Run a scenario closed loop in the simulator, log every tick to MCAP (Foxglove), check it.
      (MuJoCo: `python -m osid run <scenario.toml> --backend mujoco`.)
  osid plot run.mcap [--out DIR]
      Render joints.png, forces.png, com.png and timing.png (and walking.png, swing.png for a
      walking run) from a run log (matplotlib).";

/// Runs the command line; returns the process exit code.
pub fn run(args: &[String]) -> Result<i32, String> {
    match args.first().map(String::as_str) {
        Some("info") => info::run(&args[1..]),
        Some("run") => run::run(&args[1..]),
        Some("plot") => plot::run(&args[1..]),
        Some("-h") | Some("--help") | None => {
            println!("{USAGE}");
            Ok(if args.is_empty() { 2 } else { 0 })
        }
        Some(other) => Err(format!("unknown command '{other}'\n{USAGE}")),
    }
}
