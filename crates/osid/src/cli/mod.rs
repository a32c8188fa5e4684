//! Command dispatch of the `osid` binary.
mod info;

const USAGE: &str = "usage:
  osid info <model.urdf> [--fixed-base] [--package-dir DIR]...
      Print the model (joints, limits, bodies, masses, frames) and run a dynamics self-check.";

/// Runs the command line; returns the process exit code.
pub fn run(args: &[String]) -> Result<i32, String> {
    match args.first().map(String::as_str) {
        Some("info") => info::run(&args[1..]),
        Some("-h") | Some("--help") | None => {
            println!("{USAGE}");
            Ok(if args.is_empty() { 2 } else { 0 })
        }
        Some(other) => Err(format!("unknown command '{other}'\n{USAGE}")),
    }
}
