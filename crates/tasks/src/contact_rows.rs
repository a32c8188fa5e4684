//! Per-tick contact quantities: motion-constraint rows `C q̈ = −d` (3.3), the force Jacobian
//! `J_f` (point Jacobians, 3 rows per point) and the force-constraint rows on the contact's own
//! forces: unilaterality (3.4) with the ramp cap, friction facets or the sliding equalities.
use crate::contact::{Contact, ContactGeometry, Friction, MotionFeedback};
use crate::task::ContactSlot;
use nalgebra::{DMatrix, Matrix3, Vector3};
use osid_rbd::{Data, Model, Motion, ReferenceFrame};

/// Margin added to the lower bound of every normal force (N).
pub const NORMAL_MARGIN: f64 = 1e-7;

/// Tangent basis `(t₁, t₂)` completing the unit normal `n`.
pub fn tangents(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let t1 = n.cross(&a).normalize();
    let t2 = n.cross(&t1);
    (t1, t2)
}

/// One contact's rows for the current state.
#[derive(Clone, Debug, Default)]
pub struct ContactRows {
    /// `C` (mc × nv) and `d` (mc): `C q̈ + d = 0`.
    pub c: DMatrix<f64>,
    pub d: Vec<f64>,
    /// `J_f` (3 np × nv): forces enter the dynamics as `J_fᵀ f`.
    pub jf: DMatrix<f64>,
    /// Force rows `lo ≤ A f ≤ hi` over this contact's forces (nrows × 3 np).
    pub af: DMatrix<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    pub slot: ContactSlot,
    j6: DMatrix<f64>,
    /// The frame's support dofs (the only nonzero columns of its Jacobian) and point offsets.
    cols: Vec<usize>,
    offs: Vec<Vector3<f64>>,
    /// `(cos, sin)` of the pyramid's generator angles and this tick's facet normals.
    trig: Vec<(f64, f64)>,
    facets: Vec<Vector3<f64>>,
    /// The frame's placement at the contact's first update (its addition): the reference of the
    /// contact-motion feedback.
    anchor: Option<(Vector3<f64>, Matrix3<f64>)>,
    /// An edge contact's two axes across the edge (`point_row`).
    edge: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// One motion row of a point or edge contact: a point's acceleration along a world axis, or the
/// body's angular acceleration about a world axis.
enum Row {
    Point(usize, Vector3<f64>),
    Tilt(Vector3<f64>),
}

/// The contact frame of this tick in world axes: its origin, the unit normal `n` and the tangents
/// `(t₁, t₂)` completing it.
struct Axes {
    origin: Vector3<f64>,
    rotation: Matrix3<f64>,
    n: Vector3<f64>,
    t1: Vector3<f64>,
    t2: Vector3<f64>,
}

impl ContactRows {
    /// Fills the rows of `contact` (frame `frame_id`), with the normal-force cap `cap`.
    /// Needs placements, velocities and bias accelerations in `data`. Allocation-free once sized.
    pub fn update(&mut self, model: &Model, data: &Data, contact: &Contact, frame_id: usize, cap: Option<f64>, offset: usize) {
        let axes = self.frame_axes(model, data, contact, frame_id);
        let (vel, acc) = self.frame_jacobian(model, data, frame_id);
        self.point_jacobians();
        self.motion_rows(contact, &axes, &vel, &acc);
        if let Some(fb) = contact.motion_feedback {
            self.motion_feedback(contact, &axes, &vel, fb);
        }
        self.friction_facets(contact, &axes);
        self.force_rows(contact, &axes, cap);
        self.write_slot(contact, &axes, offset);
    }

    /// The frame's axes and the contact points' offsets from its origin (world axes).
    fn frame_axes(&mut self, model: &Model, data: &Data, contact: &Contact, frame_id: usize) -> Axes {
        let omf = osid_rbd::frame_placement(model, data, frame_id);
        let r = omf.rotation;
        let n = (r * contact.normal).normalize();
        let (t1, t2) = tangents(&n);
        self.offs.clear();
        match &contact.geometry {
            ContactGeometry::Point => self.offs.push(Vector3::zeros()),
            ContactGeometry::Planar { points } => self.offs.extend(points.iter().map(|p| r * p)),
        }
        Axes { origin: omf.translation, rotation: r, n, t1, t2 }
    }

