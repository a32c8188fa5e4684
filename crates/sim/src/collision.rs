//! Collision detection with parry (`parry3d-f64`): robot collision shapes from the URDF
//! (box, sphere, cylinder, capsule, convex hull of a mesh) against the static environment
//! (half-space, box, sphere, heightfield, triangle mesh, convex mesh).
//!
//! For every (robot shape, environment object) pair whose bounding volumes are within the
//! prediction margin `δ`, parry's persistent contact-manifold query gives points `p₁` on the
//! robot surface, the normal `n₁` out of the robot shape and the signed distance `φ`
//! (`φ < 0`: penetration). We report
//! ```text
//! point  = p₁ (world, on the robot),   normal n = −n₁ (from the environment into the robot),
//! gap    = φ,                          kept if φ ≤ δ (speculative contacts for φ > 0).
//! ```
//! Manifolds against heightfields and triangle meshes come one per triangle; points closer than
//! 1 mm to an already kept point of the same pair (with a normal within ~8°) are merged.
//! Self-collision between bodies of the same robot is not detected (all robot–robot pairs are
//! skipped; the URDF's adjacent links overlap by design).
use crate::error::{Result, SimError};
use crate::mesh_io;
use crate::scene::{EnvShape, Scene};
use nalgebra::Vector3;
use osid_rbd::{Data, GeometryRole, Model, SE3, Shape};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Matrix, Pose, Rotation, Vector};
use parry3d_f64::query::{ContactManifold, ContactManifoldsWorkspace, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d_f64::shape::SharedShape;

pub type Vec3 = Vector3<f64>;

/// Converts an osid placement to a parry pose.
pub fn se3_to_pose(m: &SE3) -> Pose {
    let r = &m.rotation;
    let mat = Matrix::from_cols(
        Vector::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]),
        Vector::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]),
        Vector::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]),
    );
    Pose::from_parts(Vector::new(m.translation.x, m.translation.y, m.translation.z), Rotation::from_mat3(&mat).normalize())
}

#[inline]
pub(crate) fn to_na(v: Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}
#[inline]
pub(crate) fn to_glam(v: &Vec3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A robot collision shape attached to a joint.
#[derive(Clone)]
pub struct RobotShape {
    /// Index in `model.geometries`.
    pub geometry: usize,
    pub name: String,
    /// URDF link the geometry came from.
    pub link: String,
    /// Joint (body) it moves with.
    pub joint: usize,
    pub shape: SharedShape,
    /// `jointMshape` (the URDF placement, plus the z→y axis change of cylinders).
    pub local: SE3,
    /// Bounding sphere in the shape frame.
    pub center: Vec3,
    pub radius: f64,
}

/// An environment object as a parry shape.
#[derive(Clone)]
pub struct EnvCollider {
    pub name: String,
    pub shape: SharedShape,
    pub pose: Pose,
    pub aabb: Aabb,
    /// `(n, offset)` for half-spaces (fast culling).
    pub plane: Option<(Vec3, f64)>,
    pub friction: f64,
}

/// One contact candidate.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactPoint {
    /// Index into [`CollisionWorld::robot`].
    pub shape: usize,
    /// Index into [`CollisionWorld::env`] (= the scene object).
    pub object: usize,
    /// Joint (body) of the robot shape.
    pub joint: usize,
    /// World point on the robot surface.
    pub point: Vec3,
    /// Unit normal, from the environment into the robot (direction of the normal force).
    pub normal: Vec3,
    /// Signed distance (negative: penetration depth).
    pub gap: f64,
    pub friction: f64,
    /// The point in the joint frame (to match contacts across steps for warm starting).
    pub local_point: Vec3,
}

struct PairCache {
    manifolds: Vec<ContactManifold<(), ()>>,
    workspace: Option<ContactManifoldsWorkspace>,
}

