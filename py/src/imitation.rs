//! Python binding of osid-imitation (thesis §4.2), re-exported by `osid.imitation`: the
//! geometric retargeting (4.1)–(4.2) of a recording (BVH, or C3D markers made nodes) onto
//! hrp2c, calibrated by (4.4).
//! Errors (a missing or malformed file, an empty window, unknown nodes or frames) raise
//! `osid.OsidError`.
use crate::convert::err;
use crate::rbd::PyModel;
use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray1};
use osid_imitation::{Calibration, Detection, RetargetOptions, Scalogram, hrp2c_cmu_links, lost_oscillations, retarget, scales_for, standing};
use osid_mocap::{NodeMap, ReadOptions, Recording, Up};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// The recordings folder: `$OSID_MOCAP_DIR`, else `../shared/data/mocap` beside the repository.
#[pyfunction]
fn _mocap_dir() -> PathBuf {
    osid_mocap::data_dir()
}

/// How a C3D file's markers become nodes: `nodes` a dict node → list of markers (their mean),
/// `None` for one node per marker; `up` the file's vertical axis ("z" or "y"); `max_gap` the
/// longest marker gap filled (s). A BVH file (any other extension) ignores them; `skip_first`
/// drops its first frame (the CMU files' synthetic T-pose).
fn read(path: PathBuf, nodes: Option<&Bound<'_, PyDict>>, up: &str, max_gap: f64, skip_first: bool) -> PyResult<Box<dyn Recording + Send + Sync>> {
    let path = if path.is_absolute() { path } else { osid_mocap::data_dir().join(path) };
    let up: Up = up.parse().map_err(pyo3::exceptions::PyValueError::new_err)?;
    let nodes = match nodes {
        None => None,
        Some(d) => Some(NodeMap { nodes: d.iter().map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<Vec<String>>()?))).collect::<PyResult<Vec<_>>>()?, bones: vec![] }),
    };
    osid_mocap::open(&path, &ReadOptions { nodes, up, max_gap, bvh_skip_frames: usize::from(skip_first) }).map_err(err)
}

/// Retargets recording frames `first..end` every `stride` of `path` (relative paths in the
/// recordings folder) onto `model` (hrp2c: the CMU skeleton's links), calibrated at frame
/// `calibration_frame` with the robot standing on `sole`; a C3D file's nodes as `read` says.
/// Returns `{"frames", "times", "q",
/// "bodies", "steps", "scale"}`: `q` one configuration per frame (Pinocchio layout), `bodies`
/// per link `{"node", "frame", "position_rms", "position_max", "angle_rms", "angle_max"}` (m,
/// rad; `None` where the link has no such target).
#[pyfunction]
#[pyo3(signature = (model, path, first = 1, end = None, stride = 4, sole = "r_sole", calibration_frame = 1, nodes = None, up = "z", max_gap = 0.25))]
#[allow(clippy::too_many_arguments)]
fn _retarget<'py>(
    py: Python<'py>, model: &PyModel, path: PathBuf, first: usize, end: Option<usize>, stride: usize, sole: &str, calibration_frame: usize, nodes: Option<&Bound<'py, PyDict>>, up: &str, max_gap: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let rec = read(path, nodes, up, max_gap, false)?;
    let m = &model.inner;
    let q0 = standing(m, sole).map_err(err)?;
    let calib = Calibration::new(rec.as_ref(), m, hrp2c_cmu_links(), calibration_frame, &q0).map_err(err)?;
    let opts = RetargetOptions { first, end, stride, ..Default::default() };
    let r = py.detach(|| retarget(rec.as_ref(), m, &calib, &q0, &opts)).map_err(err)?;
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

/// The step detection (4.6) of recording `path` (relative paths in the recordings folder):
/// per foot (`"left"`, `"right"`; each its ankle and toe), its phases `{"stepping", "start",
/// "end", "position"}` (s; `position` the ankle's mean over the phase, world axes z up, m: a
/// footprint for a ground phase). A BVH file's first frame is skipped; a C3D file's nodes as
/// `read` says.
#[pyfunction]
#[pyo3(signature = (path, nodes = None, up = "z", max_gap = 0.25))]
fn _steps<'py>(py: Python<'py>, path: PathBuf, nodes: Option<&Bound<'py, PyDict>>, up: &str, max_gap: f64) -> PyResult<Bound<'py, PyDict>> {
    let rec = read(path, nodes, up, max_gap, true)?;
    let feet = osid_mocap::detect_steps(rec.as_ref(), &[&["LeftFoot", "LeftToeBase"], &["RightFoot", "RightToeBase"]]).map_err(err)?;
    let d = PyDict::new(py);
    for (name, phases) in ["left", "right"].iter().zip(feet) {
        let list = PyList::empty(py);
        for p in phases {
            let e = PyDict::new(py);
            e.set_item("stepping", p.stepping)?;
            e.set_item("start", p.start)?;
            e.set_item("end", p.end)?;
            e.set_item("position", [p.mean_position.x, p.mean_position.y, p.mean_position.z])?;
            list.append(e)?;
        }
        d.set_item(*name, list)?;
    }
    Ok(d)
}

