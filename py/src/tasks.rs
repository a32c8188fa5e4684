//! Python bindings of osid-tasks: `Controller`, the contacts (`PlanarContact`, `PointContact`),
//! the solve result (`ControlResult`) and the task classes (the `osid.tasks` submodule).
//!
//! A task object is an immutable description (a [`Spec`]) held by a Python handle. `push` builds
//! the Rust `Box<dyn Task>` from it against the controller's model (a posture with `joints=None`
//! needs the model's joint list) and marks the handle as consumed: pushing it again raises.
//! The controller keeps a side table name → spec, so `set_target` rebuilds the task with the new
//! target, and swaps it in at the same level (restoring the old one if the new one is rejected).
use crate::rbd::{err, PyModel};
use nalgebra::{Matrix3, Vector2, Vector3};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods};
use osid_rbd::{Model, SE3};
use osid_tasks::tasks as tk;
use osid_tasks::{Contact, ControlOutput, Controller, ControllerOptions, Formulation, Friction, Gains, SolveStatus, Task};
use pyo3::prelude::*;
use pyo3::PyClassInitializer;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::Mutex;

// ------------------------------------------------------------------------------ array helpers

/// Any array-like → (shape, row-major data) as float64; a failed conversion is an OsidError.
fn array_any(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let a: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|e| err(format!("{what}: expected a float64 array ({e})")))?;
    let shape = a.shape().to_vec();
    let data: Vec<f64> = a.as_array().iter().copied().collect();
    Ok((shape, data))
}

/// A 1-D float vector, of length `len` when given; non-finite entries are rejected when `finite`.
fn vector(obj: &Bound<'_, PyAny>, what: &str, len: Option<usize>, finite: bool) -> PyResult<Vec<f64>> {
    let (shape, data) = array_any(obj, what)?;
    if shape.len() != 1 {
        return Err(err(format!("{what}: expected a 1-D array, got shape {shape:?}")));
    }
    if let Some(n) = len
        && data.len() != n
    {
        return Err(err(format!("{what} has length {}, expected {n}", data.len())));
    }
    if finite && data.iter().any(|x| !x.is_finite()) {
        return Err(err(format!("non-finite value in {what}")));
    }
    Ok(data)
}

fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let v = vector(obj, what, Some(3), true)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn vec2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector2<f64>> {
    let v = vector(obj, what, Some(2), true)?;
    Ok(Vector2::new(v[0], v[1]))
}

/// An `(n, cols)` finite float matrix, as rows.
fn rows(obj: &Bound<'_, PyAny>, what: &str, cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let (shape, data) = array_any(obj, what)?;
    if shape.len() != 2 || shape[1] != cols {
        return Err(err(format!("{what}: expected an array of shape (n, {cols}), got shape {shape:?}")));
    }
    if data.iter().any(|x| !x.is_finite()) {
        return Err(err(format!("non-finite value in {what}")));
    }
    Ok(data.chunks(cols).map(|c| c.to_vec()).collect())
}

/// A 4×4 homogeneous transform → SE3 (rotation orthonormal with det +1 to 1e-6, last row 0 0 0 1).
fn se3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<SE3> {
    let (shape, h) = array_any(obj, what)?;
    if shape != [4, 4] {
        return Err(err(format!("{what}: expected a 4x4 homogeneous matrix, got shape {shape:?}")));
    }
    if h.iter().any(|x| !x.is_finite()) {
        return Err(err(format!("non-finite value in {what}")));
    }
    let at = |i: usize, j: usize| h[4 * i + j];
    let r = Matrix3::from_fn(at);
    let p = Vector3::new(at(0, 3), at(1, 3), at(2, 3));
    let last = [at(3, 0), at(3, 1), at(3, 2), at(3, 3)];
    if last != [0.0, 0.0, 0.0, 1.0] {
        return Err(err(format!("{what}: the last row of a homogeneous matrix must be [0, 0, 0, 1], got {last:?}")));
    }
    let ortho = (r.transpose() * r - Matrix3::identity()).amax();
    if ortho > 1e-6 || r.determinant() <= 0.0 {
        return Err(err(format!("{what}: the rotation block is not a rotation (|RᵀR − I| = {ortho:.2e}, det = {:.6})", r.determinant())));
    }
    Ok(SE3::new(r, p))
}

fn mask<const N: usize>(obj: Option<Vec<bool>>, what: &str) -> PyResult<[bool; N]> {
    match obj {
        None => Ok([true; N]),
        Some(v) => {
            let n = v.len();
            let m: [bool; N] = v.try_into().map_err(|_| err(format!("{what} has length {n}, expected {N}")))?;
            if !m.iter().any(|x| *x) {
                return Err(err(format!("{what}: empty mask (no axis selected)")));
            }
            Ok(m)
        }
    }
}

