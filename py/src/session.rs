//! Python bindings of osid-scenario: `Session`, a closed-loop run of a scenario (robot, scene,
//! controller, timeline) against the native simulator, rapier, or kinematic integration, with
//! the MCAP log. The Python wrapper `osid.session` adds the tqdm progress bar and a TOML writer
//! for scenarios built in code.
use crate::convert::err;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use nalgebra::Vector3;
use numpy::PyReadonlyArray1;
use osid_scenario::{ExternalPlant, RunSummary, Scenario, SensedContact, Session, SessionOptions};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};

#[pyclass(name = "Session", module = "osid._osid", unsendable)]
pub struct PySession {
    inner: Option<Session>,
    summary: Option<RunSummary>,
    history: Option<osid_scenario::History>,
}

/// The capture-point step's report (§4.5.2), `None` without `[stepping]`.
fn summary_stepping<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(st) = &s.stepping else { return Ok(None) };
    let d = PyDict::new(py);
    d.set_item("foot", st.foot.clone())?;
    let times = [("t_cp_exit", st.t_cp_exit), ("t_lift", st.t_lift), ("t_stage2", st.t_stage2), ("t_land", st.t_land), ("t_com_exit", st.t_com_exit), ("t_cp_inside_new", st.t_cp_inside_new)];
    for (k, v) in times {
        d.set_item(k, v)?;
    }
    d.set_item("landing", st.landing.map(|p| (p[0], p[1])))?;
    d.set_item("cp_margin_at_land", st.cp_margin_at_land)?;
    d.set_item("max_cp_outside_extended", st.max_cp_outside_extended)?;
    Ok(Some(d))
}

fn summary_dict<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("scenario", &s.scenario)?;
    d.set_item("passed", s.passed())?;
    d.set_item("report", s.report())?;
    d.set_item("failure", s.failure.clone())?;
    d.set_item("ticks", s.ticks)?;
    d.set_item("t_end", s.t_end)?;
    d.set_item("steps_fired", s.steps_fired)?;
    d.set_item("steps_total", s.steps_total)?;
    d.set_item("median_us", s.median_us)?;
    d.set_item("p99_us", s.p99_us)?;
    d.set_item("max_us", s.max_us)?;
    d.set_item("min_base_height", s.min_base_height)?;
    d.set_item("min_normal_force", s.min_normal_force)?;
    d.set_item("max_force_jump", s.max_force_jump)?;
    d.set_item("max_contact_transient", s.max_contact_transient)?;
    d.set_item("contact_transient_at", s.contact_transient_at.clone())?;
    d.set_item("max_contact_sensed_peak", s.max_contact_sensed_peak)?;
    d.set_item("min_sensed_normal_force", s.min_sensed_normal_force)?;
    d.set_item("max_limit_violation", s.max_limit_violation)?;
    d.set_item("max_iterations", s.max_iterations)?;
    d.set_item("iteration_limit_ticks", s.iteration_limit_ticks)?;
    d.set_item("final_task_error", s.final_task_error.clone())?;
    d.set_item("max_slip", s.max_slip.clone())?;
    d.set_item("final_contact_fz", s.final_contact_fz.clone())?;
    d.set_item("dropped_frames", s.dropped_frames)?;
    d.set_item("walking", crate::walking::summary_walking(py, s)?)?;
    d.set_item("stepping", summary_stepping(py, s)?)?;
    let inf = PyList::empty(py);
    for (n, p, sl) in &s.infeasible {
        inf.append((n, *p, *sl))?;
    }
    d.set_item("infeasible", inf)?;
    let checks = PyList::empty(py);
    for c in &s.checks {
        let cd = PyDict::new(py);
        cd.set_item("name", &c.name)?;
        cd.set_item("passed", c.passed)?;
        cd.set_item("detail", &c.detail)?;
        checks.append(cd)?;
    }
    d.set_item("checks", checks)?;
    if let Some(l) = &s.log {
        let ld = PyDict::new(py);
        ld.set_item("ticks", l.ticks)?;
        ld.set_item("messages", l.messages)?;
        ld.set_item("bytes", l.bytes)?;
        ld.set_item("dropped", l.dropped)?;
        d.set_item("log", ld)?;
    } else {
        d.set_item("log", py.None())?;
    }
    Ok(d)
}

fn rows_array<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> Bound<'py, numpy::PyArray2<f64>> {
    let n = rows.len();
    let m = rows.first().map(|r| r.len()).unwrap_or(0);
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    Array2::from_shape_vec((n, m), flat).unwrap_or_else(|_| Array2::zeros((0, 0))).into_pyarray(py)
}

