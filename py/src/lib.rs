//! pyo3 extension module `osid._osid`. The Python package `osid` re-exports it.
use pyo3::prelude::*;

mod hqp;

#[pymodule]
fn _osid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    hqp::register(m)?;
    Ok(())
}
