//! Self-collision avoidance: an inequality on `q̈` keeping the robot's links apart — the
//! distance constraints of the thesis's task inequalities (§3.4, bounds `ë* ∈ [lo, hi]` on a task
//! function) applied to the distance between two of the robot's collision shapes.
//!
//! For a pair of shapes `a`, `b` at distance `d` (closest points `p_a`, `p_b`, unit normal
//! `n = (p_b − p_a) / d`), the distance's rate and acceleration are, with the points fixed on
//! their links and `n` frozen over the tick,
//!
//! ```text
//! ḋ = nᵀ (J_b(p_b) − J_a(p_a)) q̇,    d̈ = nᵀ (J_b − J_a) q̈ + nᵀ (J̇_b q̇ − J̇_a q̇)
//! ```
//!
//! and the row is the damped bound `d̈ ≥ −k_p (d − d_s) − k_d ḋ` (`d_s` the safety distance,
//! `k_d = 2 ζ √k_p`): the distance cannot close below `d_s` faster than a damped spring lets it.
//! Critically damped (ζ = 1, the default) it does not cross `d_s` from the influence distance
//! `d_i` at approach speeds below `√k_p (d_i − d_s)` (1.8 m/s with the defaults; the hands of
//! CMU 02_05's strikes meet at 1.3 m/s). An overdamped bound
//! (ζ > 1) holds faster approaches, up to `√k_p (ζ + √(ζ² − 1)) (d_i − d_s)`, but multiplies a
//! plant's velocity noise into the asked acceleration: at ζ = 2 the MuJoCo runs of 02_05
//! diverged. The rows are the points of each pair's contact manifold within the influence
//! distance `d_i` (face against face gives up to eight points for two boxes, so that the bound holds
//! the faces' corners and not one witness point among many); at most
//! [`SelfCollision::max_rows`] points, the closest, are bounded each tick and the other rows are free (a fixed row count; the
//! manifolds and the point list are reused, so a tick allocates nothing once they have grown).
//! The normal's rotation and the points' sliding (terms quadratic in `q̇`) are neglected. Shapes
//! that stay close all along, such as the legs of a robot standing on both feet, spend the rows
//! (hrp2c's standing legs fill 48 of them within 10 cm): [`SelfCollision::exclude`] leaves them
//! out (in CMU 02_05, with the legs' pairs in, the arms' points fell beyond the 48 rows and a
//! hand touched a finger in MuJoCo; with them out, no link touched another).
//!
//! The pairs: every two collision shapes whose links are more than `hops` joints apart along the
//! tree (the links on either side of a multi-axis hip, shoulder or wrist have no clearance
//! modelled) and are farther than `d_s` apart at the start configuration.
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use nalgebra::Vector3;
use osid_rbd::{Data, GeometryRole, Model, SE3};
use parry3d_f64::math::{Matrix, Pose, Rotation, Vector};
use parry3d_f64::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d_f64::shape::SharedShape;

/// A collision shape on a link: its joint, its placement in the joint frame, the shape, and the
/// radius of a sphere about its placement's origin that holds it (the broad phase).
struct LinkShape {
    joint: usize,
    placement: SE3,
    shape: SharedShape,
    radius: f64,
    link: String,
}

/// Two shapes that may collide, and their contact manifold (reused from tick to tick).
/// Points a contact manifold between two convex primitives holds at most, in practice (a box's
/// face on a box's face: eight); room is reserved for them.
const MANIFOLD_POINTS: usize = 8;

struct Pair {
    a: usize,
    b: usize,
    manifold: ContactManifold<(), ()>,
}

/// A bounded point of a tick: its pair, distance, the witness points (world) and the normal.
#[derive(Clone, Copy)]
struct Near {
    pair: usize,
    d: f64,
    pa: Vector3<f64>,
    pb: Vector3<f64>,
    n: Vector3<f64>,
}