/// `kv` defaults to critical damping `2√kp`.
fn gains(name: &str, kp: f64, kv: Option<f64>) -> PyResult<(f64, f64)> {
    let kv = kv.unwrap_or(2.0 * kp.max(0.0).sqrt());
    if !(kp >= 0.0 && kp.is_finite() && kv >= 0.0 && kv.is_finite()) {
        return Err(err(format!("task '{name}': gains must be finite and >= 0 (kp = {kp}, kv = {kv})")));
    }
    Ok((kp, kv))
}

fn positive_opt(name: &str, what: &str, x: Option<f64>) -> PyResult<Option<f64>> {
    match x {
        Some(v) if !(v > 0.0 && v.is_finite()) => Err(err(format!("task '{name}': {what} must be > 0, got {v}"))),
        _ => Ok(x),
    }
}

// ------------------------------------------------------------------------------ task specs

/// A scalar or per-joint gain.
#[derive(Clone, Debug)]
enum PerJoint {
    Scalar(f64),
    Each(Vec<f64>),
}

impl PerJoint {
    fn from_py(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<PerJoint> {
        if let Ok(x) = obj.extract::<f64>() {
            return Ok(PerJoint::Scalar(x));
        }
        Ok(PerJoint::Each(vector(obj, what, None, false)?))
    }
    fn expand(&self, n: usize) -> Vec<f64> {
        match self {
            PerJoint::Scalar(x) => vec![*x; n],
            PerJoint::Each(v) => v.clone(),
        }
    }
    fn check(&self, name: &str, what: &str) -> PyResult<()> {
        let bad = match self {
            PerJoint::Scalar(x) => !(*x >= 0.0 && x.is_finite()),
            PerJoint::Each(v) => v.iter().any(|x| !(*x >= 0.0 && x.is_finite())),
        };
        if bad {
            return Err(err(format!("task '{name}': {what} must be finite and >= 0")));
        }
        Ok(())
    }
}

/// Everything needed to (re)build a task.
#[derive(Clone, Debug)]
enum Spec {
    Se3 { frame: String, target: SE3, kp: f64, kv: f64, mask: [bool; 6], local: bool },
    Com { target: Vector3<f64>, kp: f64, kv: f64, mask: [bool; 3] },
    Posture { joints: Option<Vec<String>>, target: Vec<f64>, kp: PerJoint, kv: Option<PerJoint> },
    Gaze { frame: String, point: Vector3<f64>, image_target: Vector2<f64>, kp: f64, kv: f64 },
    JointPositionLimits { preview: Option<f64>, margin: f64, damping_ratio: f64 },
    JointVelocityLimits { horizon: Option<f64>, scale: f64 },
    TorqueLimits { scale: f64 },
    Interpolation { frame: String, target: Vector3<f64>, target_vel: Vector3<f64>, t_final: f64, threshold: f64 },
    CapturePoint { halfplanes: Vec<(Vector2<f64>, f64)>, preview: Option<f64>, gravity: f64 },
    ForceRegularization { contacts: Vec<String> },
    ForceRate { max_rate: f64, contacts: Vec<String> },
    Cop { contact: String, target: Vector3<f64> },
    NormalForce { contact: String, target: f64 },
    TorqueRegularization { reference: Vec<f64> },
}

impl Spec {
    fn kind(&self) -> &'static str {
        match self {
            Spec::Se3 { .. } => "SE3",
            Spec::Com { .. } => "Com",
            Spec::Posture { .. } => "Posture",
            Spec::Gaze { .. } => "Gaze",
            Spec::JointPositionLimits { .. } => "JointPositionLimits",
            Spec::JointVelocityLimits { .. } => "JointVelocityLimits",
            Spec::TorqueLimits { .. } => "TorqueLimits",
            Spec::Interpolation { .. } => "Interpolation",
            Spec::CapturePoint { .. } => "CapturePoint",
            Spec::ForceRegularization { .. } => "ForceRegularization",
            Spec::ForceRate { .. } => "ForceRate",
            Spec::Cop { .. } => "Cop",
            Spec::NormalForce { .. } => "NormalForce",
            Spec::TorqueRegularization { .. } => "TorqueRegularization",
        }
    }