/// Every node's world positions (z up, m) over the recording's frames: `{"names", "times",
/// "positions" (frames × nodes × 3)}`; a C3D file's nodes as `read` says.
#[pyfunction]
#[pyo3(signature = (path, nodes = None, up = "z", max_gap = 0.25))]
fn _nodes<'py>(py: Python<'py>, path: PathBuf, nodes: Option<&Bound<'py, PyDict>>, up: &str, max_gap: f64) -> PyResult<Bound<'py, PyDict>> {
    let rec = read(path, nodes, up, max_gap, false)?;
    let mut positions: Vec<f64> = Vec::with_capacity(rec.frames() * rec.node_names().len() * 3);
    for k in 0..rec.frames() {
        for j in rec.pose(k).map_err(err)?.joints {
            positions.extend(j.translation.vector.iter());
        }
    }
    let n = rec.node_names().len();
    let d = PyDict::new(py);
    d.set_item("names", rec.node_names())?;
    d.set_item("times", (0..rec.frames()).map(|k| rec.time(k)).collect::<Vec<_>>())?;
    d.set_item("positions", numpy::PyArray1::from_vec(py, positions).reshape([rec.frames(), n, 3])?)?;
    Ok(d)
}

/// The wavelet scalogram (Fig. 4.16) of `signal` sampled at `fs` Hz: `W(a, b)` with the 4th
/// derivative of a Gaussian, one row per scale in `scales` (samples). Returns `{"coefficients"
/// (scales × samples), "amplitude" (the envelope as a sine amplitude, same shape), "frequency"
/// (Hz, per scale), "cone" (samples at each end inside the cone of influence, per scale)}`.
#[pyfunction]
fn _scalogram<'py>(py: Python<'py>, signal: PyReadonlyArray1<'py, f64>, fs: f64, scales: Vec<f64>) -> PyResult<Bound<'py, PyDict>> {
    let w = Scalogram::new(signal.as_slice()?, fs, &scales).map_err(err)?;
    let rows = |f: &dyn Fn(usize) -> Vec<f64>| (0..scales.len()).map(f).collect::<Vec<_>>();
    let d = PyDict::new(py);
    d.set_item("coefficients", PyArray2::from_vec2(py, &rows(&|s| w.row(s).to_vec()))?)?;
    d.set_item("amplitude", PyArray2::from_vec2(py, &rows(&|s| w.amplitude(s)))?)?;
    d.set_item("frequency", (0..scales.len()).map(|s| w.frequency(s)).collect::<Vec<_>>())?;
    d.set_item("cone", (0..scales.len()).map(|s| w.cone(s)).collect::<Vec<_>>())?;
    Ok(d)
}

/// The windows where `robot` lost `demo`'s oscillations (both sampled at `fs` Hz) between
/// `f_lo` and `f_hi` Hz (`count` scales): a list of `{"start", "end", "frequency", "scale",
/// "demo_amplitude", "kept"}` (s, Hz, samples, the signal's units, fraction).
#[pyfunction]
#[pyo3(signature = (demo, robot, fs, f_lo = 0.5, f_hi = 10.0, count = 60, significance = 0.25, kept_below = 0.7, min_duration = 0.2))]
#[allow(clippy::too_many_arguments)]
fn _lost_oscillations<'py>(
    py: Python<'py>, demo: PyReadonlyArray1<'py, f64>, robot: PyReadonlyArray1<'py, f64>, fs: f64, f_lo: f64, f_hi: f64, count: usize, significance: f64, kept_below: f64,
    min_duration: f64,
) -> PyResult<Bound<'py, PyList>> {
    let scales = scales_for(fs, f_lo, f_hi, count).map_err(err)?;
    let detection = Detection { significance, kept_below, min_duration };
    let lost = lost_oscillations(demo.as_slice()?, robot.as_slice()?, fs, &scales, &detection).map_err(err)?;
    let out = PyList::empty(py);
    for l in lost {
        let d = PyDict::new(py);
        d.set_item("start", l.start)?;
        d.set_item("end", l.end)?;
        d.set_item("frequency", l.frequency)?;
        d.set_item("scale", l.scale)?;
        d.set_item("demo_amplitude", l.demo_amplitude)?;
        d.set_item("kept", l.kept)?;
        out.append(d)?;
    }
    Ok(out)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_scalogram, m)?)?;
    m.add_function(wrap_pyfunction!(_lost_oscillations, m)?)?;
    m.add_function(wrap_pyfunction!(_retarget, m)?)?;
    m.add_function(wrap_pyfunction!(_mocap_dir, m)?)?;
    m.add_function(wrap_pyfunction!(_steps, m)?)?;
    m.add_function(wrap_pyfunction!(_nodes, m)?)?;
    Ok(())
}
