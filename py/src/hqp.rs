//! Python bindings of osid-hqp (the `osid.hqp` submodule).
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use osid_hqp::{cascade, ActiveRow, ActiveSet, ActiveSetSolver, BoundSide, Options, Status};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use crate::convert::vec1;

// Named as Python sees it (`osid.hqp.HqpError`), so that it pickles across processes.
pyo3::create_exception!(osid.hqp, HqpError, PyValueError, "Invalid hierarchy data (osid-hqp HqpError).");

fn err(e: osid_hqp::HqpError) -> PyErr {
    HqpError::new_err(e.to_string())
}

/// A lexicographic hierarchy over `n` variables.
#[pyclass(name = "Hierarchy", module = "osid.hqp")]
struct PyHierarchy {
    h: osid_hqp::Hierarchy,
    solver: Option<ActiveSetSolver>,
}

fn side_str(b: BoundSide) -> &'static str {
    match b {
        BoundSide::Lower => "lower",
        BoundSide::Upper => "upper",
        BoundSide::Equal => "equal",
    }
}
fn str_side(s: &str) -> PyResult<BoundSide> {
    match s {
        "lower" => Ok(BoundSide::Lower),
        "upper" => Ok(BoundSide::Upper),
        "equal" => Ok(BoundSide::Equal),
        _ => Err(HqpError::new_err(format!("unknown bound side {s:?}"))),
    }
}

/// Result of `Hierarchy.solve`.
#[pyclass(name = "Solution", module = "osid.hqp")]
struct PySolution {
    #[pyo3(get)]
    iterations: usize,
    #[pyo3(get)]
    status: String,
    #[pyo3(get)]
    slack_norms: Vec<f64>,
    x: Vec<f64>,
    slacks: Vec<Vec<f64>>,
    active: Vec<Vec<ActiveRow>>,
    active_bounds: Vec<ActiveRow>,
}

#[pymethods]
impl PySolution {
    /// Primal solution (numpy array).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.x)
    }
    /// Slack vector of each level, `clip(A x, lo, hi) - A x`.
    #[getter]
    fn slacks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.slacks.iter().map(|s| PyArray1::from_slice(py, s)))
    }
    /// Active rows per level: list of lists of `(row, "lower" | "upper" | "equal")`.
    #[getter]
    fn active(&self) -> Vec<Vec<(usize, &'static str)>> {
        self.active.iter().map(|l| l.iter().map(|r| (r.row, side_str(r.bound))).collect()).collect()
    }
    /// Active hard bounds: list of `(variable, side)`.
    #[getter]
    fn active_bounds(&self) -> Vec<(usize, &'static str)> {
        self.active_bounds.iter().map(|r| (r.row, side_str(r.bound))).collect()
    }
    fn __repr__(&self) -> String {
        format!("Solution(status={}, iterations={}, slack_norms={:?})", self.status, self.iterations, self.slack_norms)
    }
}

fn to_py(s: &osid_hqp::Solution) -> PySolution {
    PySolution {
        iterations: s.iterations,
        status: match s.status {
            Status::Optimal => "optimal",
            Status::IterationLimit => "iteration_limit",
            Status::Inaccurate => "inaccurate",
        }
        .to_string(),
        slack_norms: s.slack_norms.clone(),
        x: s.x.clone(),
        slacks: s.slacks.clone(),
        active: s.active.clone(),
        active_bounds: s.active_bounds.clone(),
    }
}