pub struct SelfCollision {
    name: String,
    /// Safety distance `d_s` (m).
    pub min_distance: f64,
    /// Influence distance `d_i` (m): farther pairs are not bounded.
    pub influence: f64,
    /// Stiffness `k_p` (1/s²).
    pub kp: f64,
    /// Damping ratio ζ: `k_d = 2 ζ √k_p`.
    pub damping_ratio: f64,
    /// Pairs bounded per tick at most (the closest).
    pub max_rows: usize,
    shapes: Vec<LinkShape>,
    pairs: Vec<Pair>,
    near: Vec<Near>,
    /// The least distance of the last tick (for the task's error): `[d_min]`.
    err: Vec<f64>,
}

/// The shape of a primitive collision geometry and the extra rotation from the URDF's axes to
/// parry's; meshes are refused.
fn primitive(g: &osid_rbd::Geometry) -> Result<(SharedShape, SE3, f64), TaskError> {
    use osid_rbd::Shape;
    let id = SE3::identity();
    Ok(match &g.shape {
        Shape::Box { size } => (SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z), id, 0.5 * size.norm()),
        Shape::Sphere { radius } => (SharedShape::ball(*radius), id, *radius),
        Shape::Cylinder { radius, length } => {
            // parry's cylinder axis is local y, URDF's is z: rotate by +90° about x.
            let r = osid_rbd::spatial::rpy_to_matrix(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
            (SharedShape::cylinder(0.5 * length, *radius), SE3::new(r, Vector3::zeros()), radius.hypot(0.5 * length))
        }
        Shape::Capsule { radius, length } => (SharedShape::capsule_z(0.5 * length, *radius), id, radius + 0.5 * length),
        Shape::Mesh { uri, .. } => {
            return Err(TaskError::InvalidTask {
                task: "self_collision".into(),
                reason: format!("link `{}`: mesh collision geometry ({uri}) is not supported; give the link primitive shapes", g.link),
            });
        }
    })
}

fn pose(m: &SE3) -> Pose {
    let r = &m.rotation;
    let col = |k: usize| Vector::new(r[(0, k)], r[(1, k)], r[(2, k)]);
    let mat = Matrix::from_cols(col(0), col(1), col(2));
    Pose::from_parts(Vector::new(m.translation.x, m.translation.y, m.translation.z), Rotation::from_mat3(&mat).normalize())
}

fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Whether joints `a` and `b` are at most `hops` joints apart along the tree.
fn near_in_tree(model: &Model, a: usize, b: usize, hops: usize) -> bool {
    let up = |mut j: usize, k: usize| {
        for _ in 0..k {
            if j == 0 {
                break;
            }
            j = model.parents[j];
        }
        j
    };
    (0..=hops).any(|k| up(a, k) == b || up(b, k) == a)
}

impl SelfCollision {
    /// The task over `model`'s collision shapes: the pairs more than `hops` joints apart and
    /// farther than `min_distance` apart at `q0`.
    pub fn new(name: &str, model: &Model, q0: &[f64], hops: usize, min_distance: f64, influence: f64) -> Result<SelfCollision, TaskError> {
        let mut shapes = Vec::new();
        for g in model.geometries.iter().filter(|g| g.role == GeometryRole::Collision) {
            let (shape, extra, radius) = primitive(g).map_err(|e| match e {
                TaskError::InvalidTask { reason, .. } => TaskError::InvalidTask { task: name.into(), reason },
                e => e,
            })?;
            let placement = g.placement * extra;
            shapes.push(LinkShape { joint: g.parent_joint, radius, placement, shape, link: g.link.clone() });
        }
        let mut t = SelfCollision { name: name.into(), min_distance, influence, kp: 400.0, damping_ratio: 1.0, max_rows: 48, shapes, pairs: Vec::new(), near: Vec::new(), err: vec![f64::INFINITY] };
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(model, &mut data, q0)?;
        for a in 0..t.shapes.len() {
            for b in a + 1..t.shapes.len() {
                let (ja, jb) = (t.shapes[a].joint, t.shapes[b].joint);
                if ja != jb && !near_in_tree(model, ja, jb, hops) {
                    // Room for a box–box manifold's points, so that a pair coming near later
                    // does not allocate on the tick.
                    let mut manifold = ContactManifold::new();
                    manifold.points.reserve(MANIFOLD_POINTS);
                    t.pairs.push(Pair { a, b, manifold });
                }
            }
        }
        // The pairs that touch (closer than `min_distance`) at the start are left out.
        t.find_near(&data, usize::MAX);
        let touching: Vec<usize> = t.near.iter().filter(|n| n.d <= min_distance).map(|n| n.pair).collect();
        let mut k = 0;
        t.pairs.retain(|_| {
            k += 1;
            !touching.contains(&(k - 1))
        });
        t.near.clear();
        t.near.reserve(MANIFOLD_POINTS * t.pairs.len());
        Ok(t)
    }

