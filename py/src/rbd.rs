//! Python bindings of osid-rbd: `Model`, `Data` and free functions mirroring Pinocchio's names.
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use osid_rbd as rbd;
use osid_rbd::{Force, ReferenceFrame};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::path::PathBuf;
use rand::SeedableRng;

use crate::convert::{OsidError, err, mat_to_py, vec1};

fn se3_to_py<'py>(py: Python<'py>, x: &rbd::SE3) -> Bound<'py, PyArray2<f64>> {
    let h = x.to_homogeneous();
    let m = DMatrix::from_column_slice(4, 4, h.as_slice());
    mat_to_py(py, &m)
}

fn motion_to_py<'py>(py: Python<'py>, m: &rbd::Motion) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, m.to_vec6().as_slice())
}
fn force_to_py<'py>(py: Python<'py>, f: &Force) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, f.to_vec6().as_slice())
}

/// Robot model (immutable). Build it with `Model.from_urdf(path, free_flyer=True, package_dirs=[...])`.
#[pyclass(name = "Model", module = "osid", frozen)]
pub struct PyModel {
    pub inner: std::sync::Arc<rbd::Model>,
}

/// Workspace of the algorithms, created by `model.create_data()`. Holds their results.
#[pyclass(name = "Data", module = "osid")]
pub struct PyData {
    pub inner: rbd::Data,
}

fn urdf_options(free_flyer: bool, package_dirs: Option<Vec<PathBuf>>, allow_massless: bool, allow_invalid_inertias: bool) -> rbd::UrdfOptions {
    rbd::UrdfOptions {
        free_flyer,
        package_dirs: package_dirs.unwrap_or_default(),
        allow_massless_bodies: allow_massless,
        allow_invalid_inertias,
    }
}

/// example-robot-data's `robots/` directory: `given`, else `OSID_EXAMPLE_ROBOT_DATA`, else this
/// interpreter's site-packages (where `pip install example-robot-data` puts it), else a `.venv` of
/// the current directory or above, else `$VIRTUAL_ENV`.
fn robot_data_dir(py: Python<'_>, given: Option<PathBuf>) -> PyResult<PathBuf> {
    if let Some(d) = given {
        return Ok(d);
    }
    if std::env::var_os("OSID_EXAMPLE_ROBOT_DATA").is_none() {
        let purelib: PathBuf = py.import("sysconfig")?.call_method0("get_paths")?.get_item("purelib")?.extract()?;
        let d = purelib.join("cmeel.prefix/share/example-robot-data/robots");
        if d.is_dir() {
            return Ok(d);
        }
    }
    rbd::robot_data::robots_dir().map_err(err)
}

/// Load an example-robot-data robot by name (`"talos"`, `"romeo"`, `"icub"`, `"tiago"`,
/// `"solo12"`, `"ur5"`, `"panda"`, ...; `robot_data_names()` lists them), with the free flyer and
/// the loader allowances its entry records. `robots_dir` overrides where example-robot-data's
/// `robots/` directory is looked for.
#[pyfunction]
#[pyo3(signature = (name, robots_dir = None))]
fn load_robot_data(py: Python<'_>, name: &str, robots_dir: Option<PathBuf>) -> PyResult<PyModel> {
    let m = rbd::robot_data::load_from(name, &robot_data_dir(py, robots_dir)?).map_err(err)?;
    Ok(PyModel { inner: std::sync::Arc::new(m) })
}

/// The URDF path of a named example-robot-data robot and its loader options, as a dict
/// (`urdf`, `package_dirs`, `free_flyer`, `allow_massless`, `allow_invalid_inertias`).
#[pyfunction]
#[pyo3(signature = (name, robots_dir = None))]
fn robot_data_entry<'py>(py: Python<'py>, name: &str, robots_dir: Option<PathBuf>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let e = rbd::robot_data::entry_of(name).map_err(err)?;
    let dir = robot_data_dir(py, robots_dir)?;
    let o = rbd::robot_data::options(e, &dir);
    let d = pyo3::types::PyDict::new(py);
    d.set_item("urdf", dir.join(e.urdf))?;
    d.set_item("package_dirs", o.package_dirs)?;
    d.set_item("free_flyer", o.free_flyer)?;
    d.set_item("allow_massless", o.allow_massless_bodies)?;
    d.set_item("allow_invalid_inertias", o.allow_invalid_inertias)?;
    Ok(d)
}

/// The names `load_robot_data` knows, sorted.
#[pyfunction]
fn robot_data_names() -> Vec<&'static str> {
    rbd::robot_data::ROBOTS.iter().map(|e| e.name).collect()
}