#[pymethods]
impl PyHierarchy {
    #[new]
    fn new(n: usize) -> Self {
        PyHierarchy { h: osid_hqp::Hierarchy::new(n), solver: None }
    }
    /// Number of variables.
    #[getter]
    fn n(&self) -> usize {
        self.h.n()
    }
    /// Number of levels.
    #[getter]
    fn num_levels(&self) -> usize {
        self.h.num_levels()
    }
    /// Appends a level `lo <= A x <= hi` (±inf allowed); returns its index.
    #[pyo3(signature = (a, lo, hi, name = "level"))]
    fn add_level(&mut self, a: PyReadonlyArray2<'_, f64>, lo: PyReadonlyArray1<'_, f64>, hi: PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<usize> {
        let v = a.as_array();
        let (m, n) = (v.shape()[0], v.shape()[1]);
        if n != self.h.n() {
            return Err(err(osid_hqp::HqpError::DimensionMismatch { what: "A columns", expected: self.h.n(), got: n }));
        }
        let mut data = Vec::with_capacity(m * n);
        for i in 0..m {
            for j in 0..n {
                data.push(v[(i, j)]);
            }
        }
        let _ = a.ndim();
        self.solver = None;
        self.h.push_level_row_major(m, &data, &vec1(&lo), &vec1(&hi), name).map_err(err)
    }
    /// Hard bounds `lo <= x <= hi` above every level.
    fn set_bounds(&mut self, lo: PyReadonlyArray1<'_, f64>, hi: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        self.solver = None;
        self.h.set_bounds(&vec1(&lo), &vec1(&hi)).map_err(err)
    }
    /// Final regularization `min ||x - x_ref||^2_W`, `W = diag(weights)`.
    #[pyo3(signature = (x_ref = None, weights = None))]
    fn set_regularization(&mut self, x_ref: Option<PyReadonlyArray1<'_, f64>>, weights: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<()> {
        let r = x_ref.map(|a| vec1(&a).into_owned());
        let w = weights.map(|a| vec1(&a).into_owned());
        self.solver = None;
        self.h.set_regularization(r.as_deref(), w.as_deref()).map_err(err)
    }
    /// Damped least squares at level `k` (`d >= 0`).
    fn set_damping(&mut self, k: usize, d: f64) -> PyResult<()> {
        self.h.set_damping(k, d).map_err(err)
    }
    /// Solves the hierarchy. `method` is `"active_set"` (dedicated solver; the
    /// Hierarchy keeps it and warm-starts from its previous call) or `"cascade"`
    /// (Clarabel reference). `warm_start` may be a previous `Solution` or its
    /// `active` list (then also uses the solution's x when a Solution is given).
    #[pyo3(signature = (method = "active_set", warm_start = None))]
    fn solve(&mut self, method: &str, warm_start: Option<&Bound<'_, PyAny>>) -> PyResult<PySolution> {
        match method {
            "cascade" => cascade::solve(&self.h, &Default::default()).map(|s| to_py(&s)).map_err(err),
            "active_set" => {
                self.h.validate().map_err(err)?;
                if self.solver.is_none() {
                    self.solver = Some(ActiveSetSolver::new(&self.h, Options::default()));
                }
                let solver = self.solver.as_mut().unwrap();
                if let Some(ws) = warm_start {
                    let (act, x): (Vec<Vec<(usize, String)>>, Option<Vec<f64>>) = if let Ok(sol) = ws.cast::<PySolution>() {
                        let s = sol.borrow();
                        (s.active.iter().map(|l| l.iter().map(|r| (r.row, side_str(r.bound).to_string())).collect()).collect(), Some(s.x.clone()))
                    } else {
                        (ws.extract()?, None)
                    };
                    let mut levels = Vec::new();
                    for l in act {
                        let mut v = Vec::new();
                        for (row, side) in l {
                            v.push(ActiveRow { row, bound: str_side(&side)? });
                        }
                        levels.push(v);
                    }
                    solver.set_warm_start(&ActiveSet { levels, bounds: Vec::new() }, x.as_deref());
                }
                solver.solve(&self.h).map(to_py).map_err(err)
            }
            other => Err(HqpError::new_err(format!("unknown method {other:?} (use \"active_set\" or \"cascade\")"))),
        }
    }
    /// Lexicographic comparison of two candidate solutions on their implied slacks:
    /// returns -1 if `x_a` is better, 1 if `x_b` is better, 0 if equivalent.
    #[pyo3(signature = (x_a, x_b, tol = 1e-6))]
    fn compare(&self, x_a: PyReadonlyArray1<'_, f64>, x_b: PyReadonlyArray1<'_, f64>, tol: f64) -> PyResult<i32> {
        let (a, b) = (vec1(&x_a), vec1(&x_b));
        if a.len() != self.h.n() || b.len() != self.h.n() {
            return Err(err(osid_hqp::HqpError::DimensionMismatch { what: "x", expected: self.h.n(), got: a.len().min(b.len()) }));
        }
        Ok(match osid_hqp::lexicographic_compare(&self.h, &a, &b, tol) {
            osid_hqp::LexOrdering::ABetter { .. } => -1,
            osid_hqp::LexOrdering::BBetter { .. } => 1,
            osid_hqp::LexOrdering::Equivalent => 0,
        })
    }
}

/// Adds the `hqp` submodule to the extension module.
pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    let m = PyModule::new(parent.py(), "hqp")?;
    m.add_class::<PyHierarchy>()?;
    m.add_class::<PySolution>()?;
    m.add("HqpError", parent.py().get_type::<HqpError>())?;
    parent.add_submodule(&m)?;
    Ok(())
}
