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
    /// The first touch could not end planar within the ankle's range: the foot lifted again
    /// and landed on a footprint moved off what it touched (a policy of this stack).
    ReStep,
}

impl Case {
    pub fn name(self) -> &'static str {
        match self {
            Case::Flat => "flat",
            Case::TwoPoints => "two points",
            Case::OnePoint => "one point",
            Case::ReStep => "re-step",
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

/// Contact points spread less than this count as one point (m).
pub const POINT_SPAN: f64 = 0.03;
/// A contact area thinner than this across is an edge (m): the foot can rotate about it.
pub const LINE_THICKNESS: f64 = 0.02;
/// A planar contact area covering less of the sole than this holds the foot on an edge (the
/// hull's side nearest the sole's centre) and the far corners go on down.
pub const MIN_COVERAGE: f64 = 0.25;

/// What a contact area supports, for the landing: the sensed points' hull reduced to the
/// contact the foot can stand on or rotate about.
#[derive(Clone, Debug, PartialEq)]
pub enum Support {
    /// One point (the hull's centroid).
    Point([f64; 2]),
    /// An edge: the foot rotates about the line through the two points.
    Edge([[f64; 2]; 2]),
    /// A planar contact on the hull's vertices.
    Planar(Vec<[f64; 2]>),
}

impl Support {
    /// The case of Fig. 4.28 this support is.
    pub fn case(&self) -> Case {
        match self {
            Support::Point(_) => Case::OnePoint,
            Support::Edge(_) => Case::TwoPoints,
            Support::Planar(_) => Case::Flat,
        }
    }
    /// Its contact points.
    pub fn points(&self) -> &[[f64; 2]] {
        match self {
            Support::Point(p) => std::slice::from_ref(p),
            Support::Edge(e) => e,
            Support::Planar(h) => h,
        }
    }
    /// The corners the z-only tasks drive down: (4.7) for a point, (4.8)–(4.9) for an edge,
    /// none for a planar contact.
    pub fn far_corners(&self, e: &[[f64; 2]; 4], tol: f64) -> Vec<usize> {
        match self {
            Support::Point(p) => far_corners_one(*p, e),
            Support::Edge([a, b]) => far_corners_two(*a, *b, e, tol),
            Support::Planar(_) => Vec::new(),
        }
    }
    /// Whether `other` holds the foot differently (a point moved by more than `tol`).
    pub fn differs(&self, other: &Support, tol: f64) -> bool {
        let (a, b) = (self.points(), other.points());
        a.len() != b.len() || a.iter().any(|p| !b.iter().any(|q| dist(*p, *q) < tol))
    }
}

/// The support of a contact area with hull vertices `h` on a `length × width` sole at its first
/// touch: a point when it spans less than [`POINT_SPAN`]; an edge when it is thinner than
/// [`LINE_THICKNESS`] (the two points farthest apart), or when it covers less than
/// [`MIN_COVERAGE`] of the sole (its side nearest the sole's centre: a sole resting on an
/// obstacle's corner strip rotates about the obstacle's edge); else planar. `None` for no point.
pub fn support(h: &[[f64; 2]], length: f64, width: f64) -> Option<Support> {
    support_covering(h, length, width, MIN_COVERAGE)
}

/// [`support`] once the sole has rotated about what it first touched: a hull that is neither a
/// point nor an edge is then the sole resting on more than one surface (two stones, a stone and
/// the ground), a planar support however little of the sole it covers.
pub fn support_rotated(h: &[[f64; 2]], length: f64, width: f64) -> Option<Support> {
    support_covering(h, length, width, 0.0)
}

fn support_covering(h: &[[f64; 2]], length: f64, width: f64, min_coverage: f64) -> Option<Support> {
    h.first()?;
    let pairs = (0..h.len()).flat_map(|i| (i + 1..h.len()).map(move |j| (i, j)));
    let (i, j) = pairs.max_by(|a, b| dist(h[a.0], h[a.1]).total_cmp(&dist(h[b.0], h[b.1]))).unwrap_or((0, 0));
    if dist(h[i], h[j]) < POINT_SPAN {
        let n = h.len() as f64;
        return Some(Support::Point(h.iter().fold([0.0; 2], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n])));
    }
    if h.len() < 3 || thickness(h) < LINE_THICKNESS {
        return Some(Support::Edge([h[i], h[j]]));
    }
    if coverage(h, length, width) < min_coverage {
        let (a, b) = inner_edge(h);
        return Some(Support::Edge([a, b]));
    }
    Some(Support::Planar(h.to_vec()))
}

/// Distance from `p` to the line through `a` and `b`.
fn line_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    cross(a, b, p).abs() / dist(a, b).max(1e-12)
}

