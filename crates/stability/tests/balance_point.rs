//! The most stable CoM point (4.22)–(4.24) on random convex support polygons: osid-hqp's
//! Chebyshev centre against a Clarabel LP (radius to 1e-7) and against a brute-force grid search
//! (the margin is 1-Lipschitz, so the best grid point is within `h/√2` of the optimum), and the
//! thesis's gradient method beside it (never better than the exact centre, within 1 %).
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::Vector2;
use osid_stability::{GradientOptions, StabilityError, SupportPolygon, chebyshev_centre, gradient_balance_point};
#[path = "common/random_polygon.rs"]
mod random_polygon;
use random_polygon::RandomPolygons;

/// `max ρ s.t. n̂_iᵀ p − ρ ≥ n̂_iᵀ v_i` with Clarabel: `A x + s = b`, `s ≥ 0`.
fn clarabel_centre(poly: &SupportPolygon) -> (Vector2<f64>, f64) {
    let n = poly.normals().len();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], vec![], vec![]);
    for c in 0..3 {
        for i in 0..n {
            let a = [-poly.normals()[i].x, -poly.normals()[i].y, 1.0][c];
            rowval.push(i);
            nzval.push(a);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(n, 3, colptr, rowval, nzval);
    let b: Vec<f64> = (0..n).map(|i| -poly.normals()[i].dot(&poly.vertices()[i])).collect();
    let p = CscMatrix::new(3, 3, vec![0; 4], vec![], vec![]);
    let settings = DefaultSettingsBuilder::default().verbose(false).tol_gap_abs(1e-10).tol_gap_rel(1e-10).tol_feas(1e-10).build().unwrap();
    let mut s = DefaultSolver::new(&p, &[0.0, 0.0, -1.0], &a, &b, &[SupportedConeT::NonnegativeConeT(n)], settings).unwrap();
    s.solve();
    assert_eq!(s.solution.status, SolverStatus::Solved);
    (Vector2::new(s.solution.x[0], s.solution.x[1]), s.solution.x[2])
}

fn grid_best(poly: &SupportPolygon, h: f64) -> f64 {
    let (lo, hi) = poly.vertices().iter().fold((Vector2::repeat(f64::INFINITY), Vector2::repeat(-f64::INFINITY)), |(lo, hi), v| (lo.inf(v), hi.sup(v)));
    let mut best = f64::NEG_INFINITY;
    let mut x = lo.x;
    while x <= hi.x {
        let mut y = lo.y;
        while y <= hi.y {
            best = best.max(poly.margin(Vector2::new(x, y)));
            y += h;
        }
        x += h;
    }
    best
}

#[test]
fn the_chebyshev_centre_agrees_with_an_lp_and_a_grid_search_and_beats_the_gradient_method() {
    let h = 0.002;
    for (k, poly) in RandomPolygons::new(22).take(25).enumerate() {
        let c = chebyshev_centre(&poly).unwrap();
        let (p_lp, r_lp) = clarabel_centre(&poly);
        assert!((c.margin - r_lp).abs() < 1e-7, "polygon {k}: hqp {} vs Clarabel {r_lp}", c.margin);
        assert!(poly.margin(p_lp) > r_lp - 1e-7);
        let g = grid_best(&poly, h);
        assert!(g <= c.margin + 1e-12, "polygon {k}: a grid point beats the centre: {g} > {}", c.margin);
        assert!(g >= c.margin - h / 2f64.sqrt(), "polygon {k}: grid {g} vs centre {}", c.margin);
        let gm = gradient_balance_point(&poly, &GradientOptions::default()).unwrap();
        assert!(gm.margin <= c.margin + 1e-12, "polygon {k}");
        assert!(gm.margin >= 0.99 * c.margin, "polygon {k}: gradient {} vs exact {}", gm.margin, c.margin);
    }
}

#[test]
fn degenerate_support_is_an_error() {
    for pts in [vec![], vec![[0.0, 0.0]], vec![[0.0, 0.0], [0.1, 0.0]], vec![[0.0, 0.0], [0.1, 0.1], [0.2, 0.2]]] {
        assert!(matches!(SupportPolygon::hull(&pts), Err(StabilityError::DegeneratePolygon(_))), "{pts:?}");
    }
    assert!(matches!(SupportPolygon::hull(&[[0.0, 0.0], [f64::INFINITY, 0.0], [0.0, 1.0]]), Err(StabilityError::NonFinite(_))));
}
