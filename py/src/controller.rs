//! Python bindings of the controller: `Controller` (contacts and a stack of tasks in,
//! `(q̈, τ, f)` out each tick) and its result `ControlResult`.
use crate::contacts::PyContact;
use crate::convert::{err, vector};
use crate::rbd::PyModel;
use crate::tasks::PyTask;
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use osid_tasks::{ControlOutput, Controller, ControllerOptions, Formulation, SolveStatus, TaskSpec};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::Mutex;

// ------------------------------------------------------------------------------ result

/// Result of `Controller.solve` (a snapshot; arrays are float64 copies).
#[pyclass(name = "ControlResult", module = "osid", frozen)]
pub struct PyControlResult {
    out: ControlOutput,
}

fn points_array<'py>(py: Python<'py>, p: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((p.len(), 3), |(i, j)| p[i][j]).into_pyarray(py)
}

/// A dict `name → value` over `items`.
fn by_name<'py, T, V: IntoPyObject<'py>>(py: Python<'py>, items: &[T], name: impl Fn(&T) -> &str, value: impl Fn(&T) -> V) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for it in items {
        d.set_item(name(it), value(it))?;
    }
    Ok(d)
}

#[pymethods]
impl PyControlResult {
    /// Joint accelerations q̈ (nv,).
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out.qdd.as_slice())
    }
    /// Actuated torques τ (nv − 6 with a free-flyer).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out.tau.as_slice())
    }
    /// Stacked contact forces (3 per point, world axes, in contact order).
    #[getter]
    fn f<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out.f.as_slice())
    }
    /// Contact name → (npoints, 3) point forces (world axes).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        by_name(py, &self.out.contacts, |c| &c.name, |c| points_array(py, &c.forces))
    }
    /// Contact name → (npoints, 3) world positions of its points.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        by_name(py, &self.out.contacts, |c| &c.name, |c| points_array(py, &c.points))
    }
    /// Contact name → (npoints,) normal force components.
    #[getter]
    fn normal_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        by_name(py, &self.out.contacts, |c| &c.name, |c| PyArray1::from_slice(py, &c.normal_forces))
    }
    /// Contact name → (6,) resultant wrench (force, moment about the contact frame origin),
    /// world axes.
    #[getter]
    fn wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let wrench = |c: &osid_tasks::ContactForce| [c.force.x, c.force.y, c.force.z, c.moment.x, c.moment.y, c.moment.z];
        by_name(py, &self.out.contacts, |c| &c.name, |c| PyArray1::from_slice(py, &wrench(c)))
    }
    /// Contact name → current ramp cap on each point's normal force (`None`: no cap).
    #[getter]
    fn caps(&self) -> HashMap<String, Option<f64>> {
        self.out.contacts.iter().map(|c| (c.name.clone(), c.cap)).collect()
    }
    /// Task name → slack of its rows (`clip(A x, lo, hi) − A x`).
    #[getter]
    fn slacks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        by_name(py, &self.out.tasks, |t| &t.name, |t| PyArray1::from_slice(py, &t.slack))
    }
    /// Task name → norm of its slack.
    #[getter]
    fn slack_norms(&self) -> HashMap<String, f64> {
        self.out.tasks.iter().map(|t| (t.name.clone(), t.slack_norm)).collect()
    }
    /// Task name → task error after the solve (empty for limits and force tasks).
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        by_name(py, &self.out.tasks, |t| &t.name, |t| PyArray1::from_slice(py, &t.error))
    }
    /// Task name → its level.
    #[getter]
    fn levels(&self) -> HashMap<String, i32> {
        self.out.tasks.iter().map(|t| (t.name.clone(), t.priority)).collect()
    }
    /// Task name → number of rows at a bound (inequalities) or all rows (equalities).
    #[getter]
    fn active_rows(&self) -> HashMap<String, usize> {
        self.out.tasks.iter().map(|t| (t.name.clone(), t.active_rows)).collect()
    }
    /// Slack norm of the dynamics/contact level.
    #[getter]
    fn contact_slack(&self) -> f64 {
        self.out.contact_slack
    }
    /// "optimal" (every level met exactly), "infeasible" (some levels met in least squares, see
    /// `infeasible`) or "iteration_limit".
    #[getter]
    fn status(&self) -> &'static str {
        match self.out.status {
            Some(SolveStatus::Optimal) | None => "optimal",
            Some(SolveStatus::Infeasible(_)) => "infeasible",
            Some(SolveStatus::IterationLimit) => "iteration_limit",
        }
    }
    /// Infeasible levels: list of `(level, [task names], slack norm)`; `level` is `None` for
    /// the dynamics/contact level (the names are then the contacts).
    #[getter]
    fn infeasible(&self) -> Vec<(Option<i32>, Vec<String>, f64)> {
        match &self.out.status {
            Some(SolveStatus::Infeasible(v)) => v.iter().map(|(p, n, s)| (if *p == i32::MIN { None } else { Some(*p) }, n.clone(), *s)).collect(),
            _ => vec![],
        }
    }
    /// Active-set iterations of the HQP solve.
    #[getter]
    fn iterations(&self) -> usize {
        self.out.iterations
    }
    /// Size of the decision vector of the formulation.
    #[getter]
    fn n_variables(&self) -> usize {
        self.out.n_variables
    }
    /// Phase timings (µs): rbd_us, formulation_us, solve_us, total_us.
    #[getter]
    fn timings(&self) -> HashMap<&'static str, f64> {
        let t = self.out.timings;
        HashMap::from([("rbd_us", t.rbd_us), ("formulation_us", t.formulation_us), ("solve_us", t.solve_us), ("total_us", t.total_us)])
    }
    fn __repr__(&self) -> String {
        format!("ControlResult(status={:?}, iterations={}, n_variables={}, total_us={:.1})", self.status(), self.out.iterations, self.out.n_variables, self.out.timings.total_us)
    }
}

