//! Python bindings of osid-walking: `Walker`, the velocity-driven MPC walking pattern generator
//! (Herdt et al., the thesis's Appendix B, used in §4.4) on its own — footprints, CoM state and
//! velocity command in; the reference of each control tick, the MPC's plan and the gait events
//! out. Also the walking part of a run's summary (`summary["walking"]`).
use crate::convert::{err, vector};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use osid_scenario::RunSummary;
use osid_walking::{Clip, Event, Footstep, Phase, Reference, Side, VelocityCommand, Walker, WalkingParams};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The real-valued parameters by their field name: the one vocabulary of Rust
/// (`WalkingParams`), the scenario file's `[walking]` section and Python. `horizon` (an integer)
/// is handled apart.
type Field = (&'static str, fn(&mut WalkingParams) -> &mut f64);
const FIELDS: [Field; 18] = [
    ("com_height", |p| &mut p.com_height),
    ("gravity", |p| &mut p.gravity),
    ("mpc_period", |p| &mut p.mpc_period),
    ("single_support", |p| &mut p.single_support),
    ("double_support", |p| &mut p.double_support),
    ("initial_double_support", |p| &mut p.initial_double_support),
    ("foot_length", |p| &mut p.foot_length),
    ("foot_width", |p| &mut p.foot_width),
    ("zmp_margin", |p| &mut p.zmp_margin),
    ("step_max_forward", |p| &mut p.step_max_forward),
    ("step_max_backward", |p| &mut p.step_max_backward),
    ("step_min_width", |p| &mut p.step_min_width),
    ("step_max_width", |p| &mut p.step_max_width),
    ("step_nominal_width", |p| &mut p.step_nominal_width),
    ("step_max_yaw", |p| &mut p.step_max_yaw),
    ("weight_jerk", |p| &mut p.weight_jerk),
    ("weight_velocity", |p| &mut p.weight_velocity),
    ("weight_zmp", |p| &mut p.weight_zmp),
];

/// The defaults with the keyword overrides; an unknown keyword is an error naming it (the
/// values themselves are checked by `Walker::new`).
fn params_from(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<WalkingParams> {
    let mut p = WalkingParams::default();
    for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let name: String = k.extract()?;
        if name == "horizon" {
            p.horizon = v.extract().map_err(|_| err(format!("walking parameter `horizon`: expected a non-negative integer, got {v}")))?;
        } else if let Some((_, field)) = FIELDS.iter().find(|(n, _)| *n == name) {
            *field(&mut p) = v.extract().map_err(|_| err(format!("walking parameter `{name}`: expected a number, got {v}")))?;
        } else {
            let known: Vec<&str> = FIELDS.iter().map(|(n, _)| *n).chain(["horizon"]).collect();
            return Err(err(format!("unknown walking parameter `{name}` (known: {})", known.join(", "))));
        }
    }
    Ok(p)
}

fn params_dict<'py>(py: Python<'py>, p: &WalkingParams) -> PyResult<Bound<'py, PyDict>> {
    let (d, mut p) = (PyDict::new(py), p.clone());
    for (name, field) in FIELDS {
        d.set_item(name, *field(&mut p))?;
    }
    d.set_item("horizon", p.horizon)?;
    Ok(d)
}

fn side_name(s: Side) -> &'static str {
    match s {
        Side::Left => "left",
        Side::Right => "right",
    }
}

fn parse_side(s: &str) -> PyResult<Side> {
    match s {
        "left" => Ok(Side::Left),
        "right" => Ok(Side::Right),
        _ => Err(err(format!("unknown side `{s}` (left, right)"))),
    }
}

/// A footprint from an `(x, y, yaw)` sequence (finite).
fn footprint(obj: &Bound<'_, PyAny>, side: Side) -> PyResult<Footstep> {
    let v = vector(obj, &format!("{} footprint (x, y, yaw)", side_name(side)), Some(3), true)?;
    Ok(Footstep { side, x: v[0], y: v[1], yaw: v[2] })
}

fn xy(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 2]> {
    let v = vector(obj, what, Some(2), true)?;
    Ok([v[0], v[1]])
}

fn foot_tuple(f: &Footstep) -> (f64, f64, f64) {
    (f.x, f.y, f.yaw)
}

fn command_dict<'py>(py: Python<'py>, c: &VelocityCommand) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("vx", c.vx)?;
    d.set_item("vy", c.vy)?;
    d.set_item("wz", c.wz)?;
    Ok(d)
}

fn clip_dict<'py>(py: Python<'py>, c: &Clip) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("requested", command_dict(py, &c.requested)?)?;
    d.set_item("applied", command_dict(py, &c.applied)?)?;
    Ok(d)
}