/// Robot shapes, environment colliders and the per-pair manifold caches.
pub struct CollisionWorld {
    pub robot: Vec<RobotShape>,
    pub env: Vec<EnvCollider>,
    caches: Vec<PairCache>,
    /// Prediction margin δ (m).
    pub margin: f64,
}

/// Builds the parry shape of a URDF geometry; returns (shape, extra local rotation).
pub fn robot_shape(model: &Model, g: &osid_rbd::Geometry) -> Result<(SharedShape, SE3)> {
    let id = SE3::identity();
    Ok(match &g.shape {
        Shape::Box { size } => (SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z), id),
        Shape::Sphere { radius } => (SharedShape::ball(*radius), id),
        Shape::Cylinder { radius, length } => {
            // parry's cylinder axis is local y, URDF's is z: rotate by +90° about x (y → z).
            let r = osid_rbd::spatial::rpy_to_matrix(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
            (SharedShape::cylinder(0.5 * length, *radius), SE3 { rotation: r, translation: Vec3::zeros() })
        }
        Shape::Capsule { radius, length } => (SharedShape::capsule_z(0.5 * length, *radius), id),
        Shape::Mesh { uri, path, scale } => {
            let p = path.as_ref().filter(|p| p.is_file()).ok_or_else(|| SimError::MissingMesh {
                what: format!("geometry '{}' of link '{}' in '{}'", g.name, g.link, model.name),
                path: path.as_ref().map(|p| p.display().to_string()).unwrap_or_else(|| uri.clone()),
            })?;
            let m = mesh_io::load_mesh(p)?;
            let pts: Vec<Vector> = m.vertices.iter().map(|v| to_glam(&v.component_mul(scale))).collect();
            let s = SharedShape::convex_hull(&pts).ok_or_else(|| SimError::BadMesh {
                path: p.display().to_string(),
                reason: "convex hull failed (degenerate mesh?)".into(),
            })?;
            (s, id)
        }
    })
}

/// Builds the parry shape of an environment object.
pub fn env_shape(name: &str, shape: &EnvShape) -> Result<(SharedShape, SE3)> {
    let id = SE3::identity();
    let bad = |r: &str| SimError::InvalidObject { object: name.to_string(), reason: r.to_string() };
    Ok(match shape {
        EnvShape::Plane { normal, offset } => {
            (SharedShape::halfspace(to_glam(normal)), SE3 { rotation: nalgebra::Matrix3::identity(), translation: normal * *offset })
        }
        EnvShape::Box { size } => (SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z), id),
        EnvShape::Sphere { radius } => (SharedShape::ball(*radius), id),
        EnvShape::Heightfield { heights, size } => {
            // parry heightfields are y-up with rows along local z and columns along local x.
            // Rotating by +90° about x maps local y → world z and local z → world −y, so parry row
            // i is the user's row (ny − 1 − i).
            let ny = heights.len();
            let nx = heights[0].len();
            let mut flat = vec![0.0; nx * ny];
            for i in 0..ny {
                for j in 0..nx {
                    flat[i + j * ny] = heights[ny - 1 - i][j];
                }
            }
            let hf = SharedShape::heightfield(parry3d_f64::utils::Array2::new(ny, nx, flat), Vector::new(size.0, 1.0, size.1));
            let r = osid_rbd::spatial::rpy_to_matrix(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
            (hf, SE3 { rotation: r, translation: Vec3::zeros() })
        }
        EnvShape::TriMesh { vertices, triangles } => {
            let v: Vec<Vector> = vertices.iter().map(to_glam).collect();
            let tm = SharedShape::trimesh(v, triangles.clone()).map_err(|e| bad(&format!("triangle mesh: {e:?}")))?;
            (tm, id)
        }
        EnvShape::Convex { points } => {
            let v: Vec<Vector> = points.iter().map(to_glam).collect();
            (SharedShape::convex_hull(&v).ok_or_else(|| bad("convex hull failed"))?, id)
        }
    })
}

