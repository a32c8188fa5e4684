//! Python binding of osid-imitation (thesis §4.2), re-exported by `osid.imitation`: the
//! geometric retargeting (4.1)–(4.2) of a BVH recording onto hrp2c, calibrated by (4.4).
//! Errors (a missing or malformed file, an empty window, unknown nodes or frames) raise
//! `osid.OsidError`.
use crate::convert::err;
use crate::rbd::PyModel;
use osid_imitation::{Calibration, RetargetOptions, hrp2c_cmu_links, retarget, standing};
use osid_mocap::{Bvh, Skeleton, WorldConvention};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// The recordings folder: `$OSID_MOCAP_DIR`, else `../shared/data/mocap` beside the repository.
#[pyfunction]
fn _mocap_dir() -> PathBuf {
    osid_mocap::data_dir()
}

/// Retargets recording frames `first..end` every `stride` of `path` (relative paths in the
/// recordings folder) onto `model` (hrp2c: the CMU skeleton's links), calibrated at frame
/// `calibration_frame` with the robot standing on `sole`. Returns `{"frames", "times", "q",
/// "bodies", "steps", "scale"}`: `q` one configuration per frame (Pinocchio layout), `bodies`
/// per link `{"node", "frame", "position_rms", "position_max", "angle_rms", "angle_max"}` (m,
/// rad; `None` where the link has no such target).
#[pyfunction]
#[pyo3(signature = (model, path, first = 1, end = None, stride = 4, sole = "r_sole", calibration_frame = 1))]
fn _retarget<'py>(py: Python<'py>, model: &PyModel, path: PathBuf, first: usize, end: Option<usize>, stride: usize, sole: &str, calibration_frame: usize) -> PyResult<Bound<'py, PyDict>> {
    let path = if path.is_absolute() { path } else { osid_mocap::data_dir().join(path) };
    let skeleton = Skeleton::new(Bvh::from_file(&path).map_err(err)?, WorldConvention::cmu()).map_err(err)?;
    let m = &model.inner;
    let q0 = standing(m, sole).map_err(err)?;
    let calib = Calibration::new(&skeleton, m, hrp2c_cmu_links(), calibration_frame, &q0).map_err(err)?;
    let opts = RetargetOptions { first, end, stride, ..Default::default() };
    let r = py.detach(|| retarget(&skeleton, m, &calib, &q0, &opts)).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("frames", &r.frames)?;
    d.set_item("times", &r.times)?;
    d.set_item("q", &r.q)?;
    d.set_item("steps", r.steps)?;
    d.set_item("scale", calib.scale)?;
    let bodies = PyList::empty(py);
    for b in &r.bodies {
        let e = PyDict::new(py);
        e.set_item("node", &b.node)?;
        e.set_item("frame", &b.frame)?;
        e.set_item("position_rms", b.position_rms)?;
        e.set_item("position_max", b.position_max)?;
        e.set_item("angle_rms", b.angle_rms)?;
        e.set_item("angle_max", b.angle_max)?;
        bodies.append(e)?;
    }
    d.set_item("bodies", bodies)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_retarget, m)?)?;
    m.add_function(wrap_pyfunction!(_mocap_dir, m)?)?;
    Ok(())
}
