//! Foot-landing heuristics (§4.4.1): how a landing sole touches, and which of its corners the
//! z-only tasks drive down when it touches with one or two points.
//!
//! Everything here is in the sole's plane (its frame's x-y coordinates): the contact points are
//! the plant's sensed points on the foot's body, as a sole skin would report them, and the
//! corners `p^e_1..4` are the contact rectangle's, counter-clockwise.

/// The contact cases of Fig. 4.28, by the number of vertices of the contact area's hull.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// Three or more points: a planar contact, the foot stops.
    Flat,
    /// Two points: an edge contact.
    TwoPoints,
    /// One point.
    OnePoint,
}

impl Case {
    pub fn name(self) -> &'static str {
        match self {
            Case::Flat => "flat",
            Case::TwoPoints => "two points",
            Case::OnePoint => "one point",
        }
    }
}

/// The rectangle's corners, counter-clockwise from the front left: (+l/2, +w/2), (−l/2, +w/2),
/// (−l/2, −w/2), (+l/2, −w/2).
pub fn corners(length: f64, width: f64) -> [[f64; 2]; 4] {
    let (a, b) = (0.5 * length, 0.5 * width);
    [[a, b], [-a, b], [-a, -b], [a, -b]]
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The vertices of the convex hull of `points`, counter-clockwise (monotone chain). Points
/// closer than `tol` merge, and a vertex within `tol` of the line through its neighbours is
/// dropped, so that two sensed points along one edge count as an edge, not a polygon.
pub fn hull(points: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = points.iter().copied().filter(|x| x[0].is_finite() && x[1].is_finite()).collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup_by(|a, b| dist(*a, *b) < tol);
    if p.len() < 3 {
        return merge_close(p, tol);
    }
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &x in iter {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], x) <= tol * dist(h[h.len() - 2], x) {
                h.pop();
            }
            h.push(x);
        }
        h.pop();
    }
    merge_close(h, tol)
}

fn merge_close(mut h: Vec<[f64; 2]>, tol: f64) -> Vec<[f64; 2]> {
    if h.len() == 2 && dist(h[0], h[1]) < tol {
        h.pop();
    }
    h
}

/// The case of a contact area with these hull vertices (`None` for no point).
pub fn case(hull: &[[f64; 2]]) -> Option<Case> {
    match hull.len() {
        0 => None,
        1 => Some(Case::OnePoint),
        2 => Some(Case::TwoPoints),
        _ => Some(Case::Flat),
    }
}

/// Area of the triangle (c, a, b), (4.7).
fn triangle_area(c: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    0.5 * cross(c, a, b).abs()
}

/// Shoelace area of a polygon given in order.
fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    0.5 * (0..n).map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1]).sum::<f64>().abs()
}

/// One contact point `c`: the two corners of the largest triangle `(c, e_i, e_{i+1})` (4.7),
/// the farthest from the contact; each gets a z task towards the ground.
pub fn far_corners_one(c: [f64; 2], e: &[[f64; 2]; 4]) -> Vec<usize> {
    let best = (0..4).max_by(|&i, &j| triangle_area(c, e[i], e[(i + 1) % 4]).total_cmp(&triangle_area(c, e[j], e[(j + 1) % 4]))).unwrap_or(0);
    vec![best, (best + 1) % 4]
}

/// Two contact points: the side of the line L through them of each corner, (4.8)–(4.9) (the
/// sign of the 2-D cross product `v × v_i`, `v = c1 − c2`, `v_i = e_i − c2`); 0 within `tol` of L.
fn side(c1: [f64; 2], c2: [f64; 2], e: [f64; 2], tol: f64) -> i8 {
    let (vx, vy) = (c1[0] - c2[0], c1[1] - c2[1]);
    let (ix, iy) = (e[0] - c2[0], e[1] - c2[1]);
    let s = vx * iy - vy * ix;
    let n = vx.hypot(vy).max(1e-12);
    if s > tol * n {
        1
    } else if s < -tol * n {
        -1
    } else {
        0
    }
}