#[pymethods]
impl PyModel {
    /// Load a URDF file. `free_flyer=True` adds the `root_joint` free-flyer (Pinocchio's layout
    /// `q = [p, quat(x,y,z,w), joints]`). `package_dirs` are directories containing ROS packages,
    /// used for `package://` URIs (then `ROS_PACKAGE_PATH`). `allow_massless=True` accepts massless
    /// moving bodies (M is then singular unless an armature is added with `with_armature`).
    /// `allow_invalid_inertias=True` accepts link inertias that are not positive semidefinite (kept
    /// as written, as Pinocchio does); otherwise they raise `OsidError` naming the link.
    #[staticmethod]
    #[pyo3(signature = (path, free_flyer = true, package_dirs = None, allow_massless = false, allow_invalid_inertias = false))]
    fn from_urdf(path: PathBuf, free_flyer: bool, package_dirs: Option<Vec<PathBuf>>, allow_massless: bool, allow_invalid_inertias: bool) -> PyResult<Self> {
        let opts = urdf_options(free_flyer, package_dirs, allow_massless, allow_invalid_inertias);
        let m = rbd::Model::from_urdf_file(&path, &opts).map_err(err)?;
        Ok(PyModel { inner: std::sync::Arc::new(m) })
    }
    /// Load a URDF document from a string.
    #[staticmethod]
    #[pyo3(signature = (text, free_flyer = true, package_dirs = None, allow_massless = false, allow_invalid_inertias = false))]
    fn from_urdf_string(text: &str, free_flyer: bool, package_dirs: Option<Vec<PathBuf>>, allow_massless: bool, allow_invalid_inertias: bool) -> PyResult<Self> {
        let opts = urdf_options(free_flyer, package_dirs, allow_massless, allow_invalid_inertias);
        let m = rbd::Model::from_urdf_str(text, &opts).map_err(err)?;
        Ok(PyModel { inner: std::sync::Arc::new(m) })
    }
    /// A copy of this model with the given armature (rotor inertia per velocity coordinate).
    fn with_armature(&self, armature: PyReadonlyArray1<'_, f64>) -> PyResult<Self> {
        let m = self.inner.with_armature(&vec1(&armature)).map_err(err)?;
        Ok(PyModel { inner: std::sync::Arc::new(m) })
    }
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.armature)
    }
    /// Allocate a workspace for this model.
    fn create_data(&self) -> PyData {
        PyData { inner: self.inner.create_data() }
    }
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq
    }
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv
    }
    #[getter]
    fn njoints(&self) -> usize {
        self.inner.njoints
    }
    #[getter]
    fn nframes(&self) -> usize {
        self.inner.frames.len()
    }
    /// Joint names, `names[0] == "universe"`.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.names.clone()
    }
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frame_names()
    }
    #[getter]
    fn parents(&self) -> Vec<usize> {
        self.inner.parents.clone()
    }
    #[getter]
    fn idx_q(&self) -> Vec<usize> {
        self.inner.idx_q.clone()
    }
    #[getter]
    fn idx_v(&self) -> Vec<usize> {
        self.inner.idx_v.clone()
    }
    #[getter]
    fn has_free_flyer(&self) -> bool {
        self.inner.has_free_flyer
    }
    #[getter]
    fn lower_position_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.lower_position_limit)
    }
    #[getter]
    fn upper_position_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.upper_position_limit)
    }
    #[getter]
    fn velocity_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.velocity_limit)
    }
    #[getter]
    fn effort_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.effort_limit)
    }
    /// Total mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.total_mass()
    }
    /// Index of a frame by name (raises OsidError if unknown).
    fn frame_id(&self, name: &str) -> PyResult<usize> {
        self.inner.frame_id(name).map_err(err)
    }
    /// Index of a joint by name (raises OsidError if unknown).
    fn joint_id(&self, name: &str) -> PyResult<usize> {
        self.inner.joint_id(name).map_err(err)
    }
    /// Parent joint of a frame.
    fn frame_parent(&self, name: &str) -> PyResult<usize> {
        let id = self.inner.frame_id(name).map_err(err)?;
        Ok(self.inner.frames[id].parent_joint)
    }
    /// Body inertia of joint `i`: `(mass, lever(3), inertia about the CoM (3×3))`.
    fn inertia<'py>(&self, py: Python<'py>, i: usize) -> PyResult<(f64, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>)> {
        let y = self.inner.inertias.get(i).ok_or_else(|| err(format!("joint index {i} out of range")))?;
        let m = DMatrix::from_column_slice(3, 3, y.rotational.as_slice());
        Ok((y.mass, PyArray1::from_slice(py, y.lever.as_slice()), mat_to_py(py, &m)))
    }
    fn __repr__(&self) -> String {
        format!("osid.Model(name={:?}, nq={}, nv={}, njoints={}, nframes={})", self.inner.name, self.inner.nq, self.inner.nv, self.inner.njoints, self.inner.frames.len())
    }
}


