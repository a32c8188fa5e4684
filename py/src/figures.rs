//! `osid._osid.render_figures`: the figures of a run log, rendered by osid-capture's figures
//! module (the same code as `osid plot`); `osid.plot.render` calls it.
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;

use crate::convert::err;

/// `render_figures(log, out_dir, only=None) -> {name: path}`: writes `<name>.svg` into
/// `out_dir` for each figure (all, or those named in `only`) that the log has data for.
#[pyfunction]
#[pyo3(signature = (log, out_dir, only=None))]
fn render_figures(py: Python<'_>, log: PathBuf, out_dir: PathBuf, only: Option<Vec<String>>) -> PyResult<BTreeMap<String, String>> {
    let only = only.unwrap_or_default();
    py.detach(|| {
        let reader = osid_capture::LogReader::open(&log).map_err(err)?;
        let names: Vec<&str> = only.iter().map(String::as_str).collect();
        let written = osid_capture::figures::render(&reader, &out_dir, &names).map_err(err)?;
        Ok(written.into_iter().map(|(n, p)| (n, p.display().to_string())).collect())
    })
}

/// The figure names, in the order they are written.
#[pyfunction]
fn figure_names() -> Vec<&'static str> {
    osid_capture::figures::FIGURES.to_vec()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(render_figures, m)?)?;
    m.add_function(wrap_pyfunction!(figure_names, m)?)?;
    Ok(())
}