// ------------------------------------------------------------------------------ controller

/// Inverse-dynamics stack-of-tasks controller on `model`.
///
/// `formulation`: "reduced" (Mansard's (u, ψ); needs ≥ 3 non-collinear contact points),
/// "full" ((q̈, τ, f)) or "reduced_explicit_force" ((u, f)). `dt`: control period (s), used by the
/// limit previews and the contact ramps. Level 0 of the hierarchy holds the dynamics and the
/// contact conditions; tasks are stacked by `level` (lower = higher priority; any number of
/// tasks per level). Sign convention: `M q̈ + b = Sᵀτ + Σ J_kᵀ f_k`, normal forces ≥ 0.
#[pyclass(name = "Controller", module = "osid")]
pub struct PyController {
    ctrl: Mutex<Controller>,
    /// The spec each pushed task was built from, by name.
    specs: HashMap<String, TaskSpec>,
}

impl PyController {
    fn c(&mut self) -> &mut Controller {
        self.ctrl.get_mut().unwrap_or_else(|e| e.into_inner())
    }

    /// Builds a spec against the controller's model, from the start state `(q, t)` if given.
    fn build(&mut self, spec: &TaskSpec, q: Option<&Bound<'_, PyAny>>, t: f64) -> PyResult<Box<dyn osid_tasks::Task>> {
        let q = q.map(|q| vector(q, "q", None, true)).transpose()?;
        if !t.is_finite() {
            return Err(err("non-finite value in t"));
        }
        let model = self.c().model().clone();
        spec.build(&model, q.as_deref().map(|q| osid_tasks::Start { q, t })).map_err(err)
    }

    /// Swaps in the task built from `spec` for the pushed task of its name, at the same level;
    /// restores the old task when the new one is rejected.
    fn swap(&mut self, spec: TaskSpec, q: Option<&Bound<'_, PyAny>>, t: f64) -> PyResult<()> {
        let name = spec.name().to_string();
        let level = self.level(&name)?;
        let built = self.build(&spec, q, t)?;
        let ctrl = self.c();
        let old = ctrl.remove_task(&name).map_err(err)?;
        if let Err(e) = ctrl.push_task(built, level) {
            ctrl.push_task(old, level).expect("re-pushing a task that was accepted before");
            return Err(err(e));
        }
        self.specs.insert(name, spec);
        Ok(())
    }
}

