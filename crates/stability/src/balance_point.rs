//! The most stable static CoM point of a support polygon (§4.6.4): the point `p*` that
//! maximizes the margin `C(p) = min_i d_i(p)` (4.22)–(4.23).
//!
//! * [`chebyshev_centre`]: exact. For a convex polygon `p*` is the centre of the largest
//!   inscribed circle, the linear program `max ρ s.t. n̂_iᵀ (p − v_i) ≥ ρ`. It is solved as a
//!   three-level strict hierarchy on osid-hqp: the edge inequalities, then `ρ` as large as they
//!   allow (`ρ = D` with `D` the polygon's diameter, which no inscribed radius reaches), then `p`
//!   nearest the vertex mean (the centre is not unique when two edges are parallel).
//! * [`gradient_balance_point`]: the thesis's method (4.24), ascent on `C + η Σ log d_i` from the
//!   vertex mean, `p_{k+1} = p_k + α (∇C(p_k) + η Σ n̂_i / d_i(p_k))`, with `∇C` the inward
//!   normal of the nearest edge.
use crate::error::{Result, StabilityError, finite};
use crate::polygon::SupportPolygon;
use nalgebra::Vector2;
use osid_hqp::{ActiveSetSolver, Hierarchy, Options, Status, faer};

/// A balance point: the point, its margin `C(p)` and the iterations it took.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BalancePoint {
    pub point: Vector2<f64>,
    pub margin: f64,
    pub iterations: usize,
}

/// The Chebyshev centre of `polygon` (4.23), exact, by osid-hqp.
pub fn chebyshev_centre(polygon: &SupportPolygon) -> Result<BalancePoint> {
    let h = centre_hierarchy(polygon)?;
    let mut solver = ActiveSetSolver::new(&h, Options::default());
    let sol = solver.solve(&h).map_err(|e| StabilityError::Solver(e.to_string()))?;
    if sol.status != Status::Optimal {
        return Err(StabilityError::Solver(format!("status {:?}", sol.status)));
    }
    let point = Vector2::new(sol.x[0], sol.x[1]);
    Ok(BalancePoint { point, margin: polygon.margin(point), iterations: sol.iterations })
}

/// Levels over `x = (p_x, p_y, ρ)`: edges, `ρ` up to the diameter, `p` at the vertex mean.
fn centre_hierarchy(polygon: &SupportPolygon) -> Result<Hierarchy> {
    let n = polygon.normals().len();
    let mut edges = faer::Mat::<f64>::zeros(n, 3);
    let mut lo = vec![0.0; n];
    for (i, (nrm, v)) in polygon.normals().iter().zip(polygon.vertices()).enumerate() {
        edges[(i, 0)] = nrm.x;
        edges[(i, 1)] = nrm.y;
        edges[(i, 2)] = -1.0;
        lo[i] = nrm.dot(v);
    }
    let mut h = Hierarchy::new(3);
    let solver = |e: osid_hqp::HqpError| StabilityError::Solver(e.to_string());
    h.push_level(edges.as_ref(), &lo, &vec![f64::INFINITY; n], "edges").map_err(solver)?;
    let d = polygon.diameter();
    h.push_level(faer::mat![[0.0, 0.0, 1.0]].as_ref(), &[d], &[d], "largest radius").map_err(solver)?;
    let m = polygon.vertex_mean();
    h.push_level(faer::mat![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]].as_ref(), &[m.x, m.y], &[m.x, m.y], "near the mean").map_err(solver)?;
    Ok(h)
}

/// Step and stopping rule of the gradient method (4.24), lengths relative to the polygon's
/// diameter `D`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradientOptions {
    /// Step `α = alpha · D`.
    pub alpha: f64,
    /// Barrier weight `η = eta · D`.
    pub eta: f64,
    /// Stop when the best margin has not grown by more than `tol · D` for `patience` steps.
    pub tol: f64,
    pub patience: usize,
    pub max_iterations: usize,
}

impl Default for GradientOptions {
    fn default() -> Self {
        GradientOptions { alpha: 1e-3, eta: 1e-4, tol: 1e-9, patience: 200, max_iterations: 20_000 }
    }
}

/// The thesis's gradient method (4.24) from the vertex mean; returns the best iterate.
pub fn gradient_balance_point(polygon: &SupportPolygon, options: &GradientOptions) -> Result<BalancePoint> {
    check_options(options)?;
    let d = polygon.diameter();
    let (alpha, eta) = (options.alpha * d, options.eta * d);
    let mut p = polygon.vertex_mean();
    let mut best = BalancePoint { point: p, margin: polygon.margin(p), iterations: 0 };
    let mut stalled = 0;
    for k in 1..=options.max_iterations {
        p += alpha * ascent_direction(polygon, p, eta);
        let c = polygon.margin(p);
        if c > best.margin + options.tol * d {
            stalled = 0;
        } else {
            stalled += 1;
        }
        if c > best.margin {
            best = BalancePoint { point: p, margin: c, iterations: k };
        }
        if stalled >= options.patience || c < 0.0 {
            break;
        }
    }
    Ok(best)
}

/// `∇C(p) + η Σ n̂_i / d_i(p)`: the nearest edge's inward normal plus the log barrier's gradient.
fn ascent_direction(polygon: &SupportPolygon, p: Vector2<f64>, eta: f64) -> Vector2<f64> {
    let nearest = polygon.normals()[polygon.nearest_edge(p)];
    let barrier: Vector2<f64> = (0..polygon.normals().len()).map(|i| polygon.normals()[i] / polygon.edge_distance(i, p).max(1e-12)).sum();
    nearest + eta * barrier
}

fn check_options(o: &GradientOptions) -> Result<()> {
    finite("gradient options", &[o.alpha, o.eta, o.tol])?;
    if o.alpha <= 0.0 || o.eta < 0.0 || o.tol < 0.0 || o.max_iterations == 0 {
        return Err(StabilityError::Invalid(format!("gradient options {o:?}: alpha > 0, eta ≥ 0, tol ≥ 0, max_iterations ≥ 1")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_of_a_triangle_is_its_incentre() {
        // 3-4-5 right triangle: inradius (a + b − c)/2 = 1, incentre (1, 1)
        let t = SupportPolygon::hull(&[[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]).unwrap();
        let c = chebyshev_centre(&t).unwrap();
        assert!((c.point - Vector2::new(1.0, 1.0)).norm() < 1e-12, "{:?}", c.point);
        assert!((c.margin - 1.0).abs() < 1e-12);
        let g = gradient_balance_point(&t, &GradientOptions::default()).unwrap();
        assert!(g.margin > 0.99 && g.margin <= c.margin + 1e-12, "{g:?}");
    }

    #[test]
    fn a_rectangle_centre_is_the_one_nearest_the_vertex_mean() {
        let r = SupportPolygon::hull(&[[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [0.0, 1.0]]).unwrap();
        let c = chebyshev_centre(&r).unwrap();
        assert!((c.point - Vector2::new(1.5, 0.5)).norm() < 1e-12, "{:?}", c.point);
        assert!((c.margin - 0.5).abs() < 1e-12);
    }

    #[test]
    fn bad_gradient_options_are_errors() {
        let t = SupportPolygon::hull(&[[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]]).unwrap();
        let o = GradientOptions { alpha: 0.0, ..Default::default() };
        assert!(matches!(gradient_balance_point(&t, &o), Err(StabilityError::Invalid(_))));
        let o = GradientOptions { eta: f64::NAN, ..Default::default() };
        assert!(matches!(gradient_balance_point(&t, &o), Err(StabilityError::NonFinite(_))));
    }
}