impl CollisionWorld {
    /// Collects the collision geometry of `model` and the objects of `scene`.
    pub fn new(model: &Model, scene: &Scene, margin: f64) -> Result<CollisionWorld> {
        let mut robot = Vec::new();
        for (k, g) in model.geometries.iter().enumerate() {
            if g.role != GeometryRole::Collision || g.parent_joint == 0 {
                continue;
            }
            let (shape, extra) = robot_shape(model, g)?;
            let bs = shape.compute_local_bounding_sphere();
            robot.push(RobotShape {
                geometry: k,
                name: g.name.clone(),
                link: g.link.clone(),
                joint: g.parent_joint,
                shape,
                local: g.placement * extra,
                center: to_na(bs.center),
                radius: bs.radius,
            });
        }
        let mut env = Vec::new();
        for o in &scene.objects {
            let (shape, extra) = env_shape(&o.name, &o.shape)?;
            let pose = se3_to_pose(&(o.pose * extra));
            let aabb = shape.compute_aabb(&pose);
            let plane = match &o.shape {
                EnvShape::Plane { normal, offset } => Some((*normal, *offset)),
                _ => None,
            };
            env.push(EnvCollider { name: o.name.clone(), shape, pose, aabb, plane, friction: o.friction });
        }
        let caches = (0..robot.len() * env.len()).map(|_| PairCache { manifolds: Vec::new(), workspace: None }).collect();
        Ok(CollisionWorld { robot, env, caches, margin })
    }

    /// World placement of robot shape `s` (needs `data.oMi`).
    pub fn shape_placement(&self, data: &Data, s: usize) -> SE3 {
        let r = &self.robot[s];
        data.oMi[r.joint] * r.local
    }

    /// All contact candidates at the current placements (`data.oMi`), appended to `out`.
    pub fn detect(&mut self, data: &Data, out: &mut Vec<ContactPoint>) {
        out.clear();
        let ne = self.env.len();
        if ne == 0 {
            return;
        }
        let delta = self.margin;
        let dispatcher = DefaultQueryDispatcher;
        for (si, rs) in self.robot.iter().enumerate() {
            let omg = data.oMi[rs.joint] * rs.local;
            let c = omg.act_point(&rs.center);
            let pose_g = se3_to_pose(&omg);
            let mut aabb_g: Option<Aabb> = None;
            for (ei, ec) in self.env.iter().enumerate() {
                if let Some((n, off)) = ec.plane {
                    if n.dot(&c) - off > rs.radius + delta {
                        continue;
                    }
                } else {
                    let a = *aabb_g.get_or_insert_with(|| rs.shape.compute_aabb(&pose_g).loosened(delta));
                    if !a.intersects(&ec.aabb) {
                        continue;
                    }
                }
                let cache = &mut self.caches[si * ne + ei];
                let pos12 = pose_g.inv_mul(&ec.pose);
                if dispatcher
                    .contact_manifolds(&pos12, &*rs.shape, &*ec.shape, delta, &mut cache.manifolds, &mut cache.workspace)
                    .is_err()
                {
                    continue;
                }
                let first = out.len();
                for m in &cache.manifolds {
                    let n1 = to_na(pose_g.rotation * m.local_n1);
                    let nn = n1.norm();
                    if !(nn > 0.5) {
                        continue;
                    }
                    let normal = -n1 / nn;
                    for p in &m.points {
                        if p.dist > delta {
                            continue;
                        }
                        let pw = to_na(pose_g.transform_point(p.local_p1));
                        let dup = out[first..]
                            .iter()
                            .any(|q| (q.point - pw).norm() < 1e-3 && q.normal.dot(&normal) > 0.99);
                        if dup {
                            continue;
                        }
                        out.push(ContactPoint {
                            shape: si,
                            object: ei,
                            joint: rs.joint,
                            point: pw,
                            normal,
                            gap: p.dist,
                            friction: ec.friction,
                            local_point: data.oMi[rs.joint].act_inv_point(&pw),
                        });
                    }
                }
            }
        }
    }
}