    /// The Rust task (checked against the model by `Controller::push_task`).
    fn build(&self, name: &str, model: &Model) -> Box<dyn Task> {
        match self {
            Spec::Se3 { frame, target, kp, kv, mask, local } => {
                let axes = if *local { tk::Se3Frame::Local } else { tk::Se3Frame::World };
                Box::new(tk::Se3::new(name, frame, *target, Gains::Fixed { kp: *kp, kv: *kv }).with_mask(*mask).with_axes(axes))
            }
            Spec::Com { target, kp, kv, mask } => Box::new(tk::Com::new(name, *target, Gains::Fixed { kp: *kp, kv: *kv }).with_mask(*mask)),
            Spec::Posture { joints, target, kp, kv } => {
                let joints = joints.clone().unwrap_or_else(|| model.actuated_joint_names());
                let n = joints.len();
                let kpv = kp.expand(n);
                let kvv = match kv {
                    Some(k) => k.expand(n),
                    None => kpv.iter().map(|k| 2.0 * k.sqrt()).collect(),
                };
                Box::new(tk::Posture::new(name, joints, target.clone(), kpv, kvv))
            }
            Spec::Gaze { frame, point, image_target, kp, kv } => {
                let mut g = tk::Gaze::new(name, frame, *point, Gains::Fixed { kp: *kp, kv: *kv });
                g.image_target = *image_target;
                Box::new(g)
            }
            Spec::JointPositionLimits { preview, margin, damping_ratio } => {
                let mut t = tk::JointPositionLimits::new(name);
                t.preview = *preview;
                t.margin = *margin;
                t.damping_ratio = *damping_ratio;
                Box::new(t)
            }
            Spec::JointVelocityLimits { horizon, scale } => {
                let mut t = tk::JointVelocityLimits::new(name);
                t.horizon = *horizon;
                t.scale = *scale;
                Box::new(t)
            }
            Spec::TorqueLimits { scale } => {
                let mut t = tk::TorqueLimits::new(name);
                t.scale = *scale;
                Box::new(t)
            }
            Spec::Interpolation { frame, target, target_vel, t_final, threshold } => {
                let mut t = tk::Interpolation::new(name, frame, *target, *t_final);
                t.target_vel = *target_vel;
                t.threshold = *threshold;
                Box::new(t)
            }
            Spec::CapturePoint { halfplanes, preview, gravity } => {
                let mut t = tk::CapturePoint::polygon(name, halfplanes.clone());
                t.preview = *preview;
                t.gravity = *gravity;
                Box::new(t)
            }
            Spec::ForceRegularization { contacts } => {
                let mut t = tk::ForceRegularization::new(name);
                t.contacts = contacts.clone();
                Box::new(t)
            }
            Spec::ForceRate { max_rate, contacts } => {
                let mut t = tk::ForceRate::new(name, *max_rate);
                t.contacts = contacts.clone();
                Box::new(t)
            }
            Spec::Cop { contact, target } => Box::new(tk::CopTask::new(name, contact, *target)),
            Spec::NormalForce { contact, target } => Box::new(tk::NormalForceShare::new(name, contact, *target)),
            Spec::TorqueRegularization { reference } => {
                let mut t = tk::TorqueRegularization::new(name);
                t.reference = reference.clone();
                Box::new(t)
            }
        }
    }

    /// The same task with a new target (`set_target`).
    fn with_target(&self, name: &str, target: &Bound<'_, PyAny>) -> PyResult<Spec> {
        let mut s = self.clone();
        match &mut s {
            Spec::Se3 { target: t, .. } => *t = se3(target, "SE3 target")?,
            Spec::Com { target: t, .. } => *t = vec3(target, "CoM target")?,
            Spec::Posture { target: t, .. } => *t = vector(target, "posture target", None, true)?,
            Spec::Gaze { point, .. } => *point = vec3(target, "gaze point")?,
            Spec::Interpolation { target: t, .. } => *t = vec3(target, "interpolation target")?,
            Spec::Cop { target: t, .. } => *t = vec3(target, "CoP target")?,
            Spec::NormalForce { target: t, .. } => {
                let x: f64 = target.extract().map_err(|_| err("normal-force target: expected a float"))?;
                if !x.is_finite() {
                    return Err(err("non-finite value in normal-force target"));
                }
                *t = x;
            }
            Spec::TorqueRegularization { reference } => *reference = vector(target, "torque reference", None, true)?,
            other => return Err(err(format!("task '{name}' ({}) has no target to set", other.kind()))),
        }
        Ok(s)
    }
}

// ------------------------------------------------------------------------------ task classes

/// Base class of the task handles (`osid.tasks.*`). A handle describes a task; pushing it on a
/// `Controller` moves the task into the controller, after which the handle cannot be pushed
/// again (create a new one).
#[pyclass(name = "Task", module = "osid.tasks", subclass)]
pub struct PyTask {
    name: String,
    spec: Spec,
    pushed: bool,
}

#[pymethods]
impl PyTask {
    /// The task's name (unique within a controller).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// The task class name ("SE3", "Com", "Posture", …).
    #[getter]
    fn kind(&self) -> &'static str {
        self.spec.kind()
    }
    /// Whether the handle was already pushed on a controller (it then cannot be pushed again).
    #[getter]
    fn pushed(&self) -> bool {
        self.pushed
    }
    fn __repr__(&self) -> String {
        format!("osid.tasks.{}({:?}{})", self.spec.kind(), self.name, if self.pushed { ", pushed" } else { "" })
    }
}

fn base(name: &str, spec: Spec) -> PyTask {
    PyTask { name: name.into(), spec, pushed: false }
}