    /// Leaves out the pairs of a link matching `a` with a link matching `b` (a link name, or a
    /// prefix followed by `*`), e.g. `("LLEG_*", "RLEG_*")` for two feet that stand as
    /// contacts; returns how many pairs were left out.
    pub fn exclude(&mut self, a: &str, b: &str) -> usize {
        let matches = |pat: &str, link: &str| match pat.strip_suffix('*') {
            Some(pre) => link.starts_with(pre),
            None => link == pat,
        };
        let before = self.pairs.len();
        let shapes = &self.shapes;
        self.pairs.retain(|p| {
            let (la, lb) = (shapes[p.a].link.as_str(), shapes[p.b].link.as_str());
            !((matches(a, la) && matches(b, lb)) || (matches(a, lb) && matches(b, la)))
        });
        before - self.pairs.len()
    }

    /// The pairs bounded when near, as link names.
    pub fn pairs(&self) -> impl Iterator<Item = (&str, &str)> {
        self.pairs.iter().map(|p| (self.shapes[p.a].link.as_str(), self.shapes[p.b].link.as_str()))
    }

    /// The pairs bounded at the last tick, closest first: link names and distance.
    pub fn near(&self) -> impl Iterator<Item = (&str, &str, f64)> {
        self.near.iter().map(|n| {
            let p = &self.pairs[n.pair];
            (self.shapes[p.a].link.as_str(), self.shapes[p.b].link.as_str(), n.d)
        })
    }

    /// Pair `k`'s contact manifold at `data`'s placements, within the influence distance: its
    /// points (signed distance, negative when penetrating; the witness points and the normal from
    /// `a` to `b`, world) are appended to `near`.
    fn manifold(&mut self, data: &Data, k: usize) {
        let pair = &mut self.pairs[k];
        let (a, b) = (&self.shapes[pair.a], &self.shapes[pair.b]);
        let (ia, ib) = (pose(&(data.oMi[a.joint] * a.placement)), pose(&(data.oMi[b.joint] * b.placement)));
        let pos12 = ia.inv_mul(&ib);
        // Last tick's points would be cloned by the query (to carry contact data over, which
        // this task does not use): cleared, the query allocates nothing.
        pair.manifold.points.clear();
        if DefaultQueryDispatcher.contact_manifold_convex_convex(&pos12, a.shape.as_ref(), b.shape.as_ref(), None, None, self.influence, &mut pair.manifold).is_err() {
            return;
        }
        let n = to_na(ia.rotation * pair.manifold.local_n1);
        for p in pair.manifold.points.iter().filter(|p| p.dist < self.influence) {
            let (pa, pb) = (to_na(ia.transform_point(p.local_p1)), to_na(ib.transform_point(p.local_p2)));
            self.near.push(Near { pair: k, d: p.dist, pa, pb, n });
        }
    }

    /// The point `p` (world) fixed on joint `joint`'s link: its velocity and its acceleration at
    /// `q̈ = 0` (world axes), from the joint's LOCAL spatial velocity and bias acceleration.
    fn point_motion(data: &Data, joint: usize, p: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let m = &data.oMi[joint];
        let r = m.rotation.transpose() * (p - m.translation);
        let (v, a) = (&data.v[joint], &data.a[joint]);
        let vp = v.linear + v.angular.cross(&r);
        let ap = a.linear + a.angular.cross(&r) + v.angular.cross(&vp);
        (m.rotation * vp, m.rotation * ap)
    }