/// The hull's width: the least, over its edges, of the farthest vertex from the edge's line.
fn thickness(h: &[[f64; 2]]) -> f64 {
    let n = h.len();
    (0..n).map(|i| h.iter().map(|&p| line_distance(h[i], h[(i + 1) % n], p)).fold(0.0, f64::max)).fold(f64::INFINITY, f64::min)
}

/// The hull edge facing the sole's centre: of the edges with the centre on their outer side
/// (the hull is counter-clockwise), the one farthest from it; the longest edge when the centre
/// is inside.
fn inner_edge(h: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let n = h.len();
    let edges = (0..n).map(|i| (h[i], h[(i + 1) % n]));
    let outside = |e: &([f64; 2], [f64; 2])| -cross(e.0, e.1, [0.0; 2]) / dist(e.0, e.1).max(1e-12);
    let facing = edges.clone().filter(|e| outside(e) > 0.0).max_by(|x, y| outside(x).total_cmp(&outside(y)));
    facing.or_else(|| edges.max_by(|x, y| dist(x.0, x.1).total_cmp(&dist(y.0, y.1)))).unwrap_or((h[0], h[0]))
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

/// The tilt (rad) a sole touching `height` above the ground its footprints are planned on needs
/// to rest on that ground, rotating about `support` (a point or an edge, sole coordinates)
/// until its farthest corner of `e` is down: `asin(height / d)`, `d` that corner's distance
/// from the point or the edge's line. A planar support rests where it is (0).
pub fn rest_tilt(support: &Support, e: &[[f64; 2]; 4], height: f64) -> f64 {
    let d = match support {
        Support::Point(p) => e.iter().map(|c| dist(*p, *c)).fold(0.0, f64::max),
        Support::Edge([a, b]) => e.iter().map(|c| line_distance(*a, *b, *c)).fold(0.0, f64::max),
        Support::Planar(_) => return 0.0,
    };
    (height.max(0.0) / d.max(1e-9)).min(1.0).asin()
}

/// The footprint shift (sole coordinates) that takes a sole touching on `hull` off what it
/// touches: along the sole's axis — back, forward or outward (`outward`: the sign of the sole's
/// y axis away from the other foot; never inward, towards the other leg) — that points from
/// the hull's centroid towards the sole's centre and needs the shortest move: how far the sole
/// reaches past the hull's inner boundary along it, plus `margin`. `None` for no point, or a
/// hull with no such axis (centred on the sole).
pub fn step_off(hull: &[[f64; 2]], e: &[[f64; 2]; 4], margin: f64, outward: f64) -> Option<[f64; 2]> {
    let n = hull.len() as f64;
    let c = hull.iter().fold([0.0; 2], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    let dot = |u: [f64; 2], p: &[f64; 2]| u[0] * p[0] + u[1] * p[1];
    let shift = |u: [f64; 2]| {
        let reach = e.iter().map(|x| -dot(u, x)).fold(f64::NEG_INFINITY, f64::max);
        let inner = hull.iter().map(|p| -dot(u, p)).fold(f64::INFINITY, f64::min);
        reach - inner + margin
    };
    let axes = [[-1.0, 0.0], [1.0, 0.0], [0.0, outward.signum()]];
    let best = axes.into_iter().filter(|u| dot(*u, &c) < -0.005).map(|u| (u, shift(u))).min_by(|a, b| a.1.total_cmp(&b.1));
    best.filter(|_| !hull.is_empty()).map(|(u, s)| [u[0] * s, u[1] * s])
}

/// The area of a hull as a fraction of the rectangle's.
/// Whether `p` lies farther than `tol` outside the hull `h` ([`hull`]'s output: a
/// counter-clockwise convex polygon, an edge or a point; every point is outside an empty one).
pub fn outside(h: &[[f64; 2]], p: [f64; 2], tol: f64) -> bool {
    match h.len() {
        0 => true,
        1 => dist(h[0], p) > tol,
        2 => segment_distance(h[0], h[1], p) > tol,
        n => (0..n).any(|i| {
            let (a, b) = (h[i], h[(i + 1) % n]);
            cross(a, b, p) < -tol * dist(a, b)
        }),
    }
}

fn segment_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let s = if l2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
    dist([a[0] + s * ab[0], a[1] + s * ab[1]], p)
}

pub fn coverage(hull: &[[f64; 2]], length: f64, width: f64) -> f64 {
    if hull.len() < 3 { 0.0 } else { polygon_area(hull) / (length * width) }
}

#[cfg(test)]
mod tests {
    use super::*;

    const E: [[f64; 2]; 4] = [[0.12, 0.068], [-0.12, 0.068], [-0.12, -0.068], [0.12, -0.068]];

    #[test]
    fn hull_counts_vertices_not_points() {
        assert!(hull(&[], 1e-4).is_empty());
        assert_eq!(hull(&[[0.1, 0.0], [0.10001, 0.0]], 1e-3).len(), 1);
        // three points on one edge: an edge contact
        assert_eq!(hull(&[[0.1, -0.05], [0.1, 0.0], [0.1, 0.05]], 1e-4).len(), 2);
        let sq = hull(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]], 1e-9);
        assert_eq!(sq.len(), 4);
        assert!((polygon_area(&sq) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn outside_a_convex_polygon_by_more_than_the_tolerance() {
        // the heel half of the sole and the triangle of three of its four corners
        let half = [[-0.12, -0.068], [0.0, -0.068], [0.0, 0.068], [-0.12, 0.068]];
        assert!(!outside(&half, [-0.06, 0.0], 1e-3) && !outside(&half, [0.0005, 0.0], 1e-3));
        assert!(outside(&half, [0.01, 0.0], 1e-3) && outside(&half, [-0.06, 0.08], 1e-3));
        let tri = [[-0.12, -0.068], [0.0, 0.068], [-0.12, 0.068]];
        assert!(outside(&tri, [0.0, -0.068], 1e-3), "the fourth corner of the half sole");
        assert!(outside(&tri[..2], [0.0, -0.068], 1e-3), "off the edge");
        assert!(!outside(&tri[..2], [-0.06, 0.0], 1e-3) && !outside(&tri[..1], [-0.1205, -0.068], 1e-3), "on the edge, at the point");
        assert!(outside(&[], [0.0, 0.0], 1e-3));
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
    fn a_toe_on_a_stone_steps_back_off_it() {
        // a 4 cm strip under the toe, touched 4 cm up: resting on the ground about the strip's
        // inner edge (x = 0.08) tilts the sole by asin(0.04 / 0.2) = 11.5°
        let strip = [[0.08, -0.068], [0.12, -0.068], [0.12, 0.068], [0.08, 0.068]];
        let held = support(&hull(&strip, 1e-4), 0.24, 0.136).unwrap();
        assert!((rest_tilt(&held, &E, 0.04) - (0.04f64 / 0.2).asin()).abs() < 1e-9);
        assert_eq!(rest_tilt(&Support::Planar(strip.to_vec()), &E, 0.04), 0.0);
        // off it: 4 cm of overlap and a 2 cm margin, backwards
        let s = step_off(&strip, &E, 0.02, 1.0).unwrap();
        assert!((s[0] + 0.06).abs() < 1e-9 && s[1].abs() < 1e-9, "{s:?}");
        assert_eq!(step_off(&[[0.0, 0.0]], &E, 0.02, 1.0), None);
        // a strip along the front half's inner side (y < 0 for a left foot): outwards by
        // 2.8 cm + the margin; along the outer side: never towards the other leg, so back
        let inner = [[0.0, -0.068], [0.12, -0.068], [0.12, -0.04], [0.0, -0.04]];
        let s = step_off(&inner, &E, 0.02, 1.0).unwrap();
        assert!(s[0] == 0.0 && (s[1] - 0.048).abs() < 1e-9, "{s:?}");
        let s = step_off(&inner, &E, 0.02, -1.0).unwrap();
        assert!((s[0] + 0.14).abs() < 1e-9 && s[1] == 0.0, "{s:?}");
    }

    #[test]
    fn supports_reduce_the_sensed_hull() {
        let h = |p: &[[f64; 2]]| hull(p, 1e-4);
        // a cluster: a point
        assert!(matches!(support(&h(&[[0.1, 0.0], [0.11, 0.01], [0.1, 0.02]]), 0.24, 0.136), Some(Support::Point(_))));
        // a thin strip across the toe: an edge along it
        let strip = h(&[[0.10, -0.06], [0.11, -0.06], [0.11, 0.06], [0.10, 0.06]]);
        let Some(Support::Edge([a, b])) = support(&strip, 0.24, 0.136) else { panic!() };
        assert!((a[1] - b[1]).abs() > 0.1);
        // a 4 cm strip across the toe (12 % of the sole): the edge nearest the centre, x = 0.08
        let strip = h(&[[0.08, -0.068], [0.12, -0.068], [0.12, 0.068], [0.08, 0.068]]);
        let Some(Support::Edge([a, b])) = support(&strip, 0.24, 0.136) else { panic!() };
        assert!((a[0] - 0.08).abs() < 1e-12 && (b[0] - 0.08).abs() < 1e-12, "{a:?} {b:?}");
        // the front half: planar
        let half = h(&[[0.0, -0.068], [0.12, -0.068], [0.12, 0.068], [0.0, 0.068]]);
        assert_eq!(support(&half, 0.24, 0.136).map(|s| s.case()), Some(Case::Flat));
        assert_eq!(support(&[], 0.24, 0.136), None);
        // the same strip once the sole has rotated: it rests on it
        assert_eq!(support_rotated(&strip, 0.24, 0.136).map(|s| s.case()), Some(Case::Flat));
    }
}
