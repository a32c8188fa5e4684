//! Python bindings of the contacts: `PlanarContact`, `PointContact` (and their base `Contact`).
use crate::convert::{err, rows, vec3};
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use osid_tasks::{Contact, Friction};
use pyo3::prelude::*;
use pyo3::PyClassInitializer;

/// Base class of the contact descriptions (`PlanarContact`, `PointContact`); immutable.
/// Forces are the environment's reaction on the robot, world axes.
#[pyclass(name = "Contact", module = "osid", subclass, frozen)]
pub struct PyContact {
    pub(crate) inner: Contact,
}

fn friction(mu: Option<f64>, generators: usize) -> Friction {
    match mu {
        None => Friction::Unbounded,
        Some(mu) => Friction::Pyramid { mu, generators },
    }
}

fn normal_vec(obj: &Bound<'_, PyAny>) -> PyResult<Vector3<f64>> {
    let n = vec3(obj, "contact normal")?;
    let l = n.norm();
    Ok(if l > 1e-9 { n / l } else { n }) // a zero normal is rejected by validate()
}

fn finish_contact(c: Contact) -> PyResult<PyContact> {
    c.validate().map_err(err)?;
    Ok(PyContact { inner: c })
}

#[pymethods]
impl PyContact {
    /// The contact's name (unique within a controller).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    /// The body frame the contact is attached to.
    #[getter]
    fn frame(&self) -> &str {
        &self.inner.frame
    }
    /// Contact points in the frame's coordinates, (npoints, 3).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = self.inner.points();
        Array2::from_shape_fn((p.len(), 3), |(i, j)| p[i][j]).into_pyarray(py)
    }
    /// Unit normal (direction of the reaction on the robot) in the frame's coordinates.
    #[getter]
    fn normal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.normal.as_slice())
    }
    /// Friction coefficient of the pyramid (`None`: tangential forces unbounded).
    #[getter]
    fn mu(&self) -> Option<f64> {
        match self.inner.friction {
            Friction::Unbounded => None,
            Friction::Pyramid { mu, .. } => Some(mu),
        }
    }
    /// Number of pyramid edges (`None` without friction model).
    #[getter]
    fn generators(&self) -> Option<usize> {
        match self.inner.friction {
            Friction::Unbounded => None,
            Friction::Pyramid { generators, .. } => Some(generators),
        }
    }
    /// Whether only the normal translation and the two tilts are constrained.
    #[getter]
    fn sliding(&self) -> bool {
        self.inner.sliding
    }
    /// Lower bound on each point's normal force (N).
    #[getter]
    fn min_normal(&self) -> f64 {
        self.inner.min_normal
    }
    /// Upper bound on each point's normal force (N; may be inf).
    #[getter]
    fn max_normal(&self) -> f64 {
        self.inner.max_normal
    }
    fn __repr__(&self) -> String {
        let kind = if matches!(self.inner.geometry, osid_tasks::ContactGeometry::Point) { "PointContact" } else { "PlanarContact" };
        format!("osid.{kind}({:?}, frame={:?}, npoints={}, mu={:?})", self.inner.name, self.inner.frame, self.inner.num_points(), self.mu())
    }
}

/// A planar (surface) contact of `frame` through `corners` (n, 3) given in the frame's
/// coordinates (e.g. the four sole corners). `mu=None`: tangential forces unbounded, else a
/// friction pyramid with `generators` edges (≥ 3). `normal` is the direction of the reaction on
/// the robot in the frame (normalized). `sliding=True` constrains only the normal translation
/// and the two tilts (the foot may slide and turn in its plane). Each point's normal force is
/// kept in `[min_normal, max_normal]`.
#[pyclass(name = "PlanarContact", extends = PyContact, module = "osid", frozen)]
pub struct PyPlanarContact;

#[pymethods]
impl PyPlanarContact {
    #[new]
    #[pyo3(signature = (name, frame, corners, mu = None, generators = 4, normal = None, sliding = false, min_normal = 0.0, max_normal = f64::INFINITY))]
    #[allow(clippy::too_many_arguments)]
    fn new(name: &str, frame: &str, corners: &Bound<'_, PyAny>, mu: Option<f64>, generators: usize, normal: Option<&Bound<'_, PyAny>>, sliding: bool, min_normal: f64, max_normal: f64) -> PyResult<PyClassInitializer<Self>> {
        let pts = rows(corners, "contact corners", 3)?.iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect();
        let n = normal.map(normal_vec).transpose()?.unwrap_or_else(Vector3::z);
        let c = Contact::planar(name, frame, pts).with_friction(friction(mu, generators)).with_normal(n).with_sliding(sliding).with_normal_bounds(min_normal, max_normal);
        Ok(PyClassInitializer::from(finish_contact(c)?).add_subclass(PyPlanarContact))
    }

    /// A rectangular `lx × ly` patch centred on the frame origin, in the frame's x-y plane.
    #[staticmethod]
    #[pyo3(signature = (name, frame, lx, ly, mu = None, generators = 4, sliding = false))]
    #[allow(clippy::too_many_arguments)]
    fn rectangle(py: Python<'_>, name: &str, frame: &str, lx: f64, ly: f64, mu: Option<f64>, generators: usize, sliding: bool) -> PyResult<Py<PyPlanarContact>> {
        if !(lx > 0.0 && ly > 0.0 && lx.is_finite() && ly.is_finite()) {
            return Err(err(format!("contact '{name}': rectangle sides must be > 0")));
        }
        let c = Contact::rectangle(name, frame, lx, ly).with_friction(friction(mu, generators)).with_sliding(sliding);
        Py::new(py, PyClassInitializer::from(finish_contact(c)?).add_subclass(PyPlanarContact))
    }
}

/// A point contact at the origin of `frame` (3 force components). `mu`, `generators`,
/// `normal` as for `PlanarContact`.
#[pyclass(name = "PointContact", extends = PyContact, module = "osid", frozen)]
pub struct PyPointContact;

#[pymethods]
impl PyPointContact {
    #[new]
    #[pyo3(signature = (name, frame, mu = None, generators = 4, normal = None, min_normal = 0.0, max_normal = f64::INFINITY))]
    fn new(name: &str, frame: &str, mu: Option<f64>, generators: usize, normal: Option<&Bound<'_, PyAny>>, min_normal: f64, max_normal: f64) -> PyResult<PyClassInitializer<Self>> {
        let n = normal.map(normal_vec).transpose()?.unwrap_or_else(Vector3::z);
        let c = Contact::point(name, frame).with_friction(friction(mu, generators)).with_normal(n).with_normal_bounds(min_normal, max_normal);
        Ok(PyClassInitializer::from(finish_contact(c)?).add_subclass(PyPointContact))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyContact>()?;
    m.add_class::<PyPlanarContact>()?;
    m.add_class::<PyPointContact>()?;
    Ok(())
}
