//! Python bindings of osid-hqp (the `osid.hqp` submodule).
use pyo3::prelude::*;

/// Adds the `hqp` submodule to the extension module.
pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    let m = PyModule::new(parent.py(), "hqp")?;
    parent.add_submodule(&m)?;
    Ok(())
}