#[pymethods]
impl PySession {
    /// `Session(scenario, *, out=None, force=False, backend=None, mode=None, duration=None,
    /// formulation=None, keep_history=True, base_dir=None, seed=None, exact_log=False)`.
    ///
    /// `scenario` is a path to a scenario TOML file, or the TOML text itself (relative paths in
    /// it resolve against `base_dir`, default the working directory). `out` writes the MCAP log
    /// (an existing file is an error unless `force`). `backend` ("native", "rapier", or
    /// "external": the caller drives the plant with `push_state`, `push_contacts`, `step` and
    /// `command`), `mode`
    /// ("torque", "kinematic"), `duration` (s) and `formulation` override the file; `seed`
    /// reseeds the scene's random generators (`[scene] seed`). `exact_log` logs every topic at
    /// every tick with numbers in full (default: 3D topics at 100 Hz, plot numbers with 6
    /// significant digits). Raises
    /// OsidError with file:line on a bad scenario.
    #[new]
    #[pyo3(signature = (scenario, *, out=None, force=false, backend=None, mode=None, duration=None, formulation=None, keep_history=true, base_dir=None, seed=None, exact_log=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &str,
        out: Option<PathBuf>,
        force: bool,
        backend: Option<String>,
        mode: Option<String>,
        duration: Option<f64>,
        formulation: Option<String>,
        keep_history: bool,
        base_dir: Option<PathBuf>,
        seed: Option<u64>,
        exact_log: bool,
    ) -> PyResult<PySession> {
        let looks_like_path = !scenario.contains('\n') && (scenario.ends_with(".toml") || Path::new(scenario).exists());
        let sc = if looks_like_path {
            Scenario::from_file(scenario)
        } else {
            let dir = base_dir.unwrap_or_else(|| std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")));
            Scenario::from_str(scenario, Path::new("<scenario>"), &dir)
        }
        .map_err(|e| err(e.to_string()))?;
        if let Some(d) = duration
            && !(d.is_finite() && d > 0.0)
        {
            return Err(err(format!("duration must be a positive number of seconds, got {d}")));
        }
        let opts = SessionOptions { out, force, backend, mode, duration, formulation, keep_history, seed, exact_log };
        let s = Session::new(sc, opts).map_err(|e| err(e.to_string()))?;
        Ok(PySession { inner: Some(s), summary: None, history: None })
    }

    /// Number of ticks of the whole run (duration / dt).
    #[getter]
    fn ticks(&self) -> PyResult<usize> {
        Ok(self.inner.as_ref().map(|s| s.ticks()).unwrap_or(0))
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.as_ref().map(|s| s.time()).unwrap_or(f64::NAN)
    }

    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.inner.as_ref().ok_or_else(|| err("the session has finished"))?;
        Ok(s.q().to_vec().into_pyarray(py))
    }

    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.inner.as_ref().ok_or_else(|| err("the session has finished"))?;
        Ok(s.v().to_vec().into_pyarray(py))
    }

    /// One control tick; returns False once the run has ended (duration, a `stop` step, a
    /// failure). A solver or simulator failure raises OsidError naming the tick.
    fn step(&mut self) -> PyResult<bool> {
        let s = self.inner.as_mut().ok_or_else(|| err("the session has finished"))?;
        if s.ended() || s_tick_done(s) {
            return Ok(false);
        }
        s.step().map_err(|e| err(e.to_string()))
    }

    /// Runs `n` ticks (default: to the end) without leaving Rust, calling `progress(tick, ticks,
    /// t)` about 100 times (and checking for Ctrl-C). Returns the number of ticks run.
    #[pyo3(signature = (n=None, progress=None))]
    fn advance(&mut self, py: Python<'_>, n: Option<usize>, progress: Option<Py<PyAny>>) -> PyResult<usize> {
        let s = self.inner.as_mut().ok_or_else(|| err("the session has finished"))?;
        let total = s.ticks();
        let n = n.unwrap_or(total);
        let every = (total / 100).max(1);
        let mut done = 0;
        let start_tick = (s.time() / dt_of(s)).round() as usize;
        while done < n && !s.ended() && !s_tick_done(s) {
            if !s.step().map_err(|e| err(e.to_string()))? {
                done += 1;
                break;
            }
            done += 1;
            if (start_tick + done) % every == 0 {
                py.check_signals()?;
                if let Some(cb) = &progress {
                    cb.call1(py, (start_tick + done, total, s.time()))?;
                }
            }
        }
        Ok(done)
    }

    /// External plant: the state measured at time `t` (pushed before each `step`).
    fn push_state(&mut self, t: f64, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let (q, v) = (crate::convert::vec1(&q).into_owned(), crate::convert::vec1(&v).into_owned());
        if !t.is_finite() || q.iter().chain(&v).any(|x| !x.is_finite()) {
            return Err(err("external plant: non-finite value in the state"));
        }
        external(&mut self.inner)?.push_state(t, &q, &v).map_err(err)
    }

    /// External plant: the contacts sensed with the pushed state, dicts with `body` (or
    /// `joint`), `point`, `normal` and `force` (world axes; `osid.Simulator.contacts()` gives
    /// them). Without a call, the monitors take the controller's contacts.
    fn push_contacts(&mut self, contacts: &Bound<'_, PyList>) -> PyResult<()> {
        let model = self.inner.as_ref().ok_or_else(|| err("the session has finished"))?.model().clone();
        let sensed = contacts
            .iter()
            .map(|c| c.cast::<PyDict>().map_err(|_| err("a contact is a dict")).and_then(|d| sensed_contact(&model, &d)))
            .collect::<PyResult<Vec<_>>>()?;
        external(&mut self.inner)?.push_contacts(sensed);
        Ok(())
    }

    /// The contacts the plant sensed on the last step, as dicts with `joint` and `body` (the
    /// robot body's link, as `push_contacts` takes them), `point`, `normal` and `force` (world axes, the environment on the robot); `None` for the
    /// kinematic plant, which senses none.
    fn sensed_contacts<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyList>>> {
        let s = self.inner.as_ref().ok_or_else(|| err("the session has finished"))?;
        let Some(contacts) = s.plant().contacts() else { return Ok(None) };
        let out = PyList::empty(py);
        for c in contacts {
            let d = PyDict::new(py);
            let m = s.model();
            let body = m.frames.iter().find(|f| f.parent_joint == c.joint && f.kind == osid_rbd::FrameKind::Body).map_or(m.names[c.joint].as_str(), |f| f.name.as_str());
            d.set_item("joint", c.joint)?;
            d.set_item("body", body)?;
            d.set_item("point", [c.point.x, c.point.y, c.point.z])?;
            d.set_item("normal", [c.normal.x, c.normal.y, c.normal.z])?;
            d.set_item("force", [c.force.x, c.force.y, c.force.z])?;
            out.append(d)?;
        }
        Ok(Some(out))
    }

    /// External plant: the last tick's command, `(tau, qdd)` (actuated torques, accelerations).
    #[getter]
    fn command<'py>(&mut self, py: Python<'py>) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let p = external(&mut self.inner)?;
        Ok((PyArray1::from_slice(py, p.tau()), PyArray1::from_slice(py, p.qdd())))
    }

    /// External plant: the forces the scenario's pushes (`[[pushes]]`) hold on the plant during
    /// the last tick's step, to apply with `command`: dicts with `joint` (the body's osid joint),
    /// `body` (its link name), `point` (in the body's joint frame, m) and `force` (world, N).
    /// Empty when no push is active. `osid.mujoco` applies them as `xfrc_applied`.
    #[getter]
    fn external_forces<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let model = self.inner.as_ref().ok_or_else(|| err("the session has finished"))?.model().clone();
        let out = PyList::empty(py);
        for f in external(&mut self.inner)?.external_forces() {
            let d = PyDict::new(py);
            d.set_item("joint", f.joint)?;
            d.set_item("body", body_link(&model, f.joint))?;
            d.set_item("point", f.point.as_slice().to_vec().into_pyarray(py))?;
            d.set_item("force", f.force.as_slice().to_vec().into_pyarray(py))?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// What another simulator needs to build this scenario's plant: `urdf`, `package_dirs`,
    /// `free_flyer`, `armature`, `dt`, `substeps`, `duration` and `scene` (`name`, `objects`:
    /// dicts with `name`, `type`, `friction`, `position`, `rotation` and the shape's fields, as
    /// osid-sim parsed them). The MuJoCo plant (`osid.mujoco`) is built from it.
    fn plant_spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.as_ref().ok_or_else(|| err("the session has finished"))?;
        crate::plant_spec::plant_spec(py, &s.scenario)
    }

    /// Ends the run: evaluates the checks, closes the log, returns the summary as a dict
    /// (`passed`, `report`, `failure`, `checks`, `final_task_error`, timings, …).
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        if let Some(s) = self.inner.take() {
            self.history = s.history().cloned();
            let sum = s.finish().map_err(|e| err(e.to_string()))?;
            self.summary = Some(sum);
        }
        let s = self.summary.as_ref().ok_or_else(|| err("no summary"))?;
        summary_dict(py, s)
    }

    /// Per-tick arrays (numpy): `t`, `q` (N×nq), `v`, `tau`, `com` (N×3), `base_height`,
    /// `total_us`, and dicts `task_error` (name → N) and `contact_fz` (name → N, NaN while
    /// absent). Empty unless `keep_history`.
    fn history<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let h = match (&self.inner, &self.history) {
            (Some(s), _) => s.history().cloned(),
            (None, h) => h.clone(),
        }
        .unwrap_or_default();
        let d = PyDict::new(py);
        d.set_item("t", h.t.clone().into_pyarray(py))?;
        d.set_item("q", rows_array(py, &h.q))?;
        d.set_item("v", rows_array(py, &h.v))?;
        d.set_item("tau", rows_array(py, &h.tau))?;
        let com: Vec<Vec<f64>> = h.com.iter().map(|c| c.to_vec()).collect();
        d.set_item("com", rows_array(py, &com))?;
        d.set_item("base_height", h.base_height.clone().into_pyarray(py))?;
        d.set_item("total_us", h.total_us.clone().into_pyarray(py))?;
        let te = PyDict::new(py);
        for (k, v) in &h.task_error {
            te.set_item(k, v.clone().into_pyarray(py))?;
        }
        d.set_item("task_error", te)?;
        let cf = PyDict::new(py);
        for (k, v) in &h.contact_fz {
            cf.set_item(k, v.clone().into_pyarray(py))?;
        }
        d.set_item("contact_fz", cf)?;
        Ok(d)
    }
}

