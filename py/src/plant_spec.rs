//! What another simulator needs to build a scenario's plant (`Session.plant_spec()`): the robot
//! file and its options, the scene's objects as osid-sim parsed them (random boxes and random
//! heightfields already drawn from their seeds), the stepping (dt, substeps) and the plant's model
//! errors (`mass_scale`, `inertia_scale` of `[sim]`). The MuJoCo
//! plant (`osid.mujoco`) converts these dicts into an `MjSpec`.
use crate::convert::err;
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use osid_scenario::{Scenario, build};
use osid_sim::{EnvObject, EnvShape, Scene};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// The plant description of a scenario (see the module doc).
pub fn plant_spec<'py>(py: Python<'py>, sc: &Scenario) -> PyResult<Bound<'py, PyDict>> {
    let r = &sc.spec.robot;
    let d = PyDict::new(py);
    // The URDF as the session loads it (an example-robot-data name resolved), and the package
    // directories it used (the default one when the scenario names none).
    let (urdf, default_package) = build::urdf_path(sc).map_err(|e| err(e.to_string()))?;
    d.set_item("urdf", urdf)?;
    let mut dirs: Vec<_> = r.package_dirs.iter().map(|p| sc.resolve(p)).collect();
    if dirs.is_empty() {
        dirs.extend(default_package);
    }
    d.set_item("package_dirs", dirs)?;
    d.set_item("free_flyer", r.free_flyer)?;
    d.set_item("armature", r.armature)?;
    d.set_item("dt", *sc.spec.dt.get_ref())?;
    d.set_item("substeps", sc.spec.sim.substeps.max(1))?;
    d.set_item("duration", *sc.spec.duration.get_ref())?;
    let (mass_scale, inertia_scale) = osid_scenario::plant::model_errors(sc);
    d.set_item("mass_scale", mass_scale)?;
    d.set_item("inertia_scale", inertia_scale)?;
    let scene = build::load_scene(sc).map_err(|e| err(e.to_string()))?;
    d.set_item("scene", scene_dict(py, &scene)?)?;
    Ok(d)
}

/// `{"name", "objects": [...]}`, each object `{"name", "type", "friction", "position" (3),
/// "rotation" (3×3, object → world)}` plus its shape's fields.
fn scene_dict<'py>(py: Python<'py>, scene: &Scene) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &scene.name)?;
    let objects = PyList::empty(py);
    for o in &scene.objects {
        objects.append(object_dict(py, o)?)?;
    }
    d.set_item("objects", objects)?;
    Ok(d)
}

fn object_dict<'py>(py: Python<'py>, o: &EnvObject) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &o.name)?;
    d.set_item("friction", o.friction)?;
    d.set_item("position", o.pose.translation.as_slice().to_vec().into_pyarray(py))?;
    let r = o.pose.rotation;
    d.set_item("rotation", rows(py, 3, 3, |i, j| r[(i, j)]))?;
    let points = |py: Python<'py>, p: &[nalgebra::Vector3<f64>]| rows(py, p.len(), 3, |i, j| p[i][j]);
    match &o.shape {
        EnvShape::Plane { normal, offset } => {
            d.set_item("type", "plane")?;
            d.set_item("normal", normal.as_slice().to_vec().into_pyarray(py))?;
            d.set_item("offset", *offset)?;
        }
        EnvShape::Box { size } => {
            d.set_item("type", "box")?;
            d.set_item("size", size.as_slice().to_vec().into_pyarray(py))?;
        }
        EnvShape::Sphere { radius } => {
            d.set_item("type", "sphere")?;
            d.set_item("radius", *radius)?;
        }
        EnvShape::Heightfield { heights, size } => {
            d.set_item("type", "heightfield")?;
            let (ny, nx) = (heights.len(), heights.first().map_or(0, |h| h.len()));
            d.set_item("heights", rows(py, ny, nx, |i, j| heights[i][j]))?;
            d.set_item("size", vec![size.0, size.1])?;
        }
        EnvShape::TriMesh { vertices, triangles } => {
            d.set_item("type", "trimesh")?;
            d.set_item("vertices", points(py, vertices))?;
            let t: Vec<Vec<u32>> = triangles.iter().map(|t| t.to_vec()).collect();
            d.set_item("triangles", t)?;
        }
        EnvShape::Convex { points: p } => {
            d.set_item("type", "convex")?;
            d.set_item("vertices", points(py, p))?;
        }
    }
    Ok(d)
}

/// An `n × m` numpy array with entries `f(i, j)`.
fn rows<'py>(py: Python<'py>, n: usize, m: usize, f: impl Fn(usize, usize) -> f64) -> Bound<'py, numpy::PyArray2<f64>> {
    Array2::from_shape_fn((n, m), |(i, j)| f(i, j)).into_pyarray(py)
}

