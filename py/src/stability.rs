//! Python bindings of osid-stability (thesis §4.6), re-exported by `osid.stability`: support
//! polygons and the static margin (4.22), the most stable point by the LP and by the gradient
//! method (4.23)–(4.24), the M-stop bounds (4.14)–(4.21), the Grübler mobility (4.10) and the
//! torso feasibility descent (4.11)–(4.13). Errors raise `osid.OsidError`.
use crate::convert::err;
use crate::rbd::PyModel;
use nalgebra::{Vector2, Vector3, Vector4};
use osid_stability::posture_change::{DescentOptions, LimbPosture};
use osid_stability::{self as st, ContactJoint, GradientOptions, SupportPolygon, mstop};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn polygon(points: Vec<[f64; 2]>) -> PyResult<SupportPolygon> {
    SupportPolygon::hull(&points).map_err(err)
}

fn v2(p: [f64; 2]) -> Vector2<f64> {
    Vector2::new(p[0], p[1])
}

fn v3s(ps: Vec<[f64; 3]>) -> Vec<Vector3<f64>> {
    ps.into_iter().map(Vector3::from).collect()
}

fn balance<'py>(py: Python<'py>, b: st::BalancePoint) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("point", [b.point.x, b.point.y])?;
    d.set_item("margin", b.margin)?;
    d.set_item("iterations", b.iterations)?;
    Ok(d)
}

/// The support polygon's vertices (convex hull of the points, counter-clockwise).
#[pyfunction]
fn _support_polygon(points: Vec<[f64; 2]>) -> PyResult<Vec<[f64; 2]>> {
    Ok(polygon(points)?.vertices().iter().map(|v| [v.x, v.y]).collect())
}

/// The static margin `C(p)` (4.22) of `p` in the hull of `points`.
#[pyfunction]
fn _margin(points: Vec<[f64; 2]>, p: [f64; 2]) -> PyResult<f64> {
    if !p.iter().all(|x| x.is_finite()) {
        return Err(err("non-finite point"));
    }
    Ok(polygon(points)?.margin(v2(p)))
}

#[pyfunction]
fn _chebyshev_centre<'py>(py: Python<'py>, points: Vec<[f64; 2]>) -> PyResult<Bound<'py, PyDict>> {
    balance(py, st::chebyshev_centre(&polygon(points)?).map_err(err)?)
}

#[pyfunction]
#[pyo3(signature = (points, alpha=None, eta=None, tol=None, patience=None, max_iterations=None))]
fn _gradient_balance_point<'py>(
    py: Python<'py>,
    points: Vec<[f64; 2]>,
    alpha: Option<f64>,
    eta: Option<f64>,
    tol: Option<f64>,
    patience: Option<usize>,
    max_iterations: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = GradientOptions::default();
    let o = GradientOptions {
        alpha: alpha.unwrap_or(d.alpha),
        eta: eta.unwrap_or(d.eta),
        tol: tol.unwrap_or(d.tol),
        patience: patience.unwrap_or(d.patience),
        max_iterations: max_iterations.unwrap_or(d.max_iterations),
    };
    balance(py, st::gradient_balance_point(&polygon(points)?, &o).map_err(err)?)
}

#[pyfunction]
fn _critical_speed(x0: f64, z0: f64) -> PyResult<f64> {
    mstop::critical_speed(x0, z0).map_err(err)
}

#[pyfunction]
fn _critical_speed_momentum(x0: f64, z0: f64, mass: f64, inertia_about_edge: f64) -> PyResult<f64> {
    mstop::critical_speed_momentum(x0, z0, mass, inertia_about_edge).map_err(err)
}

#[pyfunction]
fn _tip_angle(v: f64, x0: f64, z0: f64) -> PyResult<Option<f64>> {
    mstop::tip_angle(v, x0, z0).map_err(err)
}

#[pyfunction]
fn _rear_lift(v: f64, x0: f64, z0: f64, x_tr: f64) -> PyResult<Option<f64>> {
    mstop::rear_lift(v, x0, z0, x_tr).map_err(err)
}