fn reference_dict<'py>(py: Python<'py>, r: &Reference) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", r.t)?;
    d.set_item("com", (r.com[0], r.com[1]))?;
    d.set_item("com_vel", (r.com_vel[0], r.com_vel[1]))?;
    d.set_item("com_acc", (r.com_acc[0], r.com_acc[1]))?;
    d.set_item("zmp", (r.zmp[0], r.zmp[1]))?;
    let (phase, stance) = match r.phase {
        Phase::Standing => ("standing", None),
        Phase::Double => ("double", None),
        Phase::Single { stance } => ("single", Some(side_name(stance))),
    };
    d.set_item("phase", phase)?;
    d.set_item("stance", stance)?;
    d.set_item("left", foot_tuple(&r.left))?;
    d.set_item("right", foot_tuple(&r.right))?;
    let swing = match &r.swing {
        None => None,
        Some(s) => {
            let sd = PyDict::new(py);
            sd.set_item("side", side_name(s.side))?;
            sd.set_item("from", foot_tuple(&s.from))?;
            sd.set_item("to", foot_tuple(&s.to))?;
            sd.set_item("t_lift", s.t_lift)?;
            sd.set_item("t_land", s.t_land)?;
            Some(sd)
        }
    };
    d.set_item("swing", swing)?;
    d.set_item("heading", r.heading)?;
    Ok(d)
}

fn event_dict<'py>(py: Python<'py>, e: &Event) -> PyResult<Bound<'py, PyDict>> {
    let (kind, side, t, at) = match e {
        Event::Lift { side, t } => ("lift", Some(side_name(*side)), *t, None),
        Event::Land { side, at, t } => ("land", Some(side_name(*side)), *t, Some(foot_tuple(at))),
        Event::Stopped { t } => ("stopped", None, *t, None),
    };
    let d = PyDict::new(py);
    d.set_item("kind", kind)?;
    d.set_item("side", side)?;
    d.set_item("t", t)?;
    d.set_item("at", at)?;
    Ok(d)
}

fn xy_array<'py>(py: Python<'py>, v: &[[f64; 2]]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((v.len(), 2), |(i, j)| v[i][j]).into_pyarray(py)
}

/// `Walker(left, right, com=None, **params)`: the pattern generator standing on the
/// footprints `left` and `right` (`(x, y, yaw)`, world, sole centres) with its CoM at rest
/// above `com` (`(x, y)`, default the middle of the feet). `params` are the fields of
/// `osid_walking::WalkingParams` (com_height, mpc_period, horizon, single_support, …), the
/// same names as in a scenario's `[walking]` section. Every bad input (unknown keyword, a value
/// out of its domain, NaN or inf) raises `osid.OsidError`.
#[pyclass(name = "Walker", module = "osid._osid", unsendable)]
pub struct PyWalker {
    inner: Walker,
}

#[pymethods]
impl PyWalker {
    #[new]
    #[pyo3(signature = (left, right, com=None, **params))]
    fn new(left: &Bound<'_, PyAny>, right: &Bound<'_, PyAny>, com: Option<&Bound<'_, PyAny>>, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let p = params_from(params)?;
        let (l, r) = (footprint(left, Side::Left)?, footprint(right, Side::Right)?);
        let com = match com {
            Some(c) => xy(c, "com (x, y)")?,
            None => [(l.x + r.x) / 2.0, (l.y + r.y) / 2.0],
        };
        let inner = Walker::new(p, l, r, com).map_err(err)?;
        Ok(PyWalker { inner })
    }