/// SE(3) placement task on a frame: `target` is a 4×4 homogeneous matrix (world), `kp`/`kv` the
/// PD gains (`kv` defaults to `2√kp`), `mask` 6 bools selecting `[x, y, z, rx, ry, rz]`, and
/// `local=True` expresses the rows and the mask in the frame's own axes. The error is
/// `[p − p*, log(R R*ᵀ)]` in world axes (in the frame's axes with `local=True`).
#[pyclass(name = "SE3", extends = PyTask, module = "osid.tasks")]
pub struct PySe3;

#[pymethods]
impl PySe3 {
    #[new]
    #[pyo3(signature = (name, frame, target, kp, kv = None, mask = None, local = false))]
    fn new(name: &str, frame: &str, target: &Bound<'_, PyAny>, kp: f64, kv: Option<f64>, mask: Option<Vec<bool>>, local: bool) -> PyResult<PyClassInitializer<Self>> {
        let target = se3(target, "SE3 target")?;
        let (kp, kv) = gains(name, kp, kv)?;
        let mask = self::mask::<6>(mask, "SE3 mask")?;
        Ok(PyClassInitializer::from(base(name, Spec::Se3 { frame: frame.into(), target, kp, kv, mask, local })).add_subclass(PySe3))
    }
}

/// Centre-of-mass task: `target` (3,) world position, `mask` 3 bools selecting x, y, z. The
/// error is `c − c*`.
#[pyclass(name = "Com", extends = PyTask, module = "osid.tasks")]
pub struct PyCom;

#[pymethods]
impl PyCom {
    #[new]
    #[pyo3(signature = (name, target, kp, kv = None, mask = None))]
    fn new(name: &str, target: &Bound<'_, PyAny>, kp: f64, kv: Option<f64>, mask: Option<Vec<bool>>) -> PyResult<PyClassInitializer<Self>> {
        let target = vec3(target, "CoM target")?;
        let (kp, kv) = gains(name, kp, kv)?;
        let mask = self::mask::<3>(mask, "CoM mask")?;
        Ok(PyClassInitializer::from(base(name, Spec::Com { target, kp, kv, mask })).add_subclass(PyCom))
    }
}

/// Posture task on `joints` (names; `None` = every actuated joint, in model order) toward the
/// joint angles `target` (one per joint). `kp` and `kv` are scalars or one value per joint
/// (`kv` defaults to `2√kp`). `target` and `kp` are required. Lengths are checked against the
/// model when the task is pushed. The error is `q_j − q*_j`.
#[pyclass(name = "Posture", extends = PyTask, module = "osid.tasks")]
pub struct PyPosture;

#[pymethods]
impl PyPosture {
    #[new]
    #[pyo3(signature = (name, joints = None, target = None, kp = None, kv = None))]
    fn new(name: &str, joints: Option<Vec<String>>, target: Option<&Bound<'_, PyAny>>, kp: Option<&Bound<'_, PyAny>>, kv: Option<&Bound<'_, PyAny>>) -> PyResult<PyClassInitializer<Self>> {
        let target = target.ok_or_else(|| pyo3::exceptions::PyTypeError::new_err("Posture() missing required argument 'target'"))?;
        let kp = kp.ok_or_else(|| pyo3::exceptions::PyTypeError::new_err("Posture() missing required argument 'kp'"))?;
        let target = vector(target, "posture target", None, true)?;
        let kp = PerJoint::from_py(kp, "posture kp")?;
        kp.check(name, "kp")?;
        let kv = kv.map(|k| PerJoint::from_py(k, "posture kv")).transpose()?;
        if let Some(k) = &kv {
            k.check(name, "kv")?;
        }
        if let Some(j) = &joints
            && j.len() != target.len()
        {
            return Err(err(format!("task '{name}': target has length {}, expected {} (one per joint)", target.len(), j.len())));
        }
        Ok(PyClassInitializer::from(base(name, Spec::Posture { joints, target, kp, kv })).add_subclass(PyPosture))
    }
}

/// Gaze task: bring the world point `point` to the image position `image_target` (normalized
/// coordinates, default the optical centre) of the pinhole camera `camera_frame` (z optical
/// axis, x right, y down). The error is the image-plane offset (2,).
#[pyclass(name = "Gaze", extends = PyTask, module = "osid.tasks")]
pub struct PyGaze;

#[pymethods]
impl PyGaze {
    #[new]
    #[pyo3(signature = (name, camera_frame, point, kp, kv = None, image_target = None))]
    fn new(name: &str, camera_frame: &str, point: &Bound<'_, PyAny>, kp: f64, kv: Option<f64>, image_target: Option<&Bound<'_, PyAny>>) -> PyResult<PyClassInitializer<Self>> {
        let point = vec3(point, "gaze point")?;
        let image_target = image_target.map(|x| vec2(x, "gaze image_target")).transpose()?.unwrap_or_else(Vector2::zeros);
        let (kp, kv) = gains(name, kp, kv)?;
        Ok(PyClassInitializer::from(base(name, Spec::Gaze { frame: camera_frame.into(), point, image_target, kp, kv })).add_subclass(PyGaze))
    }
}