/// Two contact points `c1`, `c2`: the corners to drive down. One corner on one side and three
/// on the other: the three. Two and two (or corners on L): the side whose quadrilateral with the
/// two contacts has the larger area. Corners on L are contacts already and get no task.
pub fn far_corners_two(c1: [f64; 2], c2: [f64; 2], e: &[[f64; 2]; 4], tol: f64) -> Vec<usize> {
    let sides: Vec<i8> = e.iter().map(|&x| side(c1, c2, x, tol)).collect();
    let of = |s: i8| -> Vec<usize> { (0..4).filter(|&i| sides[i] == s).collect() };
    let (pos, neg) = (of(1), of(-1));
    if pos.len() == 3 || neg.len() == 3 {
        return if pos.len() == 3 { pos } else { neg };
    }
    let area = |idx: &[usize]| -> f64 {
        let mut poly = vec![c1, c2];
        poly.extend(idx.iter().map(|&i| e[i]));
        polygon_area(&hull(&poly, 1e-9))
    };
    if area(&pos) >= area(&neg) { pos } else { neg }
}

/// The corner tasks to keep once a new contact point `p` appears: the corner closest to it is
/// removed (its side of the sole is down).
pub fn drop_closest(tasks: &mut Vec<usize>, p: [f64; 2], e: &[[f64; 2]; 4]) {
    if let Some(k) = (0..tasks.len()).min_by(|&a, &b| dist(e[tasks[a]], p).total_cmp(&dist(e[tasks[b]], p))) {
        tasks.remove(k);
    }
}

/// The area of a hull as a fraction of the rectangle's.
pub fn coverage(hull: &[[f64; 2]], length: f64, width: f64) -> f64 {
    if hull.len() < 3 { 0.0 } else { polygon_area(hull) / (length * width) }
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: [[f64; 2]; 4] = [[0.12, 0.068], [-0.12, 0.068], [-0.12, -0.068], [0.12, -0.068]];

    #[test]
    fn hull_counts_vertices_not_points() {
        assert_eq!(case(&hull(&[], 1e-4)), None);
        assert_eq!(case(&hull(&[[0.1, 0.0], [0.10001, 0.0]], 1e-3)), Some(Case::OnePoint));
        // three points on one edge: an edge contact
        assert_eq!(case(&hull(&[[0.1, -0.05], [0.1, 0.0], [0.1, 0.05]], 1e-4)), Some(Case::TwoPoints));
        let sq = hull(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]], 1e-9);
        assert_eq!(sq.len(), 4);
        assert!((polygon_area(&sq) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn one_point_drives_the_opposite_edge() {
        // touching near the front-left corner: the farthest edge is behind or on the right,
        // never one that has the touching corner
        let far = far_corners_one([0.11, 0.06], &E);
        assert!(far.contains(&2) && !far.contains(&0), "{far:?}");
        // at the heel's middle: the toe edge (corners 3 and 0)
        let far = far_corners_one([-0.11, 0.0], &E);
        assert!(far.contains(&0) && far.contains(&3), "{far:?}");
    }

    #[test]
    fn two_points_split_by_their_line() {
        // a line cutting the front-left corner off: three corners on the other side
        let far = far_corners_two([0.05, 0.068], [0.12, 0.0], &E, 1e-9);
        assert_eq!(far, vec![1, 2, 3]);
        // the lateral mid-line: two and two; the front part is larger when the line is behind
        // the middle
        let far = far_corners_two([-0.05, 0.068], [-0.05, -0.068], &E, 1e-9);
        assert_eq!(far.len(), 2);
        assert!(far.contains(&0) && far.contains(&3), "{far:?}");
        // points along the heel edge: the corners on L get no task
        let far = far_corners_two([-0.12, 0.068], [-0.12, -0.068], &E, 1e-6);
        assert_eq!(far, vec![0, 3]);
    }

    #[test]
    fn a_new_point_removes_the_closest_corner_task() {
        let mut t = vec![2, 3];
        drop_closest(&mut t, [0.1, -0.06], &E);
        assert_eq!(t, vec![2]);
    }
}
