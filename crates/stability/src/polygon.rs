//! A support polygon: the convex hull of the support points' ground projections, its edges
//! with inward unit normals, and the static margin `C(p) = min_i d_i(p)` of a point (4.22).
use crate::error::{Result, StabilityError, finite};
use nalgebra::Vector2;

/// Points closer than this to a hull edge's line are dropped as collinear (m).
const COLLINEAR: f64 = 1e-12;

/// A convex polygon, counter-clockwise, with at least three vertices and a positive area.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportPolygon {
    vertices: Vec<Vector2<f64>>,
    /// Inward unit normal of edge `i` (from vertex `i` to `i + 1`).
    normals: Vec<Vector2<f64>>,
}

fn cross(o: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    (a - o).perp(&(b - o))
}

impl SupportPolygon {
    /// The convex hull of `points` (Andrew's monotone chain). Fewer than three distinct
    /// points, collinear points or a non-finite coordinate are errors.
    pub fn hull(points: &[[f64; 2]]) -> Result<SupportPolygon> {
        for p in points {
            finite("support point", p)?;
        }
        if points.len() < 3 {
            return Err(StabilityError::DegeneratePolygon(format!("{} support point(s), at least 3 needed", points.len())));
        }
        let mut p: Vec<Vector2<f64>> = points.iter().map(|q| Vector2::new(q[0], q[1])).collect();
        p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        p.dedup();
        let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * p.len());
        for pass in 0..2 {
            let start = hull.len();
            let seq: Box<dyn Iterator<Item = &Vector2<f64>>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
            for &q in seq {
                while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= COLLINEAR {
                    hull.pop();
                }
                hull.push(q);
            }
            hull.pop();
        }
        if hull.len() < 3 {
            return Err(StabilityError::DegeneratePolygon("the support points are collinear".into()));
        }
        SupportPolygon::from_ccw(hull)
    }

    fn from_ccw(vertices: Vec<Vector2<f64>>) -> Result<SupportPolygon> {
        let n = vertices.len();
        let normals = (0..n)
            .map(|i| {
                let e = vertices[(i + 1) % n] - vertices[i];
                Vector2::new(-e.y, e.x) / e.norm()
            })
            .collect();
        let poly = SupportPolygon { vertices, normals };
        if poly.area() <= 1e-12 {
            return Err(StabilityError::DegeneratePolygon("zero area".into()));
        }
        Ok(poly)
    }

    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices
    }

    /// Inward unit normals `n̂_i` of the edges (edge `i` runs from vertex `i` to `i + 1`).
    pub fn normals(&self) -> &[Vector2<f64>] {
        &self.normals
    }

    pub fn area(&self) -> f64 {
        let n = self.vertices.len();
        0.5 * (0..n).map(|i| self.vertices[i].perp(&self.vertices[(i + 1) % n])).sum::<f64>()
    }

    /// The mean of the vertices (the thesis's start `p_0` of (4.24)).
    pub fn vertex_mean(&self) -> Vector2<f64> {
        self.vertices.iter().sum::<Vector2<f64>>() / self.vertices.len() as f64
    }

    /// Signed distances `d_i(p) = n̂_iᵀ (p − v_i)` to the edges' lines (positive inside).
    pub fn edge_distance(&self, i: usize, p: Vector2<f64>) -> f64 {
        self.normals[i].dot(&(p - self.vertices[i]))
    }

    /// The static margin `C(p)` (4.22): inside, the distance to the nearest edge; outside,
    /// minus the distance to the polygon (to the nearest edge segment or vertex).
    pub fn margin(&self, p: Vector2<f64>) -> f64 {
        let n = self.vertices.len();
        let inside = (0..n).map(|i| self.edge_distance(i, p)).fold(f64::INFINITY, f64::min);
        if inside >= 0.0 {
            return inside;
        }
        -(0..n).map(|i| segment_distance(p, self.vertices[i], self.vertices[(i + 1) % n])).fold(f64::INFINITY, f64::min)
    }

    /// The index of the edge nearest to an inside point (ties: the first).
    pub fn nearest_edge(&self, p: Vector2<f64>) -> usize {
        (0..self.vertices.len()).min_by(|&a, &b| self.edge_distance(a, p).total_cmp(&self.edge_distance(b, p))).unwrap_or(0)
    }

    /// The largest distance between two vertices (bounds every inscribed circle's diameter).
    pub fn diameter(&self) -> f64 {
        let v = &self.vertices;
        v.iter().flat_map(|a| v.iter().map(move |b| (a - b).norm())).fold(0.0, f64::max)
    }
}

fn segment_distance(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let e = b - a;
    let t = ((p - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
    (p - (a + e * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> SupportPolygon {
        SupportPolygon::hull(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [0.5, 0.0]]).unwrap()
    }

    #[test]
    fn hull_drops_inner_and_collinear_points() {
        let s = square();
        assert_eq!(s.vertices().len(), 4);
        assert!((s.area() - 1.0).abs() < 1e-15);
        for (v, n) in s.vertices().iter().zip(s.normals()) {
            assert!(n.dot(&(Vector2::new(0.5, 0.5) - v)) > 0.0, "normals point inward");
        }
    }

    #[test]
    fn margin_inside_and_outside() {
        let s = square();
        assert!((s.margin(Vector2::new(0.5, 0.5)) - 0.5).abs() < 1e-15);
        assert!((s.margin(Vector2::new(0.9, 0.5)) - 0.1).abs() < 1e-15);
        assert!((s.margin(Vector2::new(1.5, 0.5)) + 0.5).abs() < 1e-15);
        // beyond a corner: the vertex distance
        assert!((s.margin(Vector2::new(2.0, 2.0)) + 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn degenerate_polygons_are_errors() {
        assert!(matches!(SupportPolygon::hull(&[[0.0, 0.0], [1.0, 0.0]]), Err(StabilityError::DegeneratePolygon(_))));
        assert!(matches!(SupportPolygon::hull(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]), Err(StabilityError::DegeneratePolygon(_))));
        assert!(matches!(SupportPolygon::hull(&[[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]), Err(StabilityError::DegeneratePolygon(_))));
        assert_eq!(SupportPolygon::hull(&[[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]), Err(StabilityError::NonFinite("support point")));
    }
}