/// Joint position limits (inequality) from the URDF limits, with preview horizon `preview`
/// seconds (`None` = 10 control periods), braking towards the limits shrunk by `margin` on each
/// side (the one-period bound stays at the URDF limits: the margin absorbs tracking errors).
/// `damping_ratio` ζ of the braking bound: 1 (default) is critically damped; 1/√2 is the
/// thesis' (3.58), which overshoots onto the stiff one-period bound.
#[pyclass(name = "JointPositionLimits", extends = PyTask, module = "osid.tasks")]
pub struct PyJointPositionLimits;

#[pymethods]
impl PyJointPositionLimits {
    #[new]
    #[pyo3(signature = (name, preview = None, margin = 0.0, damping_ratio = 1.0))]
    fn new(name: &str, preview: Option<f64>, margin: f64, damping_ratio: f64) -> PyResult<PyClassInitializer<Self>> {
        let preview = positive_opt(name, "preview", preview)?;
        if !(margin >= 0.0 && margin.is_finite()) {
            return Err(err(format!("task '{name}': margin must be finite and >= 0")));
        }
        if !(damping_ratio > 0.0 && damping_ratio.is_finite()) {
            return Err(err(format!("task '{name}': damping_ratio must be finite and > 0")));
        }
        Ok(PyClassInitializer::from(base(name, Spec::JointPositionLimits { preview, margin, damping_ratio })).add_subclass(PyJointPositionLimits))
    }
}

/// Joint velocity limits (inequality) from the URDF limits times `scale`, reached over
/// `horizon` seconds (`None` = 5 control periods).
#[pyclass(name = "JointVelocityLimits", extends = PyTask, module = "osid.tasks")]
pub struct PyJointVelocityLimits;

#[pymethods]
impl PyJointVelocityLimits {
    #[new]
    #[pyo3(signature = (name, horizon = None, scale = 1.0))]
    fn new(name: &str, horizon: Option<f64>, scale: f64) -> PyResult<PyClassInitializer<Self>> {
        let horizon = positive_opt(name, "horizon", horizon)?;
        if !(scale > 0.0 && scale.is_finite()) {
            return Err(err(format!("task '{name}': scale must be > 0")));
        }
        Ok(PyClassInitializer::from(base(name, Spec::JointVelocityLimits { horizon, scale })).add_subclass(PyJointVelocityLimits))
    }
}

/// Torque limits (inequality) `|τ| ≤ scale · effort_limit` from the URDF (joints with no
/// effort limit are unbounded).
#[pyclass(name = "TorqueLimits", extends = PyTask, module = "osid.tasks")]
pub struct PyTorqueLimits;

#[pymethods]
impl PyTorqueLimits {
    #[new]
    #[pyo3(signature = (name, scale = 1.0))]
    fn new(name: &str, scale: f64) -> PyResult<PyClassInitializer<Self>> {
        if !(scale > 0.0 && scale.is_finite()) {
            return Err(err(format!("task '{name}': scale must be > 0")));
        }
        Ok(PyClassInitializer::from(base(name, Spec::TorqueLimits { scale })).add_subclass(PyTorqueLimits))
    }
}

/// Interpolation task: bring the origin of `frame` to the world position `target` (3,) with
/// velocity `target_vel` (default 0) at time `t_final` (receding-horizon linear-acceleration
/// profile; within `threshold` seconds of `t_final` the last acceleration is kept). The error
/// is `p − target`.
#[pyclass(name = "Interpolation", extends = PyTask, module = "osid.tasks")]
pub struct PyInterpolation;

#[pymethods]
impl PyInterpolation {
    #[new]
    #[pyo3(signature = (name, frame, target, t_final, target_vel = None, threshold = 0.02))]
    fn new(name: &str, frame: &str, target: &Bound<'_, PyAny>, t_final: f64, target_vel: Option<&Bound<'_, PyAny>>, threshold: f64) -> PyResult<PyClassInitializer<Self>> {
        let target = vec3(target, "interpolation target")?;
        let target_vel = target_vel.map(|x| vec3(x, "interpolation target_vel")).transpose()?.unwrap_or_else(Vector3::zeros);
        if !t_final.is_finite() {
            return Err(err(format!("task '{name}': t_final must be finite")));
        }
        if !(threshold > 0.0 && threshold.is_finite()) {
            return Err(err(format!("task '{name}': threshold must be > 0")));
        }
        Ok(PyClassInitializer::from(base(name, Spec::Interpolation { frame: frame.into(), target, target_vel, t_final, threshold })).add_subclass(PyInterpolation))
    }
}

/// Capture-point task (inequality): keep the LIP capture point `ξ = c + ċ/ω` in the box
/// `[lo, hi]` (2-vectors, world x-y), one preview step ahead (`preview` seconds, `None` = the
/// control period). `CapturePoint.polygon(name, vertices)` takes a convex polygon instead.
/// Its reported "error" is the current capture point `ξ` (2,).
#[pyclass(name = "CapturePoint", extends = PyTask, module = "osid.tasks")]
pub struct PyCapturePoint;