    /// The frame's 6 × nv Jacobian (local-world-aligned), its support columns, and its velocity
    /// and classical acceleration at `q̈ = 0`.
    fn frame_jacobian(&mut self, model: &Model, data: &Data, frame_id: usize) -> (Motion, Motion) {
        let nv = model.nv;
        self.cols.clear();
        for &j in &model.supports[model.frames[frame_id].parent_joint] {
            self.cols.extend(model.idx_v[j]..model.idx_v[j] + model.nvs[j]);
        }
        if self.j6.nrows() != 6 || self.j6.ncols() != nv {
            self.j6 = DMatrix::zeros(6, nv);
        }
        osid_rbd::frame_jacobian_into(model, data, frame_id, ReferenceFrame::LocalWorldAligned, self.j6.as_view_mut());
        let vel = osid_rbd::frame_velocity(model, data, frame_id, ReferenceFrame::LocalWorldAligned);
        let acc = osid_rbd::frame_classical_acceleration(model, data, frame_id, ReferenceFrame::LocalWorldAligned);
        (vel, acc)
    }

    /// Point Jacobians `J_k = J_v − [p_k]× J_ω` (LWA), on the support columns only: `J_f`.
    fn point_jacobians(&mut self) {
        let np = self.offs.len();
        resize(&mut self.jf, 3 * np, self.j6.ncols());
        for (k, p) in self.offs.iter().enumerate() {
            for &col in &self.cols {
                let w = Vector3::new(self.j6[(3, col)], self.j6[(4, col)], self.j6[(5, col)]);
                let lin = Vector3::new(self.j6[(0, col)], self.j6[(1, col)], self.j6[(2, col)]) + w.cross(p);
                for a in 0..3 {
                    self.jf[(3 * k + a, col)] = lin[a];
                }
            }
        }
    }

    /// The motion rows `C q̈ + d = 0` (3.3): for a sliding contact the normal translation and the
    /// tangential rotations; for a planar contact of full rank the frame's six rows; otherwise
    /// the point accelerations.
    fn motion_rows(&mut self, contact: &Contact, axes: &Axes, vel: &Motion, acc: &Motion) {
        let nv = self.j6.ncols();
        let Axes { n, t1, t2, .. } = axes;
        let mc = contact.motion_rows();
        self.edge_axes(contact);
        resize(&mut self.c, mc, nv);
        self.d.resize(mc, 0.0);
        if contact.sliding {
            for col in 0..nv {
                let jv = Vector3::new(self.j6[(0, col)], self.j6[(1, col)], self.j6[(2, col)]);
                let jw = Vector3::new(self.j6[(3, col)], self.j6[(4, col)], self.j6[(5, col)]);
                self.c[(0, col)] = n.dot(&jv);
                self.c[(1, col)] = t1.dot(&jw);
                self.c[(2, col)] = t2.dot(&jw);
            }
            self.d[0] = n.dot(&acc.linear);
            self.d[1] = t1.dot(&acc.angular);
            self.d[2] = t2.dot(&acc.angular);
        } else if contact.frame_rows() {
            self.c.as_mut_slice().copy_from_slice(self.j6.as_slice());
            for a in 0..3 {
                self.d[a] = acc.linear[a];
                self.d[3 + a] = acc.angular[a];
            }
        } else {
            // Exact classical acceleration of a body point at q̈ = 0: a_o + α × p + ω × (ω × p).
            let point_drift = |p: &Vector3<f64>| acc.linear + acc.angular.cross(p) + vel.angular.cross(&vel.angular.cross(p));
            for r in 0..mc {
                match self.point_row(r) {
                    Row::Point(k, axis) => {
                        for col in 0..nv {
                            let j = Vector3::new(self.jf[(3 * k, col)], self.jf[(3 * k + 1, col)], self.jf[(3 * k + 2, col)]);
                            self.c[(r, col)] = axis.dot(&j);
                        }
                        self.d[r] = axis.dot(&point_drift(&self.offs[k]));
                    }
                    Row::Tilt(axis) => {
                        for col in 0..nv {
                            let jw = Vector3::new(self.j6[(3, col)], self.j6[(4, col)], self.j6[(5, col)]);
                            self.c[(r, col)] = axis.dot(&jw);
                        }
                        self.d[r] = axis.dot(&acc.angular);
                    }
                }
            }
        }
    }

