//! The figures of a run log, in the style of the thesis's figures, written as SVG (plotters):
//! what `osid plot` and Python's `osid.plot.render` draw. One module per figure; each reads the
//! log ([`crate::LogReader`]) and returns a [`Figure`], or `None` when the log has no data for
//! it.
//!
//! - `joints.svg`: normalized joint positions (q − lower)/(upper − lower) with the limits and
//!   the limit events (thesis Fig. 4.3);
//! - `forces.svg`: vertical contact forces, controller (solid) and simulator (dashed), m·g,
//!   contact changes (Fig. 4.4);
//! - `com.svg`: CoM and capture-point ground traces with the support polygons (Fig. 4.41);
//! - `timing.svg`: compute time per tick against the 4.5 ms budget (Fig. 4.6);
//! - `walking.svg`, `swing.svg`: a walk's footprints, CoM and ZMP, and the swing feet
//!   (Fig. 4.34);
//! - `stepping.svg`: a capture-point step (§4.5.2): support polygons, CoM and CP, top view and
//!   x over time.
use std::path::{Path, PathBuf};

use crate::error::{CaptureError, Result};
use crate::reader::LogReader;

mod com;
mod data;
mod draw;
mod forces;
mod joints;
mod stepping;
mod timing;
mod walking;

pub use draw::{Dash, Figure, Item, LegendAt, Mark, Marker, Panel, Style};

/// The figures, in the order they are written.
pub const FIGURES: [&str; 7] = ["joints", "forces", "com", "timing", "walking", "swing", "stepping"];

/// The figure `name` of the log (`None`: no data for it).
pub fn figure(log: &LogReader, name: &str) -> Result<Option<Figure>> {
    match name {
        "joints" => joints::figure(log),
        "forces" => forces::figure(log),
        "com" => com::figure(log),
        "timing" => timing::figure(log),
        "walking" => walking::footprints(log),
        "swing" => walking::swing(log),
        "stepping" => stepping::figure(log),
        _ => Err(CaptureError::InvalidInput(format!("unknown figure `{name}` (one of {})", FIGURES.join(", ")))),
    }
}

/// Writes `<name>.svg` into `out_dir` (created) for each figure of `only` (all when empty)
/// that has data; returns the figures written, with their paths.
pub fn render(log: &LogReader, out_dir: &Path, only: &[&str]) -> Result<Vec<(String, PathBuf)>> {
    let names: Vec<&str> = if only.is_empty() { FIGURES.to_vec() } else { only.to_vec() };
    if let Some(bad) = names.iter().find(|n| !FIGURES.contains(n)) {
        return Err(CaptureError::InvalidInput(format!("unknown figure `{bad}` (one of {})", FIGURES.join(", "))));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| CaptureError::io(out_dir, e))?;
    let mut written = Vec::new();
    for name in names {
        if let Some(fig) = figure(log, name)? {
            let path = out_dir.join(format!("{name}.svg"));
            fig.write_svg(&path)?;
            written.push((name.to_string(), path));
        }
    }
    Ok(written)
}
