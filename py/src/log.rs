//! `osid._osid.recover_log`: re-indexing an MCAP run log cut by a crash (osid-capture's
//! `recover`), behind Python's `osid.capture.recover`.
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

use crate::convert::err;

/// `recover_log(src, dst) -> dict`: copies every whole record of `src` into a complete,
/// indexed MCAP file `dst`. Returns `messages`, `channels`, `last_t` (s, or None) and
/// `stop_reason` (why `src` was incomplete, None if it was whole). Raises OsidError when `src`
/// is not an MCAP file or `dst` cannot be written.
#[pyfunction]
fn recover_log<'py>(py: Python<'py>, src: PathBuf, dst: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let r = osid_capture::recover(&src, &dst).map_err(|e| err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("messages", r.messages)?;
    d.set_item("channels", r.channels)?;
    d.set_item("last_t", r.last_log_time_ns.map(|ns| ns as f64 * 1e-9))?;
    d.set_item("stop_reason", r.stop_reason)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(recover_log, m)?)
}