    /// Row `r` of the point rows: three per point (world axes), or for an edge
    /// ([`Contact::is_edge`]) the first point's three and the body's angular acceleration about
    /// the two axes across the edge (the edge's rows of `X J_o` (3.48), in the frame
    /// Jacobian's own scale, as the six rows of a full-rank contact are).
    fn point_row(&self, r: usize) -> Row {
        match self.edge {
            Some((e1, e2)) if r >= 3 => Row::Tilt(if r == 3 { e1 } else { e2 }),
            _ => Row::Point(r / 3, Vector3::ith(r % 3, 1.0)),
        }
    }

    /// For an edge contact, two unit axes across the edge (its direction: the farthest point
    /// from the first).
    fn edge_axes(&mut self, contact: &Contact) {
        self.edge = None;
        if contact.is_edge() {
            let p0 = self.offs[0];
            let far = self.offs.iter().map(|p| p - p0).max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap_or_else(Vector3::x);
            let (e1, e2) = tangents(&far.normalize());
            self.edge = Some((e1, e2));
        }
    }

    /// Contact-motion feedback: adds `K_p e + K_d C q̇` to `d`, `e` the drift of the rows' points
    /// (or of the frame: its position and rotation vector `log(R R₀ᵀ)`, world axes) from the
    /// anchor placement `(p₀, R₀)` of the contact's first update.
    fn motion_feedback(&mut self, contact: &Contact, axes: &Axes, vel: &Motion, fb: MotionFeedback) {
        let (p0, r0) = *self.anchor.get_or_insert((axes.origin, axes.rotation));
        let MotionFeedback { kp, kd } = fb;
        let dp = axes.origin - p0;
        let rot = osid_rbd::spatial::log3(&(axes.rotation * r0.transpose()));
        if contact.sliding {
            self.d[0] += axes.n.dot(&(kp * dp + kd * vel.linear));
            self.d[1] += axes.t1.dot(&(kp * rot + kd * vel.angular));
            self.d[2] += axes.t2.dot(&(kp * rot + kd * vel.angular));
        } else if contact.frame_rows() {
            for a in 0..3 {
                self.d[a] += kp * dp[a] + kd * vel.linear[a];
                self.d[3 + a] += kp * rot[a] + kd * vel.angular[a];
            }
        } else {
            // A point's drift: its position now less where the anchor placement puts it.
            let back = r0 * axes.rotation.transpose();
            for r in 0..self.d.len() {
                self.d[r] += match self.point_row(r) {
                    Row::Point(k, axis) => {
                        let p = &self.offs[k];
                        let e = dp + p - back * p;
                        let v = vel.linear + vel.angular.cross(p);
                        axis.dot(&(kp * e + kd * v))
                    }
                    Row::Tilt(axis) => axis.dot(&(kp * rot + kd * vel.angular)),
                };
            }
        }
    }

    /// The friction pyramid's facet normals (the same for every point of the contact); the
    /// generator angles are cached.
    fn friction_facets(&mut self, contact: &Contact, axes: &Axes) {
        let Axes { n, t1, t2, .. } = *axes;
        self.facets.clear();
        if let (false, Friction::Pyramid { mu, generators: g }) = (contact.sliding, contact.friction) {
            if self.trig.len() != g + 1 {
                self.trig.clear();
                self.trig.extend((0..=g).map(|j| {
                    let th = std::f64::consts::TAU * (j as f64) / (g as f64);
                    (th.cos(), th.sin())
                }));
            }
            let generator = |j: usize| {
                let (c, s) = self.trig[j];
                (t1 * c + t2 * s) * mu + n
            };
            for j in 0..g {
                let facet = generator(j).cross(&generator(j + 1)).normalize();
                self.facets.push(facet);
            }
        }
    }

