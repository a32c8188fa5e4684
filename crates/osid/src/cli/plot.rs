//! `osid plot`: the figures of a run log as SVG files (`osid_capture::figures`, rendered in
//! Rust: no Python needed): joints.svg, forces.svg, com.svg, timing.svg; walking.svg and
//! swing.svg for a walking run; stepping.svg for a capture-point step.
use osid_capture::LogReader;
use osid_capture::figures::{self, FIGURES};
use std::path::{Path, PathBuf};

/// `osid plot`: the figures of a run log.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// The run log (`osid run --out`).
    #[arg(value_name = "RUN.MCAP")]
    log: PathBuf,
    /// Output directory (default: RUN_plots beside the log).
    #[arg(short, long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Only these figures (comma-separated; default: every figure the log has data for).
    #[arg(long, value_name = "NAMES", value_delimiter = ',', value_parser = clap::builder::PossibleValuesParser::new(FIGURES))]
    only: Vec<String>,
}

pub fn run(args: PlotArgs) -> Result<i32, String> {
    let file = args.log;
    let out = args.out.unwrap_or_else(|| file.with_file_name(format!("{}_plots", file.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default())));
    let only: Vec<&str> = args.only.iter().map(String::as_str).collect();
    let n = render_only(&file, &out, &only)?;
    Ok(if n > 0 { 0 } else { 1 })
}

/// Renders every figure of the log `file` into `out` (what `osid run --plots` does).
pub fn render(file: &Path, out: &Path) -> Result<(), String> {
    render_only(file, out, &[]).map(|_| ())
}

/// Renders the figures `only` (all when empty); prints each file written or skipped; returns
/// how many were written.
fn render_only(file: &Path, out: &Path, only: &[&str]) -> Result<usize, String> {
    if !file.exists() {
        return Err(format!("{}: no such file", file.display()));
    }
    let log = LogReader::open(file).map_err(|e| e.to_string())?;
    if log.truncated() {
        eprintln!("{}: truncated log (no footer), using what could be read", file.display());
    }
    let written = figures::render(&log, out, only).map_err(|e| e.to_string())?;
    let names: Vec<&str> = if only.is_empty() { FIGURES.to_vec() } else { only.to_vec() };
    for name in names {
        match written.iter().find(|(n, _)| n == name) {
            Some((_, path)) => println!("{}", path.display()),
            None => println!("{name}: no data, skipped"),
        }
    }
    Ok(written.len())
}