#[pymethods]
impl PyData {
    /// Joint-space inertia matrix (after `crba`).
    #[getter]
    #[allow(non_snake_case)]
    fn M<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, &self.inner.M)
    }
    /// World-frame joint Jacobians 6×nv (after `compute_joint_jacobians`).
    #[getter]
    #[allow(non_snake_case)]
    fn J<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, &self.inner.J)
    }
    /// CoM Jacobian 3×nv (after `jacobian_center_of_mass`).
    #[getter]
    #[allow(non_snake_case)]
    fn Jcom<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, &self.inner.Jcom)
    }
    /// Centroidal momentum matrix 6×nv (after `centroidal_map`).
    #[getter]
    #[allow(non_snake_case)]
    fn Ag<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_to_py(py, &self.inner.Ag)
    }
    /// RNEA output.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.tau.as_slice())
    }
    /// Nonlinear effects b(q, v).
    #[getter]
    fn nle<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.nle.as_slice())
    }
    /// Generalized gravity.
    #[getter]
    fn g<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.g.as_slice())
    }
    /// ABA output.
    #[getter]
    fn ddq<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.ddq.as_slice())
    }
    /// Whole-body CoM (after `center_of_mass` / `jacobian_center_of_mass`).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.com[0].as_slice())
    }
    #[getter]
    fn vcom<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.vcom.as_slice())
    }
    #[getter]
    fn acom<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.acom.as_slice())
    }
    #[getter]
    fn hg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        force_to_py(py, &self.inner.hg)
    }
    #[getter]
    fn dhg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        force_to_py(py, &self.inner.dhg)
    }
    #[getter]
    fn kinetic_energy(&self) -> f64 {
        self.inner.kinetic_energy
    }
    #[getter]
    fn potential_energy(&self) -> f64 {
        self.inner.potential_energy
    }
    /// World placement of joint `i` as a 4×4 homogeneous matrix.
    #[allow(non_snake_case)]
    fn oMi<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let x = self.inner.oMi.get(i).ok_or_else(|| err(format!("joint index {i} out of range")))?;
        Ok(se3_to_py(py, x))
    }
    /// Spatial velocity of joint `i` in its frame (after forward kinematics with v).
    fn v<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.inner.v.get(i).ok_or_else(|| err(format!("joint index {i} out of range")))?;
        Ok(motion_to_py(py, x))
    }
    /// Spatial acceleration of joint `i` in its frame (after forward kinematics with a).
    fn a<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.inner.a.get(i).ok_or_else(|| err(format!("joint index {i} out of range")))?;
        Ok(motion_to_py(py, x))
    }
}

fn reference(s: &str) -> PyResult<ReferenceFrame> {
    s.parse::<ReferenceFrame>().map_err(err)
}

fn check(model: &PyModel, data: &PyData) -> PyResult<()> {
    data.inner.check(&model.inner).map_err(err)
}

fn fext_arg(model: &rbd::Model, f: Option<PyReadonlyArray2<'_, f64>>) -> PyResult<Option<Vec<Force>>> {
    let Some(f) = f else { return Ok(None) };
    let a = f.as_array();
    if a.shape() != [model.njoints, 6] {
        return Err(err(format!("f_ext has shape {:?}, expected ({}, 6) (one local wrench per joint)", a.shape(), model.njoints)));
    }
    Ok(Some(
        (0..model.njoints)
            .map(|i| {
                let r: Vec<f64> = (0..6).map(|k| a[[i, k]]).collect();
                Force::from_slice(&r)
            })
            .collect(),
    ))
}