    /// The force rows `lo ≤ A f ≤ hi` on the contact's own forces: per point, unilaterality (3.4)
    /// with the ramp cap `cap`, then the friction facets or the tangential equalities.
    fn force_rows(&mut self, contact: &Contact, axes: &Axes, cap: Option<f64>) {
        let np = self.offs.len();
        let per = contact.force_rows() / np;
        resize(&mut self.af, per * np, 3 * np);
        self.lo.resize(per * np, 0.0);
        self.hi.resize(per * np, 0.0);
        let maxn = match cap {
            Some(c) => c.min(contact.max_normal),
            None => contact.max_normal,
        };
        // A margin of 1e-7 N on the unilateral bound keeps every normal force ≥ 0 although the
        // solver accepts inactive rows within its relative feasibility tolerance.
        let minn = contact.min_normal.max(NORMAL_MARGIN.min(0.5 * maxn)).min(maxn);
        let zero_cap = maxn == 0.0 && per >= 3 && matches!(contact.friction, Friction::Pyramid { .. });
        for k in 0..np {
            let row0 = per * k;
            for a in 0..3 {
                self.af[(row0, 3 * k + a)] = axes.n[a];
            }
            self.lo[row0] = minn;
            self.hi[row0] = maxn;
            if contact.sliding || zero_cap {
                self.tangential_equalities(axes, k, row0, per);
            } else if let Friction::Pyramid { generators: g, .. } = contact.friction {
                for j in 0..g {
                    let facet = self.facets[j];
                    for a in 0..3 {
                        self.af[(row0 + 1 + j, 3 * k + a)] = facet[a];
                    }
                    self.lo[row0 + 1 + j] = 0.0;
                    self.hi[row0 + 1 + j] = f64::INFINITY;
                }
            }
        }
    }

    /// Point `k`'s rows after its normal row (from `row0`, `per` rows per point) as
    /// `t₁·f = t₂·f = 0`, the others free.
    ///
    /// Sliding: no tangential force. Zero cap (the first tick of a ramp in, the last of a ramp
    /// out): with `n·f = 0` the point's force is zero. Written as the three equalities, not as the
    /// g facets meeting at the apex: at the apex every facet is active and any g of them span the
    /// same cone, so the active set swaps them at zero step length (degenerate pivots, two
    /// iterations each) without progress. The other facet rows are empty (free).
    fn tangential_equalities(&mut self, axes: &Axes, k: usize, row0: usize, per: usize) {
        for a in 0..3 {
            self.af[(row0 + 1, 3 * k + a)] = axes.t1[a];
            self.af[(row0 + 2, 3 * k + a)] = axes.t2[a];
        }
        for j in 1..3 {
            self.lo[row0 + j] = 0.0;
            self.hi[row0 + j] = 0.0;
        }
        for j in 3..per {
            self.lo[row0 + j] = f64::NEG_INFINITY;
            self.hi[row0 + j] = f64::INFINITY;
        }
    }

    /// The contact's slot in the force layout handed to force tasks (storage reused).
    fn write_slot(&mut self, contact: &Contact, axes: &Axes, offset: usize) {
        let slot = &mut self.slot;
        if slot.name != contact.name {
            slot.name.clone_from(&contact.name);
        }
        slot.offset = offset;
        slot.num_points = self.offs.len();
        slot.points.clear();
        slot.points.extend(self.offs.iter().map(|p| axes.origin + p));
        slot.normal = axes.n;
        slot.t1 = axes.t1;
        slot.t2 = axes.t2;
    }
}

fn resize(m: &mut DMatrix<f64>, r: usize, c: usize) {
    if m.nrows() != r || m.ncols() != c {
        *m = DMatrix::zeros(r, c);
    } else {
        m.as_mut_slice().fill(0.0);
    }
}