fn capture_spec(name: &str, halfplanes: Vec<(Vector2<f64>, f64)>, preview: Option<f64>, gravity: f64) -> PyResult<Spec> {
    let preview = positive_opt(name, "preview", preview)?;
    if !(gravity > 0.0 && gravity.is_finite()) {
        return Err(err(format!("task '{name}': gravity must be > 0")));
    }
    Ok(Spec::CapturePoint { halfplanes, preview, gravity })
}

#[pymethods]
impl PyCapturePoint {
    #[new]
    #[pyo3(signature = (name, lo, hi, preview = None, gravity = 9.81))]
    fn new(name: &str, lo: &Bound<'_, PyAny>, hi: &Bound<'_, PyAny>, preview: Option<f64>, gravity: f64) -> PyResult<PyClassInitializer<Self>> {
        let (lo, hi) = (vec2(lo, "capture-point lo")?, vec2(hi, "capture-point hi")?);
        if lo.x > hi.x || lo.y > hi.y {
            return Err(err(format!("task '{name}': capture-point box needs lo <= hi")));
        }
        let hp = vec![(Vector2::new(1.0, 0.0), hi.x), (Vector2::new(-1.0, 0.0), -lo.x), (Vector2::new(0.0, 1.0), hi.y), (Vector2::new(0.0, -1.0), -lo.y)];
        Ok(PyClassInitializer::from(base(name, capture_spec(name, hp, preview, gravity)?)).add_subclass(PyCapturePoint))
    }

    /// A capture-point task whose support region is the convex polygon with counter-clockwise
    /// `vertices` (n, 2), n ≥ 3, world x-y.
    #[staticmethod]
    #[pyo3(signature = (name, vertices, preview = None, gravity = 9.81))]
    fn polygon(py: Python<'_>, name: &str, vertices: &Bound<'_, PyAny>, preview: Option<f64>, gravity: f64) -> PyResult<Py<PyCapturePoint>> {
        let v: Vec<Vector2<f64>> = rows(vertices, "capture-point vertices", 2)?.iter().map(|r| Vector2::new(r[0], r[1])).collect();
        let n = v.len();
        if n < 3 {
            return Err(err(format!("task '{name}': a capture-point polygon needs at least 3 vertices, got {n}")));
        }
        let area2: f64 = (0..n).map(|i| v[i].perp(&v[(i + 1) % n])).sum();
        let scale = v.iter().map(|p| (p - v[0]).norm()).fold(0.0, f64::max);
        if area2.partial_cmp(&(1e-12 * scale * scale)) != Some(std::cmp::Ordering::Greater) || (0..n).any(|i| (v[(i + 1) % n] - v[i]).norm() <= 1e-12 * scale) {
            return Err(err(format!("task '{name}': capture-point polygon vertices must be counter-clockwise, with distinct consecutive vertices")));
        }
        let hp = (0..n)
            .map(|i| {
                let (p, q) = (v[i], v[(i + 1) % n]);
                let e = q - p;
                let a = Vector2::new(e.y, -e.x).normalize();
                (a, a.dot(&p))
            })
            .collect();
        Py::new(py, PyClassInitializer::from(base(name, capture_spec(name, hp, preview, gravity)?)).add_subclass(PyCapturePoint))
    }
}

/// Contact-force regularization `f = 0` in least squares (minimum-norm force distribution),
/// on the named `contacts` (`None` = all active contacts; unknown names are ignored).
#[pyclass(name = "ForceRegularization", extends = PyTask, module = "osid.tasks")]
pub struct PyForceRegularization;

#[pymethods]
impl PyForceRegularization {
    #[new]
    #[pyo3(signature = (name, contacts = None))]
    fn new(name: &str, contacts: Option<Vec<String>>) -> PyResult<PyClassInitializer<Self>> {
        Ok(PyClassInitializer::from(base(name, Spec::ForceRegularization { contacts: contacts.unwrap_or_default() })).add_subclass(PyForceRegularization))
    }
}

/// Contact-force rate bound (force continuity): each contact's resultant force stays within
/// `max_rate · dt` (N/s · s) of the controller's previous tick, per axis of the contact frame
/// (normal and tangents); a contact new in the set starts from 0. On the named `contacts`
/// (`None` = all). `max_rate` must be finite and > 0 (`ValueError`).
#[pyclass(name = "ForceRate", extends = PyTask, module = "osid.tasks")]
pub struct PyForceRate;

#[pymethods]
impl PyForceRate {
    #[new]
    #[pyo3(signature = (name, max_rate, contacts = None))]
    fn new(name: &str, max_rate: f64, contacts: Option<Vec<String>>) -> PyResult<PyClassInitializer<Self>> {
        if !(max_rate.is_finite() && max_rate > 0.0) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!("ForceRate: max_rate must be finite and > 0 (got {max_rate})")));
        }
        Ok(PyClassInitializer::from(base(name, Spec::ForceRate { max_rate, contacts: contacts.unwrap_or_default() })).add_subclass(PyForceRate))
    }
}

