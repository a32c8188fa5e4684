//! `osid recover CUT.mcap FIXED.mcap`: re-indexes a log cut by a crash (osid-capture's
//! `recover`), so that seeking MCAP readers (Foxglove, `mcap` tools, Python's `make_reader`)
//! open it.
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct RecoverArgs {
    /// The cut log (a killed run's: no summary section).
    pub cut: PathBuf,
    /// The complete, indexed copy to write (replaced if it exists; not the input).
    pub fixed: PathBuf,
}

pub fn run(a: RecoverArgs) -> Result<i32, String> {
    let r = osid::capture::recover(&a.cut, &a.fixed).map_err(|e| e.to_string())?;
    let last = match r.last_log_time_ns {
        Some(ns) => format!("up to t = {:.3} s", ns as f64 * 1e-9),
        None => "no messages".into(),
    };
    let why = r.stop_reason.map(|s| format!(" ({} was cut: {s})", a.cut.display())).unwrap_or_default();
    println!("{}: {} messages on {} channels, {last}{why}", a.fixed.display(), r.messages, r.channels);
    Ok(0)
}