/// The session's external plant (`backend="external"`).
fn external(s: &mut Option<Session>) -> PyResult<&mut ExternalPlant> {
    let s = s.as_mut().ok_or_else(|| err("the session has finished"))?;
    s.external().ok_or_else(|| err("the session has no external plant (create it with backend=\"external\")"))
}

/// One sensed contact from a dict with `body` (a link or frame name) or `joint` (an index), and
/// `point`, `normal`, `force` (world, 3 each) and optionally `gap` (signed distance, m; 0 when
/// absent): the form of `osid.Simulator.contacts()`.
fn sensed_contact(model: &osid_rbd::Model, d: &Bound<'_, PyDict>) -> PyResult<SensedContact> {
    let get = |k: &str| d.get_item(k).ok().flatten();
    let joint = match (get("joint"), get("body")) {
        (Some(j), _) => j.extract::<usize>().map_err(|_| err("contact `joint`: expected an index"))?,
        (None, Some(b)) => {
            let name: String = b.extract().map_err(|_| err("contact `body`: expected a name"))?;
            let f = model.frame_id(&name).map_err(|_| err(format!("contact: unknown body `{name}`")))?;
            model.frames[f].parent_joint
        }
        (None, None) => return Err(err("a contact needs `body` or `joint`")),
    };
    if joint >= model.njoints {
        return Err(err(format!("contact: joint {joint} out of range (the model has {})", model.njoints)));
    }
    let v3 = |k: &str| -> PyResult<Vector3<f64>> {
        let x = get(k).ok_or_else(|| err(format!("a contact needs `{k}`")))?;
        crate::convert::vec3(&x, &format!("contact `{k}`"))
    };
    let gap = match get("gap") {
        Some(g) => g.extract::<f64>().map_err(|_| err("contact `gap` must be a number".to_string()))?,
        None => 0.0,
    };
    if !gap.is_finite() {
        return Err(err(format!("contact `gap` must be finite, got {gap}")));
    }
    Ok(SensedContact { joint, point: v3("point")?, normal: v3("normal")?, force: v3("force")?, gap })
}

/// The link (body frame) a joint moves: the first body frame whose parent is `joint`.
fn body_link(model: &osid_rbd::Model, joint: usize) -> String {
    model.frames.iter().find(|f| f.parent_joint == joint && f.kind == osid_rbd::FrameKind::Body).map(|f| f.name.clone()).unwrap_or_default()
}

fn s_tick_done(s: &Session) -> bool {
    s.time() >= s.ticks() as f64 * dt_of(s) - 1e-9
}

fn dt_of(s: &Session) -> f64 {
    *s.scenario.spec.dt.get_ref()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySession>()?;
    Ok(())
}
