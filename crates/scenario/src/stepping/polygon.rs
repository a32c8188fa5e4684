//! The polygons of capture-point stepping (§4.5.2, Fig. 4.38), on the ground (world x-y):
//!
//! * the **real support polygon**: the convex hull of the standing soles' corners;
//! * the **extended polygon**: the convex hull of the standing soles and, for each foot that may
//!   step, the region its sole can cover after a step — the sole's rectangle grown by the
//!   reach of its centre (`reach[0]` along the sole, `reach[1]` across it), i.e. the sole
//!   Minkowski-summed with the reachable box of its centre. The capture-point task (3.68) keeps
//!   the CP inside it, shrunk by a margin, so that the CP cannot diverge out of the swing foot's
//!   reach.
use crate::walk::landing;
use nalgebra::Vector3;
use osid_rbd::SE3;

/// Points closer than this merge in a hull (m).
const TOL: f64 = 1e-6;

/// A sole on the ground: its frame's placement and its rectangle (length, width).
#[derive(Clone, Copy, Debug)]
pub struct Sole {
    pub placement: SE3,
    pub size: [f64; 2],
}

impl Sole {
    /// The world x-y of the corners of the sole's rectangle grown by `grow` (along, across).
    pub fn corners(&self, grow: [f64; 2]) -> [[f64; 2]; 4] {
        landing::corners(self.size[0] + 2.0 * grow[0], self.size[1] + 2.0 * grow[1]).map(|e| {
            let p = self.placement.act_point(&Vector3::new(e[0], e[1], 0.0));
            [p.x, p.y]
        })
    }
    pub fn centre(&self) -> [f64; 2] {
        [self.placement.translation.x, self.placement.translation.y]
    }
}

/// The real support polygon of `soles` (counter-clockwise).
pub fn support(soles: &[Sole]) -> Vec<[f64; 2]> {
    let pts: Vec<[f64; 2]> = soles.iter().flat_map(|s| s.corners([0.0; 2])).collect();
    landing::hull(&pts, TOL)
}

/// The extended polygon (Fig. 4.38): the hull of the standing soles and of each stepping sole's
/// reachable region (its rectangle grown by `reach`).
pub fn extended(standing: &[Sole], stepping: &[Sole], reach: [f64; 2]) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = standing.iter().flat_map(|s| s.corners([0.0; 2])).collect();
    pts.extend(stepping.iter().flat_map(|s| s.corners(reach)));
    landing::hull(&pts, TOL)
}

/// The signed distance of `p` inside the counter-clockwise convex polygon `poly` (positive
/// inside, negative outside: minus the largest violated edge distance); −∞ for fewer than
/// three vertices.
pub fn inside_margin(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return f64::NEG_INFINITY;
    }
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let len = ex.hypot(ey).max(1e-12);
            (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len
        })
        .fold(f64::INFINITY, f64::min)
}

/// An hrp2c sole (24 × 13.6 cm) at `(x, y)`, unrotated, for the tests.
#[cfg(test)]
pub(crate) fn test_sole(x: f64, y: f64) -> Sole {
    Sole { placement: SE3::new(nalgebra::Matrix3::identity(), Vector3::new(x, y, 0.0)), size: [0.24, 0.136] }
}

#[cfg(test)]
mod tests {
    use super::test_sole as sole;
    use super::*;

    #[test]
    fn the_support_of_two_soles_is_their_hull() {
        let p = support(&[sole(0.0, 0.1), sole(0.0, -0.1)]);
        assert_eq!(p.len(), 4);
        assert!((inside_margin(&p, [0.0, 0.0]) - 0.12).abs() < 1e-12, "{}", inside_margin(&p, [0.0, 0.0]));
        assert!((inside_margin(&p, [0.2, 0.0]) + 0.08).abs() < 1e-12);
        assert!((inside_margin(&p, [0.0, -0.2]) + 0.032).abs() < 1e-12);
    }

    #[test]
    fn the_extended_polygon_covers_each_stepping_soles_reach() {
        let (l, r) = (sole(0.0, 0.1), sole(0.0, -0.1));
        let ext = extended(&[l, r], &[l, r], [0.3, 0.16]);
        let real = support(&[l, r]);
        // every direction: the extended polygon reaches 0.3 m beyond the soles along x and
        // 0.16 m across, and contains the real one
        let (x, y) = (0.12 + 0.3, 0.1 + 0.068 + 0.16);
        for p in [[x, 0.0], [-x, 0.0], [0.0, y], [0.0, -y], [x, y], [-x, -y]] {
            assert!(inside_margin(&ext, p).abs() < 1e-9, "{p:?}: {}", inside_margin(&ext, p));
        }
        assert!(real.iter().all(|&v| inside_margin(&ext, v) > 0.1));
        // one stepping foot: the region of the other is only its sole
        let ext = extended(&[l, r], &[r], [0.3, 0.16]);
        assert!(inside_margin(&ext, [0.0, 0.168]).abs() < 1e-9 && inside_margin(&ext, [0.0, -y]).abs() < 1e-9);
        // a rotated sole grows along its own axes
        let yawed = Sole { placement: SE3::new(nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2).into_inner(), Vector3::zeros()), size: [0.24, 0.136] };
        let ext = extended(&[yawed], &[yawed], [0.3, 0.0]);
        assert!(inside_margin(&ext, [0.0, 0.42]).abs() < 1e-9 && inside_margin(&ext, [0.068, 0.0]).abs() < 1e-9);
    }
}