#[pyfunction]
fn _acceleration_limit(x0: f64, z0: f64) -> PyResult<f64> {
    mstop::acceleration_limit(x0, z0).map_err(err)
}

#[pyfunction]
fn _speed_limit(points: Vec<[f64; 2]>, com: [f64; 2], z0: f64, direction: [f64; 2]) -> PyResult<f64> {
    mstop::speed_limit(&polygon(points)?, v2(com), z0, v2(direction)).map_err(err)
}

#[pyfunction]
fn _turn_rate_limit(points: Vec<[f64; 2]>, com: [f64; 2], z0: f64, centre: [f64; 2]) -> PyResult<f64> {
    mstop::turn_rate_limit(&polygon(points)?, v2(com), z0, v2(centre)).map_err(err)
}

#[pyfunction]
#[pyo3(signature = (links, freedoms, lam=6))]
fn _grubler(links: usize, freedoms: Vec<usize>, lam: i64) -> i64 {
    st::grubler(lam, links, &freedoms)
}

#[pyfunction]
#[pyo3(signature = (model, q, welds=Vec::new(), points=Vec::new()))]
fn _posture_mobility<'py>(py: Python<'py>, model: &PyModel, q: Vec<f64>, welds: Vec<String>, points: Vec<String>) -> PyResult<Bound<'py, PyDict>> {
    let contacts: Vec<ContactJoint> = welds.into_iter().map(ContactJoint::Weld).chain(points.into_iter().map(ContactJoint::Point)).collect();
    let m = st::posture_mobility(&model.inner, &q, &contacts).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("grubler", m.grubler)?;
    d.set_item("instantaneous", m.instantaneous)?;
    d.set_item("links", m.links)?;
    d.set_item("joints", m.joints)?;
    d.set_item("constraint_rank", m.constraint_rank)?;
    Ok(d)
}

#[pyfunction]
#[pyo3(signature = (attach, targets, lengths, torso_fixed, free_axis, x0, tol=1e-5, max_iterations=50_000))]
#[allow(clippy::too_many_arguments)]
fn _solve_torso<'py>(
    py: Python<'py>,
    attach: Vec<[f64; 3]>,
    targets: Vec<[f64; 3]>,
    lengths: Vec<f64>,
    torso_fixed: [f64; 3],
    free_axis: [f64; 3],
    x0: [f64; 4],
    tol: f64,
    max_iterations: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let p = LimbPosture { attach: v3s(attach), targets: v3s(targets), lengths, torso_fixed: Vector3::from(torso_fixed), free_axis: Vector3::from(free_axis) };
    let s = p.solve(Vector4::from(x0), &DescentOptions { tol, max_iterations }).map_err(err)?;
    let d = PyDict::new(py);
    d.set_item("x", [s.x[0], s.x[1], s.x[2], s.x[3]])?;
    d.set_item("residual", s.residual)?;
    d.set_item("iterations", s.iterations)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_support_polygon, m)?)?;
    m.add_function(wrap_pyfunction!(_margin, m)?)?;
    m.add_function(wrap_pyfunction!(_chebyshev_centre, m)?)?;
    m.add_function(wrap_pyfunction!(_gradient_balance_point, m)?)?;
    m.add_function(wrap_pyfunction!(_critical_speed, m)?)?;
    m.add_function(wrap_pyfunction!(_critical_speed_momentum, m)?)?;
    m.add_function(wrap_pyfunction!(_tip_angle, m)?)?;
    m.add_function(wrap_pyfunction!(_rear_lift, m)?)?;
    m.add_function(wrap_pyfunction!(_acceleration_limit, m)?)?;
    m.add_function(wrap_pyfunction!(_speed_limit, m)?)?;
    m.add_function(wrap_pyfunction!(_turn_rate_limit, m)?)?;
    m.add_function(wrap_pyfunction!(_grubler, m)?)?;
    m.add_function(wrap_pyfunction!(_posture_mobility, m)?)?;
    m.add_function(wrap_pyfunction!(_solve_torso, m)?)?;
    Ok(())
}