/// Forward kinematics: placements, and velocities / accelerations when `v` / `a` are given.
#[pyfunction]
#[pyo3(signature = (model, data, q, v = None, a = None))]
fn forward_kinematics(model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: Option<PyReadonlyArray1<'_, f64>>, a: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<()> {
    check(model, data)?;
    let (m, d) = (&*model.inner, &mut data.inner);
    let q = vec1(&q);
    match (v, a) {
        (None, None) => rbd::forward_kinematics(m, d, &q),
        (Some(v), None) => rbd::forward_kinematics_v(m, d, &q, &vec1(&v)),
        (Some(v), Some(a)) => rbd::forward_kinematics_va(m, d, &q, &vec1(&v), &vec1(&a)),
        (None, Some(_)) => return Err(err("forward_kinematics: a given without v")),
    }
    .map_err(err)
}

/// World placement (4×4) of a frame, after `forward_kinematics`.
#[pyfunction]
fn frame_placement<'py>(py: Python<'py>, model: &PyModel, data: &PyData, name: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check(model, data)?;
    let id = model.inner.frame_id(name).map_err(err)?;
    Ok(se3_to_py(py, &rbd::frame_placement(&model.inner, &data.inner, id)))
}

/// 6×nv frame Jacobian, `reference` ∈ {"local", "world", "local_world_aligned"}, after
/// `forward_kinematics`.
#[pyfunction]
#[pyo3(signature = (model, data, name, reference = "local"))]
fn frame_jacobian<'py>(py: Python<'py>, model: &PyModel, data: &PyData, name: &str, reference: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check(model, data)?;
    let id = model.inner.frame_id(name).map_err(err)?;
    let j = rbd::frame_jacobian(&model.inner, &data.inner, id, self::reference(reference)?);
    Ok(mat_to_py(py, &j))
}

/// Spatial velocity of a frame (after `forward_kinematics` with v).
#[pyfunction]
#[pyo3(signature = (model, data, name, reference = "local"))]
fn frame_velocity<'py>(py: Python<'py>, model: &PyModel, data: &PyData, name: &str, reference: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let id = model.inner.frame_id(name).map_err(err)?;
    Ok(motion_to_py(py, &rbd::frame_velocity(&model.inner, &data.inner, id, self::reference(reference)?)))
}

/// Classical acceleration of a frame from the last `forward_kinematics(q, v, a)`.
#[pyfunction]
#[pyo3(signature = (model, data, name, reference = "local"))]
fn frame_classical_acceleration<'py>(py: Python<'py>, model: &PyModel, data: &PyData, name: &str, reference: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let id = model.inner.frame_id(name).map_err(err)?;
    Ok(motion_to_py(py, &rbd::frame_classical_acceleration(&model.inner, &data.inner, id, self::reference(reference)?)))
}

/// Frame drift `J̇ q̇`: the classical acceleration at `q̈ = 0` (runs forward kinematics).
#[pyfunction]
#[pyo3(signature = (model, data, q, v, name, reference = "local"))]
fn frame_drift<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>, name: &str, reference: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let id = model.inner.frame_id(name).map_err(err)?;
    let r = self::reference(reference)?;
    rbd::forward_kinematics_drift(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v)).map_err(err)?;
    Ok(motion_to_py(py, &rbd::frame_classical_acceleration(&model.inner, &data.inner, id, r)))
}

/// Inverse dynamics `τ = M a + b − Σ Jᵀ f_ext`; `f_ext` is (njoints, 6), local joint frames.
#[pyfunction]
#[pyo3(signature = (model, data, q, v, a, f_ext = None))]
fn rnea<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>, a: PyReadonlyArray1<'_, f64>, f_ext: Option<PyReadonlyArray2<'_, f64>>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let fe = fext_arg(&model.inner, f_ext)?;
    let t = rbd::rnea(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v), &vec1(&a), fe.as_deref()).map_err(err)?;
    Ok(PyArray1::from_slice(py, t))
}

/// Joint-space inertia matrix M(q) (full symmetric).
#[pyfunction]
fn crba<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check(model, data)?;
    let m = rbd::crba(&model.inner, &mut data.inner, &vec1(&q)).map_err(err)?;
    Ok(mat_to_py(py, m))
}

/// Forward dynamics (ABA); `f_ext` as in `rnea`.
#[pyfunction]
#[pyo3(signature = (model, data, q, v, tau, f_ext = None))]
fn aba<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>, tau: PyReadonlyArray1<'_, f64>, f_ext: Option<PyReadonlyArray2<'_, f64>>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let fe = fext_arg(&model.inner, f_ext)?;
    let a = rbd::aba(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v), &vec1(&tau), fe.as_deref()).map_err(err)?;
    Ok(PyArray1::from_slice(py, a))
}

/// Nonlinear effects b(q, v).
#[pyfunction]
fn nonlinear_effects<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let b = rbd::nonlinear_effects(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v)).map_err(err)?;
    Ok(PyArray1::from_slice(py, b))
}

