//! Balance quantities logged each tick: capture point (3.66), ZMP of the measured contact forces,
//! support polygon (convex hull of the contact points on the ground plane), and triangle meshes
//! of environment shapes for display.
use nalgebra::Vector3;
use osid_capture as cap;

/// Instantaneous capture point ξ = c + ċ/ω, ω = √(g / c_z) (3.66), on the ground (z = 0).
pub fn capture_point(com: &Vector3<f64>, vcom: &Vector3<f64>, g: f64) -> [f64; 3] {
    let w = (g / com.z.max(1e-3)).sqrt();
    [com.x + vcom.x / w, com.y + vcom.y / w, 0.0]
}

/// ZMP (centre of pressure) of point forces on a horizontal ground: Σ p f_z / Σ f_z, among the
/// points whose normal is vertical (|n_z| > 0.9). `None` below 1 N of vertical load.
pub fn zmp(contacts: &[cap::SimContactRecord]) -> Option<[f64; 3]> {
    let (mut sx, mut sy, mut sz, mut w) = (0.0, 0.0, 0.0, 0.0);
    for c in contacts.iter().filter(|c| c.normal[2].abs() > 0.9) {
        let fz = c.force[2];
        sx += c.point[0] * fz;
        sy += c.point[1] * fz;
        sz += c.point[2] * fz;
        w += fz;
    }
    (w > 1.0).then(|| [sx / w, sy / w, sz / w])
}

/// The same from the controller's planned point forces (kinematic runs have no simulator).
pub fn zmp_from_controller(contacts: &[osid_tasks::ContactForce]) -> Option<[f64; 3]> {
    let (mut sx, mut sy, mut sz, mut w) = (0.0, 0.0, 0.0, 0.0);
    for c in contacts {
        for (p, f) in c.points.iter().zip(c.forces.iter()) {
            sx += p.x * f.z;
            sy += p.y * f.z;
            sz += p.z * f.z;
            w += f.z;
        }
    }
    (w > 1.0).then(|| [sx / w, sy / w, sz / w])
}

/// Convex hull (counter-clockwise, Andrew's monotone chain) of the points projected on z = 0
/// (at most 64 points are used).
pub fn support_polygon(points: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    support_polygon_into(points.iter(), &mut out);
    out
}

/// [`support_polygon`] into a reused vector (no allocation once its capacity suffices, for up
/// to 64 points).
pub fn support_polygon_into<'a>(points: impl Iterator<Item = &'a Vector3<f64>>, out: &mut Vec<[f64; 3]>) {
    let mut buf = [Vector3::zeros(); 64];
    let mut n = 0;
    for p in points.take(64) {
        buf[n] = *p;
        n += 1;
    }
    out.clear();
    let mut p: [(f64, f64); 64] = [(0.0, 0.0); 64];
    for k in 0..n {
        p[k] = (buf[k].x, buf[k].y);
    }
    let p = &mut p[..n];
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut m = 0;
    for k in 0..p.len() {
        if m == 0 || (p[k].0 - p[m - 1].0).abs() > 1e-9 || (p[k].1 - p[m - 1].1).abs() > 1e-9 {
            p[m] = p[k];
            m += 1;
        }
    }
    let p = &p[..m];
    if m < 3 {
        out.extend(p.iter().map(|&(x, y)| [x, y, 0.0]));
        return;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut h = [(0.0, 0.0); 130];
    let mut len = 0;
    for &pt in p.iter() {
        while len >= 2 && cross(h[len - 2], h[len - 1], pt) <= 0.0 {
            len -= 1;
        }
        h[len] = pt;
        len += 1;
    }
    let lower = len + 1;
    for &pt in p.iter().rev().skip(1) {
        while len >= lower && cross(h[len - 2], h[len - 1], pt) <= 0.0 {
            len -= 1;
        }
        h[len] = pt;
        len += 1;
    }
    len -= 1;
    out.extend(h[..len].iter().map(|&(x, y)| [x, y, 0.0]));
}

/// Whether `p` (x, y) lies inside the convex polygon `poly` (counter-clockwise), with margin.
pub fn inside(poly: &[[f64; 3]], p: [f64; 2], margin: f64) -> bool {
    if poly.len() < 3 {
        return false;
    }
    (0..poly.len()).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let l = (ex * ex + ey * ey).sqrt().max(1e-12);
        (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / l >= margin
    })
}