    /// Adds `sign · nᵀ J(p)` of the point `p` on `joint`'s link to `row` (the columns of the
    /// joints supporting it).
    fn add_row(model: &Model, data: &Data, joint: usize, p: &Vector3<f64>, n: &Vector3<f64>, sign: f64, rows: &mut TaskRows, i: usize) {
        let pxn = p.cross(n);
        for &j in &model.supports[joint] {
            let iv = model.idx_v[j];
            for k in 0..model.nvs[j] {
                let w = model.joints[j].world_subspace_col(&data.oMi[j], k);
                rows.a[(i, iv + k)] += sign * (n.dot(&w.linear) + pxn.dot(&w.angular));
            }
        }
    }

    /// The near points of this tick, closest first, at most `max_rows`.
    fn find_near(&mut self, data: &Data, max_rows: usize) {
        self.near.clear();
        for k in 0..self.pairs.len() {
            let (a, b) = (&self.shapes[self.pairs[k].a], &self.shapes[self.pairs[k].b]);
            let (ca, cb) = (data.oMi[a.joint] * a.placement, data.oMi[b.joint] * b.placement);
            if (ca.translation - cb.translation).norm() - a.radius - b.radius <= self.influence {
                self.manifold(data, k);
            }
        }
        self.near.sort_unstable_by(|x, y| x.d.total_cmp(&y.d));
        self.near.truncate(max_rows);
    }
}

impl Task for SelfCollision {
    fn name(&self) -> &str {
        &self.name
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        self.find_near(ctx.data, self.max_rows);
        rows.reset(self.max_rows, ctx.model.nv);
        rows.lo.fill(f64::NEG_INFINITY);
        rows.hi.fill(f64::INFINITY);
        let kd = 2.0 * self.damping_ratio * self.kp.sqrt();
        self.err[0] = self.near.first().map_or(f64::INFINITY, |n| n.d);
        for (row, near) in self.near.iter().enumerate() {
            let pair = &self.pairs[near.pair];
            let (ja, jb) = (self.shapes[pair.a].joint, self.shapes[pair.b].joint);
            Self::add_row(ctx.model, ctx.data, jb, &near.pb, &near.n, 1.0, rows, row);
            Self::add_row(ctx.model, ctx.data, ja, &near.pa, &near.n, -1.0, rows, row);
            let (va, aa) = Self::point_motion(ctx.data, ja, &near.pa);
            let (vb, ab) = Self::point_motion(ctx.data, jb, &near.pb);
            let dd = near.n.dot(&(vb - va));
            let drift = near.n.dot(&(ab - aa));
            rows.lo[row] = -self.kp * (near.d - self.min_distance) - kd * dd - drift;
        }
        Ok(())
    }
    /// The velocity form: `nᵀ(J_b − J_a) q̇ ≥ −rate (d − d_s)`.
    fn compute_velocity(&mut self, ctx: &TaskContext<'_>, rate: f64, rows: &mut TaskRows) -> Result<(), TaskError> {
        self.find_near(ctx.data, self.max_rows);
        rows.reset(self.max_rows, ctx.model.nv);
        rows.lo.fill(f64::NEG_INFINITY);
        rows.hi.fill(f64::INFINITY);
        self.err[0] = self.near.first().map_or(f64::INFINITY, |n| n.d);
        for (row, near) in self.near.iter().enumerate() {
            let pair = &self.pairs[near.pair];
            Self::add_row(ctx.model, ctx.data, self.shapes[pair.b].joint, &near.pb, &near.n, 1.0, rows, row);
            Self::add_row(ctx.model, ctx.data, self.shapes[pair.a].joint, &near.pa, &near.n, -1.0, rows, row);
            rows.lo[row] = -rate * (near.d - self.min_distance);
        }
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
}
