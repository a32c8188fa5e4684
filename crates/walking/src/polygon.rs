//! ZMP support polygons as half-planes `e·z ≤ d` (Appendix B, "ZMP constraints in single
//! support"): a sole's rectangle rotated by its yaw and shrunk by the margin, and the convex
//! hull of both soles for standing (both feet fixed, so the constraint stays linear).

/// The most edges of a support polygon (the hull of two rectangles).
pub const MAX_EDGES: usize = 8;

/// A convex polygon as up to [`MAX_EDGES`] half-planes `e_x z_x + e_y z_y ≤ d`, `e` unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polygon {
    edges: [[f64; 3]; MAX_EDGES],
    count: usize,
}

impl Default for Polygon {
    fn default() -> Self {
        Polygon { edges: [[0.0; 3]; MAX_EDGES], count: 0 }
    }
}

/// The corners of a rectangle of half-sizes `(hl, hw)` centred at `c`, rotated by `yaw`,
/// counter-clockwise.
pub fn rectangle_corners(c: [f64; 2], yaw: f64, hl: f64, hw: f64) -> [[f64; 2]; 4] {
    let (s, co) = yaw.sin_cos();
    let at = |u: f64, v: f64| [c[0] + co * u - s * v, c[1] + s * u + co * v];
    [at(hl, hw), at(-hl, hw), at(-hl, -hw), at(hl, -hw)]
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

impl Polygon {
    /// The half-planes.
    pub fn edges(&self) -> &[[f64; 3]] {
        &self.edges[..self.count]
    }

    /// Whether `z` satisfies every half-plane within `tol`.
    pub fn contains(&self, z: [f64; 2], tol: f64) -> bool {
        self.edges().iter().all(|e| e[0] * z[0] + e[1] * z[1] <= e[2] + tol)
    }

    /// The convex hull of `points` (Andrew's monotone chain, counter-clockwise), its edges as
    /// outward half-planes. At most 8 points; collinear points are dropped.
    pub fn hull(points: &[[f64; 2]]) -> Polygon {
        let mut p = [[0.0; 2]; 2 * MAX_EDGES];
        let n = points.len().min(MAX_EDGES);
        p[..n].copy_from_slice(&points[..n]);
        p[..n].sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        let mut h = [[0.0; 2]; 2 * MAX_EDGES];
        let mut k = 0usize;
        for &q in &p[..n] {
            while k >= 2 && cross(h[k - 2], h[k - 1], q) <= 1e-15 {
                k -= 1;
            }
            h[k] = q;
            k += 1;
        }
        let lower = k + 1;
        for i in (0..n.saturating_sub(1)).rev() {
            while k >= lower && cross(h[k - 2], h[k - 1], p[i]) <= 1e-15 {
                k -= 1;
            }
            h[k] = p[i];
            k += 1;
        }
        Polygon::from_ccw(&h[..k.saturating_sub(1)])
    }

    /// The half-planes of a counter-clockwise convex polygon (zero-length edges skipped).
    fn from_ccw(v: &[[f64; 2]]) -> Polygon {
        let mut poly = Polygon::default();
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy);
            if len <= 1e-12 || poly.count == MAX_EDGES {
                continue;
            }
            let e = [dy / len, -dx / len];
            poly.edges[poly.count] = [e[0], e[1], e[0] * a[0] + e[1] * a[1]];
            poly.count += 1;
        }
        poly
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_two_parallel_feet_is_a_rectangle() {
        let mut pts = [[0.0; 2]; 8];
        pts[..4].copy_from_slice(&rectangle_corners([0.0, 0.1], 0.0, 0.1, 0.05));
        pts[4..].copy_from_slice(&rectangle_corners([0.0, -0.1], 0.0, 0.1, 0.05));
        let h = Polygon::hull(&pts);
        assert_eq!(h.edges().len(), 4);
        assert!(h.contains([0.0, 0.0], 0.0));
        assert!(h.contains([0.1, 0.15], 1e-12));
        assert!(!h.contains([0.0, 0.16], 1e-9));
    }

    #[test]
    fn hull_of_turned_feet_contains_every_corner() {
        let mut pts = [[0.0; 2]; 8];
        pts[..4].copy_from_slice(&rectangle_corners([0.05, 0.1], 0.3, 0.1, 0.05));
        pts[4..].copy_from_slice(&rectangle_corners([0.0, -0.1], -0.2, 0.1, 0.05));
        let h = Polygon::hull(&pts);
        assert!(h.edges().len() >= 5);
        assert!(pts.iter().all(|p| h.contains(*p, 1e-12)));
        assert!(!h.contains([0.0, 0.3], 1e-9));
    }
}