/// Everything a controller tick needs with one placement pass (Pinocchio's `computeAllTerms`):
/// fills `data.M` (both triangles), `data.nle`, the placements, velocities and bias
/// accelerations, `data.com`, `data.vcom`, `data.acom` (the CoM drift) and `data.Jcom`.
#[pyfunction]
fn compute_all_terms(model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
    check(model, data)?;
    rbd::compute_all_terms(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v)).map_err(err)
}

/// Generalized gravity g(q).
#[pyfunction]
fn gravity<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let g = rbd::generalized_gravity(&model.inner, &mut data.inner, &vec1(&q)).map_err(err)?;
    Ok(PyArray1::from_slice(py, g))
}

/// Centre of mass; with `v` (and `a`) also fills `data.vcom` (`data.acom`).
#[pyfunction]
#[pyo3(signature = (model, data, q, v = None, a = None))]
fn center_of_mass<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: Option<PyReadonlyArray1<'_, f64>>, a: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let v = v.as_ref().map(vec1);
    let a = a.as_ref().map(vec1);
    let c = rbd::center_of_mass(&model.inner, &mut data.inner, &vec1(&q), v.as_deref(), a.as_deref()).map_err(err)?;
    Ok(PyArray1::from_slice(py, c.as_slice()))
}

/// CoM drift J̇_com q̇ (the CoM acceleration at q̈ = 0).
#[pyfunction]
fn center_of_mass_drift<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let c = rbd::center_of_mass_drift(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v)).map_err(err)?;
    Ok(PyArray1::from_slice(py, c.as_slice()))
}

/// CoM Jacobian (3×nv).
#[pyfunction]
fn jacobian_center_of_mass<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check(model, data)?;
    let j = rbd::jacobian_center_of_mass(&model.inner, &mut data.inner, &vec1(&q)).map_err(err)?;
    Ok(mat_to_py(py, j))
}

/// Centroidal momentum matrix A_g (6×nv), linear rows first, about the CoM.
#[pyfunction]
fn centroidal_map<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check(model, data)?;
    let a = rbd::centroidal_map(&model.inner, &mut data.inner, &vec1(&q)).map_err(err)?;
    Ok(mat_to_py(py, a))
}

/// Centroidal momentum `h_g` and its drift `Ȧ_g q̇`, as two 6-vectors (linear first).
#[pyfunction]
fn centroidal_momentum<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyTuple>> {
    check(model, data)?;
    let (h, dh) = rbd::centroidal_momentum_drift(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v)).map_err(err)?;
    PyTuple::new(py, [force_to_py(py, &h), force_to_py(py, &dh)])
}

/// Kinetic energy ½ vᵀ M v.
#[pyfunction]
fn kinetic_energy(model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
    check(model, data)?;
    rbd::kinetic_energy(&model.inner, &mut data.inner, &vec1(&q), &vec1(&v)).map_err(err)
}

/// Potential energy −Σ m_i gᵀ c_i.
#[pyfunction]
fn potential_energy(model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>) -> PyResult<f64> {
    check(model, data)?;
    rbd::potential_energy(&model.inner, &mut data.inner, &vec1(&q)).map_err(err)
}

/// Fills `data.J` with the world-frame joint Jacobians (after `forward_kinematics`).
#[pyfunction]
fn compute_joint_jacobians(model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
    check(model, data)?;
    rbd::forward_kinematics(&model.inner, &mut data.inner, &vec1(&q)).map_err(err)?;
    rbd::compute_joint_jacobians(&model.inner, &mut data.inner);
    Ok(())
}

/// `q ⊕ v`.
#[pyfunction]
fn integrate<'py>(py: Python<'py>, model: &PyModel, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut out = vec![0.0; model.inner.nq];
    rbd::integrate(&model.inner, &vec1(&q), &vec1(&v), &mut out).map_err(err)?;
    Ok(PyArray1::from_vec(py, out))
}

/// `q1 ⊖ q0` (the v with `integrate(q0, v) == q1`).
#[pyfunction]
fn difference<'py>(py: Python<'py>, model: &PyModel, q0: PyReadonlyArray1<'_, f64>, q1: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut out = vec![0.0; model.inner.nv];
    rbd::difference(&model.inner, &vec1(&q0), &vec1(&q1), &mut out).map_err(err)?;
    Ok(PyArray1::from_vec(py, out))
}

/// Neutral configuration.
#[pyfunction]
fn neutral<'py>(py: Python<'py>, model: &PyModel) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, rbd::neutral(&model.inner))
}