/// Signed margin of `p` (x, y) inside the convex polygon `poly` (counter-clockwise): the smallest
/// signed distance to the lines of its edges, positive inside, negative outside (then its
/// magnitude is at most the distance to the polygon). `-inf` for fewer than 3 vertices.
pub fn signed_margin(poly: &[[f64; 3]], p: [f64; 2]) -> f64 {
    if poly.len() < 3 {
        return f64::NEG_INFINITY;
    }
    let mut m = f64::INFINITY;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let l = (ex * ex + ey * ey).sqrt().max(1e-12);
        m = m.min((ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / l);
    }
    m
}

pub fn heightfield_triangles(heights: &[Vec<f64>], size: (f64, f64)) -> cap::Shape {
    let ny = heights.len();
    let nx = heights.first().map(|r| r.len()).unwrap_or(0);
    let mut vertices = vec![];
    let mut triangles = vec![];
    if nx >= 2 && ny >= 2 {
        for (iy, row) in heights.iter().enumerate() {
            for (ix, h) in row.iter().enumerate() {
                let x = -0.5 * size.0 + size.0 * ix as f64 / (nx - 1) as f64;
                let y = -0.5 * size.1 + size.1 * iy as f64 / (ny - 1) as f64;
                vertices.push([x, y, *h]);
            }
        }
        for iy in 0..ny - 1 {
            for ix in 0..nx - 1 {
                let a = (iy * nx + ix) as u32;
                let (b, c, d) = (a + 1, a + nx as u32, a + nx as u32 + 1);
                triangles.push([a, b, d]);
                triangles.push([a, d, c]);
            }
        }
    }
    cap::Shape::Triangles { vertices, triangles }
}

pub fn convex_triangles(points: &[Vector3<f64>]) -> cap::Shape {
    let pts: Vec<parry3d_f64::math::Vector> = points.iter().map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z)).collect();
    let (v, t) = parry3d_f64::transformation::convex_hull(&pts);
    cap::Shape::Triangles { vertices: v.iter().map(|p| [p.x, p.y, p.z]).collect(), triangles: t }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn hull_of_two_rectangles() {
        let mut pts = vec![];
        for (cx, cy) in [(0.0, -0.1), (0.0, 0.1)] {
            for (dx, dy) in [(-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)] {
                pts.push(Vector3::new(cx + dx, cy + dy, 0.0));
            }
        }
        pts.push(Vector3::new(0.0, 0.0, 0.0)); // interior
        let h = support_polygon(&pts);
        assert_eq!(h.len(), 4, "{h:?}");
        assert!(inside(&h, [0.0, 0.0], 0.01));
        assert!(!inside(&h, [0.2, 0.0], 0.0));
        // Counter-clockwise: positive area.
        let a: f64 = (0..h.len()).map(|i| h[i][0] * h[(i + 1) % h.len()][1] - h[(i + 1) % h.len()][0] * h[i][1]).sum();
        assert!((0.5 * a - 0.2 * 0.3).abs() < 1e-12, "{a}");
    }
    #[test]
    fn signed_margin_inside_and_outside() {
        let sq = support_polygon(&[
            Vector3::new(-0.1, -0.1, 0.0),
            Vector3::new(0.1, -0.1, 0.0),
            Vector3::new(0.1, 0.1, 0.0),
            Vector3::new(-0.1, 0.1, 0.0),
        ]);
        assert!((signed_margin(&sq, [0.0, 0.0]) - 0.1).abs() < 1e-12);
        assert!((signed_margin(&sq, [0.07, 0.0]) - 0.03).abs() < 1e-12);
        assert!((signed_margin(&sq, [-0.15, 0.0]) + 0.05).abs() < 1e-12);
        assert_eq!(signed_margin(&sq[..2], [0.0, 0.0]), f64::NEG_INFINITY);
    }
    #[test]
    fn capture_point_at_rest_is_the_com() {
        let c = Vector3::new(0.1, 0.2, 0.8);
        assert_eq!(capture_point(&c, &Vector3::zeros(), 9.81), [0.1, 0.2, 0.0]);
        let xi = capture_point(&c, &Vector3::new(0.3, 0.0, 0.0), 9.81);
        assert!((xi[0] - (0.1 + 0.3 * (0.8f64 / 9.81).sqrt())).abs() < 1e-12);
    }
}
