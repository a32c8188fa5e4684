//! pyo3 extension module `osid._osid`. The Python package `osid` re-exports it.
use pyo3::prelude::*;

mod contacts;
mod controller;
mod convert;
mod figures;
mod hqp;
mod imitation;
mod log;
mod plant_spec;
mod rbd;
mod session;
mod sim;
mod stability;
mod tasks;
mod walking;

#[pymodule]
fn _osid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    rbd::register(m)?;
    hqp::register(m)?;
    log::register(m)?;
    contacts::register(m)?;
    controller::register(m)?;
    tasks::register(m)?;
    session::register(m)?;
    sim::register(m)?;
    stability::register(m)?;
    walking::register(m)?;
    figures::register(m)?;
    imitation::register(m)?;
    Ok(())
}
