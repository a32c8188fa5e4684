//! Python bindings of osid-sim: `Simulator` (native contact simulator) with scenes from TOML
//! files, torque / PD / kinematic inputs, contact sensing, and `rollout` (N steps without leaving
//! Rust, under a constant input or a joint PD, with a progress callback).
use crate::convert::{err, finite_vec1};
use crate::rbd::PyModel;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use osid_sim::{ControlMode, Scene, SimOptions, Simulator};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

#[pyclass(name = "Simulator", module = "osid._osid", unsendable)]
pub struct PySimulator {
    inner: Simulator,
}

#[pymethods]
impl PySimulator {
    /// `Simulator(model, scene="flat", *, dt=1e-3, substeps=1, mu=0.8, mode="torque", kp=None,
    /// kd=None)`. `scene` is "flat", "empty" or a path to a scene TOML file (crates/sim/scenes).
    /// `mode`: "torque" (input = joint torques), "pd" (implicit joint PD servo with gains kp, kd
    /// around `set_pd_target`, input = feed-forward torque), "kinematic" (input = joint
    /// accelerations, the free-flyer follows the contact dynamics).
    #[new]
    #[pyo3(signature = (model, scene="flat", *, dt=1e-3, substeps=1, mu=0.8, mode="torque", kp=None, kd=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(model: &PyModel, scene: &str, dt: f64, substeps: usize, mu: f64, mode: &str, kp: Option<Vec<f64>>, kd: Option<Vec<f64>>) -> PyResult<Self> {
        let sc = match scene {
            "flat" => Scene::flat(mu),
            "empty" => Scene::empty(),
            path => Scene::from_file(path).map_err(|e| err(e.to_string()))?,
        };
        if !(dt.is_finite() && dt > 0.0) || substeps == 0 {
            return Err(err(format!("dt must be > 0 and substeps ≥ 1 (got {dt}, {substeps})")));
        }
        let na = model.inner.n_actuated();
        let mode = match mode {
            "torque" => ControlMode::Torque,
            "kinematic" => ControlMode::Kinematic,
            "pd" => {
                let (kp, kd) = (kp.ok_or_else(|| err("mode \"pd\" needs kp"))?, kd.ok_or_else(|| err("mode \"pd\" needs kd"))?);
                if kp.len() != na || kd.len() != na {
                    return Err(err(format!("kp and kd need {na} entries")));
                }
                ControlMode::PdServo { kp, kd }
            }
            m => return Err(err(format!("unknown mode `{m}` (torque, pd, kinematic)"))),
        };
        let opts = SimOptions { dt, substeps, mode, ..Default::default() };
        let inner = Simulator::new((*model.inner).clone(), &sc, opts).map_err(|e| err(e.to_string()))?;
        Ok(PySimulator { inner })
    }

    fn set_state(&mut self, q: PyReadonlyArray1<'_, f64>, v: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let m = self.inner.model();
        let (q, v) = (finite_vec1(&q, "q", m.nq)?, finite_vec1(&v, "v", m.nv)?);
        self.inner.set_state(&q, &v).map_err(|e| err(e.to_string()))
    }

    /// Target of the "pd" mode servo: a full configuration (nq) and velocity (nv); only the
    /// joint parts are used.
    fn set_pd_target(&mut self, q_ref: PyReadonlyArray1<'_, f64>, v_ref: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let m = self.inner.model();
        let (q, v) = (finite_vec1(&q_ref, "q_ref", m.nq)?, finite_vec1(&v_ref, "v_ref", m.nv)?);
        self.inner.set_pd_target(&q, &v).map_err(|e| err(e.to_string()))
    }

    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.q().to_vec().into_pyarray(py)
    }
    #[getter]
    fn v<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.v().to_vec().into_pyarray(py)
    }
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }
    #[getter]
    fn n_actuated(&self) -> usize {
        self.inner.n_actuated()
    }

    /// One control period with input `u` (torques, feed-forward or accelerations, by mode).
    /// A wrong size, a non-finite input or a simulation that blows up raises OsidError (naming
    /// the step).
    fn step(&mut self, u: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let u = finite_vec1(&u, "u", self.inner.n_actuated())?;
        self.inner.step(&u).map(|_| ()).map_err(|e| err(e.to_string()))
    }

    /// Contacts of the last step: a list of dicts `{body, point, normal, force, normal_force,
    /// gap}` (world frame; force = the environment's action on the robot).
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for c in self.inner.contacts() {
            let d = PyDict::new(py);
            d.set_item("body", self.inner.contact_link(c))?;
            d.set_item("object", self.inner.object_name(c.object))?;
            d.set_item("point", c.point.as_slice().to_vec())?;
            d.set_item("normal", c.normal.as_slice().to_vec())?;
            d.set_item("force", c.force.as_slice().to_vec())?;
            d.set_item("normal_force", c.normal_force())?;
            d.set_item("gap", c.gap)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// The contact wrench (force, torque) of the body carrying `frame`, at `frame`, in its axes
    /// (HRP-2's ankle force/torque sensors).
    fn ankle_wrench<'py>(&self, py: Python<'py>, frame: &str) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
        let w = self.inner.ankle_wrench(frame).map_err(|e| err(e.to_string()))?;
        Ok((w.linear.as_slice().to_vec().into_pyarray(py), w.angular.as_slice().to_vec().into_pyarray(py)))
    }

    /// Which of the named corner frames touch (a loaded contact within 5 mm).
    fn touching_corners(&self, frames: Vec<String>) -> PyResult<Vec<bool>> {
        let f: Vec<&str> = frames.iter().map(|s| s.as_str()).collect();
        self.inner.touching_corners(&f).map_err(|e| err(e.to_string()))
    }

    fn energy(&mut self) -> PyResult<f64> {
        self.inner.energy().map_err(|e| err(e.to_string()))
    }

    /// Runs `n` steps without leaving Rust, with a constant input `u` (default zeros) or, when
    /// `kp`/`kd` are given, the joint PD `u = u_ff + kp (q_ref − q) − kd q̇` (+ gravity
    /// compensation g(q) when `gravity_compensation`). `progress(step, n, t)` is called about
    /// 100 times (Ctrl-C interrupts). Returns the number of steps done.
    #[pyo3(signature = (n, u=None, *, kp=None, kd=None, q_ref=None, gravity_compensation=false, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn rollout(
        &mut self,
        py: Python<'_>,
        n: usize,
        u: Option<PyReadonlyArray1<'_, f64>>,
        kp: Option<Vec<f64>>,
        kd: Option<Vec<f64>>,
        q_ref: Option<PyReadonlyArray1<'_, f64>>,
        gravity_compensation: bool,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<usize> {
        let na = self.inner.n_actuated();
        let model = self.inner.model().clone();
        let nff = model.nv - na;
        let qoff = model.nq - na;
        let uff = match u {
            Some(a) => finite_vec1(&a, "u", na)?,
            None => vec![0.0; na],
        };
        let pd = match (kp, kd) {
            (Some(kp), Some(kd)) => {
                if kp.len() != na || kd.len() != na {
                    return Err(err(format!("kp and kd need {na} entries")));
                }
                let qr = match q_ref {
                    Some(a) => finite_vec1(&a, "q_ref", na)?,
                    None => self.inner.q()[qoff..].to_vec(),
                };
                if model.nq - qoff != na {
                    return Err(err("rollout PD needs one-dof joints only (no continuous joints)"));
                }
                Some((kp, kd, qr))
            }
            (None, None) => None,
            _ => return Err(err("give both kp and kd")),
        };
        let mut data = model.create_data();
        let every = (n / 100).max(1);
        let mut done = 0;
        let mut err_py: Option<PyErr> = None;
        let res = self.inner.rollout(
            n,
            |_, q, v, out| {
                out.copy_from_slice(&uff);
                if let Some((kp, kd, qr)) = &pd {
                    for i in 0..na {
                        out[i] += kp[i] * (qr[i] - q[qoff + i]) - kd[i] * v[nff + i];
                    }
                }
                if gravity_compensation && let Ok(g) = osid_rbd::generalized_gravity(&model, &mut data, q) {
                    for i in 0..na {
                        out[i] += g[nff + i];
                    }
                }
            },
            |info| {
                done += 1;
                if done % every == 0 {
                    if let Err(e) = py.check_signals() {
                        err_py = Some(e);
                        return false;
                    }
                    if let Some(cb) = &progress
                        && let Err(e) = cb.call1(py, (done, n, info.time))
                    {
                        err_py = Some(e);
                        return false;
                    }
                }
                true
            },
        );
        if let Some(e) = err_py {
            return Err(e);
        }
        res.map_err(|e| err(e.to_string()))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulator>()?;
    Ok(())
}
