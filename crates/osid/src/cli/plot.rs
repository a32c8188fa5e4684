//! `osid plot`: renders the thesis-style figures (joints.png, forces.png,
//! com.png, timing.png; walking.png and swing.png for a walking run) with matplotlib. The plotting code is osid's Python reader and plotter
//! (py/python/osid/{capture,plot}.py), embedded in the binary and run by a Python interpreter:
//! `$OSID_PYTHON`, else the nearest `.venv/bin/python` above the working directory, else
//! `python3`. It needs `mcap`, `mcap-protobuf-support`, `numpy` and `matplotlib`.
use std::path::{Path, PathBuf};
use std::process::Command;

const CAPTURE_PY: &str = include_str!("../../../../py/python/osid/capture.py");
const PLOT_PY: &str = include_str!("../../../../py/python/osid/plot.py");

/// `osid plot`: the figures of a run log.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// The run log (`osid run --out`).
    #[arg(value_name = "RUN.MCAP")]
    log: PathBuf,
    /// Output directory (default: RUN_plots beside the log).
    #[arg(short, long, value_name = "DIR")]
    out: Option<PathBuf>,
}

pub fn run(args: PlotArgs) -> Result<i32, String> {
    let file = args.log;
    let out = args.out.unwrap_or_else(|| file.with_file_name(format!("{}_plots", file.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default())));
    render(&file, &out)?;
    Ok(0)
}

pub fn python() -> PathBuf {
    if let Ok(p) = std::env::var("OSID_PYTHON") {
        return p.into();
    }
    if let Ok(mut d) = std::env::current_dir() {
        loop {
            let cand = d.join(".venv/bin/python");
            if cand.exists() {
                return cand;
            }
            if !d.pop() {
                break;
            }
        }
    }
    "python3".into()
}

pub fn render(file: &Path, out: &Path) -> Result<(), String> {
    if !file.exists() {
        return Err(format!("{}: no such file", file.display()));
    }
    let tmp = std::env::temp_dir().join(format!("osid-plot-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::write(tmp.join("capture.py"), CAPTURE_PY).map_err(|e| e.to_string())?;
    std::fs::write(tmp.join("plot.py"), PLOT_PY).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let py = python();
    let status = Command::new(&py)
        .arg(tmp.join("plot.py"))
        .arg(file)
        .arg("--out")
        .arg(out)
        .status()
        .map_err(|e| format!("cannot run {} ({e}); set OSID_PYTHON to a Python with matplotlib and mcap", py.display()))?;
    let _ = std::fs::remove_dir_all(&tmp);
    if !status.success() {
        return Err(format!(
            "plotting failed ({status}) with {}; it needs mcap, mcap-protobuf-support, numpy and matplotlib (pip install -r requirements-test.txt)",
            py.display()
        ));
    }
    println!("figures in {}", out.display());
    Ok(())
}