/// Random configuration within the joint limits (free-flyer translation in [-1, 1]³ when its
/// limits are infinite). `seed` makes it reproducible.
#[pyfunction]
#[pyo3(signature = (model, seed = None))]
fn random_configuration<'py>(py: Python<'py>, model: &PyModel, seed: Option<u64>) -> Bound<'py, PyArray1<f64>> {
    let q = match seed {
        Some(s) => rbd::random_configuration(&model.inner, &mut rand_chacha::ChaCha8Rng::seed_from_u64(s)),
        None => rbd::random_configuration(&model.inner, &mut rand::rng()),
    };
    PyArray1::from_vec(py, q)
}

/// Mass-matrix factorization `M = Lᵀ D L` at q, and the dense `B` with `M⁻¹ = B Bᵀ`
/// (lower triangular). For inspection: the library applies B without forming it.
#[pyfunction]
fn mass_matrix_factor<'py>(py: Python<'py>, model: &PyModel, data: &mut PyData, q: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    check(model, data)?;
    rbd::crba_ltdl(&model.inner, &mut data.inner, &vec1(&q)).map_err(err)?;
    let b = rbd::b_dense(&model.inner, &data.inner).map_err(err)?;
    Ok(mat_to_py(py, &b))
}

/// Apply `op` ∈ {"B", "Bt", "Binv", "BinvT", "Minv"} to vector `x`, using the factorization
/// from the last `mass_matrix_factor`.
#[pyfunction]
fn apply_b<'py>(py: Python<'py>, model: &PyModel, data: &PyData, op: &str, x: PyReadonlyArray1<'_, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    check(model, data)?;
    let mut v = vec1(&x).into_owned();
    let (m, d) = (&*model.inner, &data.inner);
    match op {
        "B" => rbd::b_mul(m, d, &mut v),
        "Bt" => rbd::bt_mul(m, d, &mut v),
        "Binv" => rbd::b_inv_mul(m, d, &mut v),
        "BinvT" => rbd::b_inv_t_mul(m, d, &mut v),
        "Minv" => rbd::minv_mul(m, d, &mut v),
        _ => return Err(err(format!("unknown op '{op}' (B, Bt, Binv, BinvT, Minv)"))),
    }
    .map_err(err)?;
    Ok(PyArray1::from_vec(py, v))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OsidError", m.py().get_type::<OsidError>())?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyData>()?;
    m.add_function(wrap_pyfunction!(load_robot_data, m)?)?;
    m.add_function(wrap_pyfunction!(robot_data_entry, m)?)?;
    m.add_function(wrap_pyfunction!(robot_data_names, m)?)?;
    m.add_function(wrap_pyfunction!(forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(frame_placement, m)?)?;
    m.add_function(wrap_pyfunction!(frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(frame_velocity, m)?)?;
    m.add_function(wrap_pyfunction!(frame_classical_acceleration, m)?)?;
    m.add_function(wrap_pyfunction!(frame_drift, m)?)?;
    m.add_function(wrap_pyfunction!(rnea, m)?)?;
    m.add_function(wrap_pyfunction!(crba, m)?)?;
    m.add_function(wrap_pyfunction!(aba, m)?)?;
    m.add_function(wrap_pyfunction!(nonlinear_effects, m)?)?;
    m.add_function(wrap_pyfunction!(compute_all_terms, m)?)?;
    m.add_function(wrap_pyfunction!(gravity, m)?)?;
    m.add_function(wrap_pyfunction!(center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(center_of_mass_drift, m)?)?;
    m.add_function(wrap_pyfunction!(jacobian_center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(centroidal_map, m)?)?;
    m.add_function(wrap_pyfunction!(centroidal_momentum, m)?)?;
    m.add_function(wrap_pyfunction!(kinetic_energy, m)?)?;
    m.add_function(wrap_pyfunction!(potential_energy, m)?)?;
    m.add_function(wrap_pyfunction!(compute_joint_jacobians, m)?)?;
    m.add_function(wrap_pyfunction!(integrate, m)?)?;
    m.add_function(wrap_pyfunction!(difference, m)?)?;
    m.add_function(wrap_pyfunction!(neutral, m)?)?;
    m.add_function(wrap_pyfunction!(random_configuration, m)?)?;
    m.add_function(wrap_pyfunction!(mass_matrix_factor, m)?)?;
    m.add_function(wrap_pyfunction!(apply_b, m)?)?;
    Ok(())
}