/// Centre-of-pressure task: the CoP of the planar contact `contact` at the world point `target`
/// (3,), projected on the contact plane. Solving raises if the contact is not active.
#[pyclass(name = "Cop", extends = PyTask, module = "osid.tasks")]
pub struct PyCop;

#[pymethods]
impl PyCop {
    #[new]
    fn new(name: &str, contact: &str, target: &Bound<'_, PyAny>) -> PyResult<PyClassInitializer<Self>> {
        let target = vec3(target, "CoP target")?;
        Ok(PyClassInitializer::from(base(name, Spec::Cop { contact: contact.into(), target })).add_subclass(PyCop))
    }
}

/// Normal-force task: the total normal force of `contact` equal to `target` (N). Solving raises
/// if the contact is not active.
#[pyclass(name = "NormalForce", extends = PyTask, module = "osid.tasks")]
pub struct PyNormalForce;

#[pymethods]
impl PyNormalForce {
    #[new]
    fn new(name: &str, contact: &str, target: f64) -> PyResult<PyClassInitializer<Self>> {
        if !target.is_finite() {
            return Err(err(format!("task '{name}': non-finite normal-force target")));
        }
        Ok(PyClassInitializer::from(base(name, Spec::NormalForce { contact: contact.into(), target })).add_subclass(PyNormalForce))
    }
}

/// Torque regularization `τ = reference` in least squares (`None` = zero; else one value per
/// actuated joint, checked when pushed).
#[pyclass(name = "TorqueRegularization", extends = PyTask, module = "osid.tasks")]
pub struct PyTorqueRegularization;

#[pymethods]
impl PyTorqueRegularization {
    #[new]
    #[pyo3(signature = (name, reference = None))]
    fn new(name: &str, reference: Option<&Bound<'_, PyAny>>) -> PyResult<PyClassInitializer<Self>> {
        let reference = reference.map(|r| vector(r, "torque reference", None, true)).transpose()?.unwrap_or_default();
        Ok(PyClassInitializer::from(base(name, Spec::TorqueRegularization { reference })).add_subclass(PyTorqueRegularization))
    }
}

// ------------------------------------------------------------------------------ contacts

/// Base class of the contact descriptions (`PlanarContact`, `PointContact`); immutable.
/// Forces are the environment's reaction on the robot, world axes.
#[pyclass(name = "Contact", module = "osid", subclass, frozen)]
pub struct PyContact {
    inner: Contact,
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

// ------------------------------------------------------------------------------ result

/// Result of `Controller.solve` (a snapshot; arrays are float64 copies).
#[pyclass(name = "ControlResult", module = "osid", frozen)]
pub struct PyControlResult {
    out: ControlOutput,
}

fn points_array<'py>(py: Python<'py>, p: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((p.len(), 3), |(i, j)| p[i][j]).into_pyarray(py)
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
        let d = PyDict::new(py);
        for c in &self.out.contacts {
            d.set_item(&c.name, points_array(py, &c.forces))?;
        }
        Ok(d)
    }
    /// Contact name → (npoints, 3) world positions of its points.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for c in &self.out.contacts {
            d.set_item(&c.name, points_array(py, &c.points))?;
        }
        Ok(d)
    }
    /// Contact name → (npoints,) normal force components.
    #[getter]
    fn normal_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for c in &self.out.contacts {
            d.set_item(&c.name, PyArray1::from_slice(py, &c.normal_forces))?;
        }
        Ok(d)
    }
    /// Contact name → (6,) resultant wrench (force, moment about the contact frame origin),
    /// world axes.
    #[getter]
    fn wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for c in &self.out.contacts {
            let w = [c.force.x, c.force.y, c.force.z, c.moment.x, c.moment.y, c.moment.z];
            d.set_item(&c.name, PyArray1::from_slice(py, &w))?;
        }
        Ok(d)
    }
    /// Contact name → current ramp cap on each point's normal force (`None`: no cap).
    #[getter]
    fn caps(&self) -> HashMap<String, Option<f64>> {
        self.out.contacts.iter().map(|c| (c.name.clone(), c.cap)).collect()
    }
    /// Task name → slack of its rows (`clip(A x, lo, hi) − A x`).
    #[getter]
    fn slacks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for t in &self.out.tasks {
            d.set_item(&t.name, PyArray1::from_slice(py, &t.slack))?;
        }
        Ok(d)
    }
    /// Task name → norm of its slack.
    #[getter]
    fn slack_norms(&self) -> HashMap<String, f64> {
        self.out.tasks.iter().map(|t| (t.name.clone(), t.slack_norm)).collect()
    }
    /// Task name → task error after the solve (empty for limits and force tasks).
    #[getter]
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for t in &self.out.tasks {
            d.set_item(&t.name, PyArray1::from_slice(py, &t.error))?;
        }
        Ok(d)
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
/// "full" ((q̈, τ, f)) or "reduced_explicit" ((u, f)). `dt`: control period (s), used by the
/// limit previews and the contact ramps. Level 0 of the hierarchy holds the dynamics and the
/// contact conditions; tasks are stacked by `level` (lower = higher priority; any number of
/// tasks per level). Sign convention: `M q̈ + b = Sᵀτ + Σ J_kᵀ f_k`, normal forces ≥ 0.
#[pyclass(name = "Controller", module = "osid")]
pub struct PyController {
    ctrl: Mutex<Controller>,
    specs: HashMap<String, Spec>,
}