fn check_ramp(ramp: f64, t: f64) -> PyResult<()> {
    if !(ramp >= 0.0 && ramp.is_finite()) {
        return Err(err(format!("ramp must be finite and >= 0, got {ramp}")));
    }
    if !t.is_finite() {
        return Err(err("non-finite value in t"));
    }
    Ok(())
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (model, formulation = "reduced", dt = 1e-3, rank_tol = 1e-10, infeasibility_tol = 1e-7, damping_anchor = "start", map_warm_start = true))]
    fn new(model: &PyModel, formulation: &str, dt: f64, rank_tol: f64, infeasibility_tol: f64, damping_anchor: &str, map_warm_start: bool) -> PyResult<Self> {
        let formulation: Formulation = formulation.parse().map_err(err)?;
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(err(format!("dt must be > 0, got {dt}")));
        }
        if !(rank_tol > 0.0 && rank_tol < 1.0 && infeasibility_tol > 0.0 && infeasibility_tol.is_finite()) {
            return Err(err("rank_tol must be in (0, 1) and infeasibility_tol > 0"));
        }
        let mut opts = ControllerOptions { formulation, dt, rank_tol, infeasibility_tol, map_warm_start, ..Default::default() };
        opts.hqp.damping_anchor = damping_anchor.parse().map_err(|e| err(format!("damping_anchor: {e}")))?;
        Ok(PyController { ctrl: Mutex::new(Controller::new(model.inner.clone(), opts)), specs: HashMap::new() })
    }

    /// The model (shared, not copied).
    #[getter]
    fn model(&mut self) -> PyModel {
        PyModel { inner: self.c().model().clone() }
    }
    /// "full", "reduced" or "reduced_explicit_force".
    #[getter]
    fn formulation(&mut self) -> String {
        self.c().options.formulation.to_string()
    }
    /// Control period (s).
    #[getter]
    fn dt(&mut self) -> f64 {
        self.c().options.dt
    }
    #[setter]
    fn set_dt(&mut self, dt: f64) -> PyResult<()> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(err(format!("dt must be > 0, got {dt}")));
        }
        self.c().options.dt = dt;
        Ok(())
    }

    /// Adds a contact (`PlanarContact` / `PointContact`), effective at once (`ramp=0`) or with
    /// its normal-force bound ramped up from 0 over `ramp` seconds from time `t`. Raises
    /// OsidError on an unknown frame or a duplicate name.
    #[pyo3(signature = (contact, ramp = 0.0, t = 0.0))]
    fn add_contact(&mut self, contact: &Bound<'_, PyContact>, ramp: f64, t: f64) -> PyResult<()> {
        check_ramp(ramp, t)?;
        let c = contact.get().inner.clone();
        self.c().add_contact(c, ramp, t).map_err(err)
    }
    /// Removes a contact at once (`ramp=0`), or ramps its normal-force bound down to 0 over
    /// `ramp` seconds from time `t` and drops it then. Raises OsidError on an unknown name.
    #[pyo3(signature = (name, ramp = 0.0, t = 0.0))]
    fn remove_contact(&mut self, name: &str, ramp: f64, t: f64) -> PyResult<()> {
        check_ramp(ramp, t)?;
        self.c().remove_contact(name, ramp, t).map_err(err)
    }
    /// Whether a contact of that name is active (or ramping).
    fn has_contact(&mut self, name: &str) -> bool {
        self.c().has_contact(name)
    }
    /// Names of the contacts, in force-stacking order.
    #[getter]
    fn contact_names(&mut self) -> Vec<String> {
        self.c().contact_names()
    }

    /// Pushes a task at `level` (lower = higher priority). A task whose target or duration is
    /// relative to the state it starts from (an omitted `position`, an `offset`, a `duration`)
    /// needs that state: `q` (nq,) at time `t`. The task is checked against the model (frames,
    /// joints, dimensions) and moved into the controller; the handle cannot be pushed again.
    /// Raises OsidError on a bad task or a duplicate name.
    #[pyo3(signature = (task, level = 0, q = None, t = 0.0))]
    fn push(&mut self, task: &Bound<'_, PyTask>, level: i32, q: Option<&Bound<'_, PyAny>>, t: f64) -> PyResult<()> {
        let mut h = task.borrow_mut();
        if h.pushed {
            return Err(err(format!("task '{}' was already pushed (create a new task object)", h.spec.name())));
        }
        let built = self.build(&h.spec, q, t)?;
        self.c().push_task(built, level).map_err(err)?;
        self.specs.insert(h.spec.name().to_string(), h.spec.clone());
        h.pushed = true;
        Ok(())
    }
    /// Replaces the task of the same name by `task`, at the same level (its internal state, e.g.
    /// an interpolation's held acceleration, restarts). `q`, `t` as for `push`. The old task is
    /// kept if the new one is rejected (OsidError).
    #[pyo3(signature = (task, q = None, t = 0.0))]
    fn replace(&mut self, task: &Bound<'_, PyTask>, q: Option<&Bound<'_, PyAny>>, t: f64) -> PyResult<()> {
        let mut h = task.borrow_mut();
        if h.pushed {
            return Err(err(format!("task '{}' was already pushed (create a new task object)", h.spec.name())));
        }
        self.swap(h.spec.clone(), q, t)?;
        h.pushed = true;
        Ok(())
    }
    /// Sets fields of a pushed task, e.g. `set_target("com", position=[0, 0, 0.8])` or
    /// `set_target("posture", target=q[7:])`: the task is rebuilt from its spec with these fields
    /// (the names of its type's fields) at the same level, as `replace` does. Raises OsidError on
    /// an unknown task or field, or a bad value (the old task is then kept).
    #[pyo3(signature = (name, **fields))]
    fn set_target(&mut self, name: &str, fields: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let spec = self.specs.get(name).ok_or_else(|| err(format!("unknown task '{name}'")))?;
        let spec = crate::tasks::with_fields(spec, fields)?;
        self.swap(spec, None, 0.0)
    }
    /// A new (unpushed) task object with the spec of a pushed task.
    fn task(&self, name: &str) -> PyResult<PyTask> {
        let spec = self.specs.get(name).ok_or_else(|| err(format!("unknown task '{name}'")))?;
        Ok(PyTask { spec: spec.clone(), pushed: false })
    }
    /// Removes a task by name (raises OsidError if unknown).
    fn remove(&mut self, name: &str) -> PyResult<()> {
        self.c().remove_task(name).map_err(err)?;
        self.specs.remove(name);
        Ok(())
    }
    /// Moves a task to another level.
    fn set_level(&mut self, name: &str, level: i32) -> PyResult<()> {
        self.c().set_priority(name, level).map_err(err)
    }
    /// Solves `level` in damped least squares with damping `d` (0 = strict, the default): a
    /// small slack at that level for a solution that stays continuous when the level nearly
    /// exhausts the freedom left to it. Raises OsidError on a negative or non-finite `d`.
    fn set_level_damping(&mut self, level: i32, d: f64) -> PyResult<()> {
        self.c().set_level_damping(level, d).map_err(err)
    }
    /// The damping of `level` (0 when none was set).
    fn level_damping(&mut self, level: i32) -> f64 {
        self.c().level_damping(level)
    }
    /// The level of a task.
    fn level(&mut self, name: &str) -> PyResult<i32> {
        self.c().task_names().into_iter().find(|(n, _)| n == name).map(|(_, p)| p).ok_or_else(|| err(format!("unknown task '{name}'")))
    }
    /// Whether a task of that name is in the stack.
    fn has_task(&mut self, name: &str) -> bool {
        self.specs.contains_key(name)
    }
    /// `(name, level)` of every task, in push order.
    #[getter]
    fn tasks(&mut self) -> Vec<(String, i32)> {
        self.c().task_names()
    }
    /// One control tick at state `(q, v)` (nq,), (nv,) and time `t`. Raises OsidError on bad
    /// input (wrong length, NaN, bad quaternion), on a task that cannot be evaluated (e.g. a
    /// force task on an absent contact), or on a rank-deficient contact set with "reduced".
    #[pyo3(signature = (q, v, t = 0.0))]
    fn solve(&mut self, py: Python<'_>, q: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>, t: f64) -> PyResult<PyControlResult> {
        let q = vector(q, "q", None, false)?;
        let v = vector(v, "v", None, false)?;
        let ctrl = self.c();
        let out = py.detach(|| ctrl.solve(&q, &v, t).cloned()).map_err(err)?;
        Ok(PyControlResult { out })
    }

    fn __repr__(&mut self) -> String {
        let f = self.formulation();
        let c = self.c();
        format!("osid.Controller(formulation={f:?}, contacts={:?}, tasks={:?})", c.contact_names(), c.task_names())
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyControlResult>()?;
    Ok(())
}