    /// The velocity command in the robot's heading frame (forward, leftward m/s, yaw rate
    /// rad/s), used from the next MPC period; all zero stops. Returns None, or
    /// `{"requested": {vx, vy, wz}, "applied": {vx, vy, wz}}` when the step limits clipped it.
    #[pyo3(signature = (vx=0.0, vy=0.0, wz=0.0))]
    fn set_command<'py>(&mut self, py: Python<'py>, vx: f64, vy: f64, wz: f64) -> PyResult<Option<Bound<'py, PyDict>>> {
        let clip = self.inner.set_command(VelocityCommand { vx, vy, wz }).map_err(err)?;
        clip.map(|c| clip_dict(py, &c)).transpose()
    }

    /// Advances the clock by `dt` (s; it must divide the MPC period), replans at a period
    /// boundary and returns the reference at the new time (the `reference` dict).
    fn tick<'py>(&mut self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyDict>> {
        let r = self.inner.tick(dt).map_err(err)?;
        reference_dict(py, r)
    }

    /// The reference at the current time: `t`, `com`, `com_vel`, `com_acc`, `zmp` (x, y),
    /// `phase` ("standing", "double", "single"), `stance` ("left", "right", None), the
    /// footprints `left` and `right` (x, y, yaw), `swing` (None or a dict `side`, `from`, `to`,
    /// `t_lift`, `t_land`) and `heading` (rad).
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        reference_dict(py, self.inner.reference())
    }

    /// The last MPC solution: `footsteps` (list of (side, x, y, yaw) in landing order, empty
    /// while standing), `zmp` and `com` (numpy (N, 2) previews), `iterations`, `solve_us`.
    #[getter]
    fn plan<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.plan();
        let steps = PyList::empty(py);
        for f in &p.footsteps {
            steps.append((side_name(f.side), f.x, f.y, f.yaw))?;
        }
        let d = PyDict::new(py);
        d.set_item("footsteps", steps)?;
        d.set_item("zmp", xy_array(py, &p.zmp))?;
        d.set_item("com", xy_array(py, &p.com))?;
        d.set_item("iterations", p.iterations)?;
        d.set_item("solve_us", p.solve_us)?;
        Ok(d)
    }

    /// The gait events since the last call, in order: dicts `kind` ("lift", "land",
    /// "stopped"), `side` (None for "stopped"), `t`, `at` (the new footprint of a "land").
    fn events<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for e in self.inner.drain_events() {
            out.append(event_dict(py, &e)?)?;
        }
        Ok(out)
    }

    /// Where a foot really is (e.g. after a compliant landing); later plans start from it.
    fn set_footprint(&mut self, side: &str, x: f64, y: f64, yaw: f64) -> PyResult<()> {
        let side = parse_side(side)?;
        if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
            return Err(err(format!("non-finite value in the {} footprint", side_name(side))));
        }
        self.inner.set_footprint(side, Footstep { side, x, y, yaw });
        Ok(())
    }

    /// Replaces the CoM state at the current time (measured-state feedback): position,
    /// velocity and acceleration (x, y); the next plans start from it.
    #[pyo3(signature = (com, vel=None, acc=None))]
    fn reset_com(&mut self, com: &Bound<'_, PyAny>, vel: Option<&Bound<'_, PyAny>>, acc: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let c = xy(com, "com (x, y)")?;
        let v = vel.map(|v| xy(v, "CoM velocity (x, y)")).transpose()?.unwrap_or_default();
        let a = acc.map(|a| xy(a, "CoM acceleration (x, y)")).transpose()?.unwrap_or_default();
        self.inner.reset_com(c, v, a).map_err(err)
    }

    /// The parameters (every field by name).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, self.inner.params())
    }
}

/// A run's walking measurements (`summary["walking"]`, None without a `[walking]` section):
/// steps and landings by first-touch case, stance slip, velocity tracking, heading, distance,
/// the stop, and the ZMP and leg-distance monitors when their checks are on.
pub(crate) fn summary_walking<'py>(py: Python<'py>, s: &RunSummary) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(w) = &s.walking else { return Ok(None) };
    let d = PyDict::new(py);
    d.set_item("steps", w.steps())?;
    d.set_item("flat", w.flat)?;
    d.set_item("two_points", w.two_points)?;
    d.set_item("one_point", w.one_point)?;
    d.set_item("holds", w.holds)?;
    d.set_item("on_obstacle", w.on_obstacle)?;
    d.set_item("clipped", w.clipped)?;
    d.set_item("max_stance_slip", w.max_stance_slip)?;
    d.set_item("velocity_error_mean", w.velocity_error_mean)?;
    d.set_item("velocity_error_max", w.velocity_error_max)?;
    d.set_item("velocity_steps", w.velocity_steps)?;
    d.set_item("heading", w.heading)?;
    d.set_item("distance", w.distance)?;
    d.set_item("stopped_at", w.stopped_at)?;
    d.set_item("zmp_inside_fraction", s.zmp_inside_fraction)?;
    d.set_item("min_zmp_margin", s.min_zmp_margin)?;
    d.set_item("min_leg_distance", s.min_leg_distance)?;
    let landings = PyList::empty(py);
    for l in &w.landings {
        let ld = PyDict::new(py);
        ld.set_item("step", l.step)?;
        ld.set_item("side", l.side)?;
        ld.set_item("case", l.case)?;
        ld.set_item("t", l.t)?;
        ld.set_item("position", (l.position[0], l.position[1], l.position[2]))?;
        ld.set_item("on_obstacle", l.on_obstacle)?;
        landings.append(ld)?;
    }
    d.set_item("landings", landings)?;
    Ok(Some(d))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWalker>()?;
    Ok(())
}