impl PyController {
    fn c(&mut self) -> &mut Controller {
        self.ctrl.get_mut().unwrap_or_else(|e| e.into_inner())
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

fn formulation_str(f: Formulation) -> &'static str {
    match f {
        Formulation::Full => "full",
        Formulation::Reduced => "reduced",
        Formulation::ReducedExplicitForce => "reduced_explicit",
    }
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
        opts.hqp.damping_anchor = match damping_anchor {
            "start" => osid_tasks::DampingAnchor::Start,
            "reference" => osid_tasks::DampingAnchor::Reference,
            a => return Err(err(format!("damping_anchor must be 'start' or 'reference', got '{a}'"))),
        };
        Ok(PyController { ctrl: Mutex::new(Controller::new(model.inner.clone(), opts)), specs: HashMap::new() })
    }

    /// The model (shared, not copied).
    #[getter]
    fn model(&mut self) -> PyModel {
        PyModel { inner: self.c().model().clone() }
    }
    /// "full", "reduced" or "reduced_explicit".
    #[getter]
    fn formulation(&mut self) -> &'static str {
        formulation_str(self.c().options.formulation)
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

    /// Pushes a task handle at `level` (lower = higher priority). The task is checked against
    /// the model (frames, joints, dimensions) and moved into the controller; the handle cannot
    /// be pushed again. Raises OsidError on a bad task or a duplicate name.
    #[pyo3(signature = (task, level = 0))]
    fn push(&mut self, task: &Bound<'_, PyTask>, level: i32) -> PyResult<()> {
        let mut h = task.borrow_mut();
        if h.pushed {
            return Err(err(format!("task '{}' was already pushed (create a new task object)", h.name)));
        }
        let model = self.c().model().clone();
        let b = h.spec.build(&h.name, &model);
        self.c().push_task(b, level).map_err(err)?;
        self.specs.insert(h.name.clone(), h.spec.clone());
        h.pushed = true;
        Ok(())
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
    /// Sets a task's target: SE3 → 4×4 homogeneous matrix, Com / Interpolation / Cop → 3-vector,
    /// Posture → one angle per joint, Gaze → world point (3,), NormalForce → float,
    /// TorqueRegularization → reference torques. The task is rebuilt with the new target at the
    /// same level (its internal state, e.g. an interpolation's held acceleration, restarts).
    /// Raises OsidError on an unknown task, a task without a target or a bad target (then the
    /// old task is kept).
    fn set_target(&mut self, name: &str, target: &Bound<'_, PyAny>) -> PyResult<()> {
        let spec = self.specs.get(name).ok_or_else(|| err(format!("unknown task '{name}'")))?;
        let new_spec = spec.with_target(name, target)?;
        let level = self.level(name)?;
        let model = self.c().model().clone();
        let ctrl = self.c();
        let old = ctrl.remove_task(name).map_err(err)?;
        if let Err(e) = ctrl.push_task(new_spec.build(name, &model), level) {
            ctrl.push_task(old, level).expect("re-pushing a task that was accepted before");
            return Err(err(e));
        }
        self.specs.insert(name.to_string(), new_spec);
        Ok(())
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

/// Registers `Controller`, the contacts and `ControlResult` on the extension module, and the
/// task classes in its `tasks` submodule.
pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    parent.add_class::<PyController>()?;
    parent.add_class::<PyContact>()?;
    parent.add_class::<PyPlanarContact>()?;
    parent.add_class::<PyPointContact>()?;
    parent.add_class::<PyControlResult>()?;
    let m = PyModule::new(parent.py(), "tasks")?;
    m.add_class::<PyTask>()?;
    m.add_class::<PySe3>()?;
    m.add_class::<PyCom>()?;
    m.add_class::<PyPosture>()?;
    m.add_class::<PyGaze>()?;
    m.add_class::<PyJointPositionLimits>()?;
    m.add_class::<PyJointVelocityLimits>()?;
    m.add_class::<PyTorqueLimits>()?;
    m.add_class::<PyInterpolation>()?;
    m.add_class::<PyCapturePoint>()?;
    m.add_class::<PyForceRegularization>()?;
    m.add_class::<PyForceRate>()?;
    m.add_class::<PyCop>()?;
    m.add_class::<PyNormalForce>()?;
    m.add_class::<PyTorqueRegularization>()?;
    parent.add_submodule(&m)?;
    Ok(())
}
