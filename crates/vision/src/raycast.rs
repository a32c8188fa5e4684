//! The scene's shapes for ray casting: the same TOML scene description the simulator reads
//! (`osid_sim::Scene`), turned into parry shapes by the simulator's own `env_shape`, so the camera
//! sees exactly the ground the feet touch (§4.4.3).
//!
//! A ray `p(t) = o + t d` (`|d| = 1`) hits the scene at the smallest `t` over all objects; the
//! objects' bounding boxes cull most of them before the exact parry cast.
use crate::error::Result;
use nalgebra::Vector3;
use osid_sim::Scene;
use osid_sim::collision::{env_shape, se3_to_pose};
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::SharedShape;

pub type Vec3 = Vector3<f64>;

struct Target {
    shape: SharedShape,
    pose: Pose,
    /// `None` for unbounded shapes (half-spaces).
    aabb: Option<Aabb>,
}

/// The scene's objects as parry shapes, ready for ray casts (immutable: a model).
pub struct SceneRays {
    targets: Vec<Target>,
}

/// Height from which [`SceneRays::height_at`] casts down (m).
const TOP: f64 = 100.0;

impl SceneRays {
    /// The parry shapes of every object of `scene` (typed errors for bad objects).
    pub fn new(scene: &Scene) -> Result<SceneRays> {
        let mut targets = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            let (shape, extra) = env_shape(&o.name, &o.shape)?;
            let pose = se3_to_pose(&(o.pose * extra));
            let aabb = shape.compute_aabb(&pose);
            let bounded = aabb.mins.is_finite() && aabb.maxs.is_finite();
            targets.push(Target { shape, pose, aabb: bounded.then_some(aabb) });
        }
        Ok(SceneRays { targets })
    }

    /// Distance `t ≤ max` along the unit direction `dir` from `origin` to the first surface hit.
    pub fn cast(&self, origin: &Vec3, dir: &Vec3, max: f64) -> Option<f64> {
        let ray = Ray::new(Vector::new(origin.x, origin.y, origin.z), Vector::new(dir.x, dir.y, dir.z));
        let mut best = max;
        let mut hit = false;
        for t in &self.targets {
            if let Some(b) = &t.aabb
                && b.cast_local_ray(&ray, best, true).is_none()
            {
                continue;
            }
            if let Some(toi) = t.shape.cast_ray(&t.pose, &ray, best, true)
                && toi <= best
            {
                best = toi;
                hit = true;
            }
        }
        hit.then_some(best)
    }

    /// The scene's exact height at `(x, y)`: the first surface met by a vertical ray cast down
    /// from high above (the ground truth the reconstruction is measured against).
    pub fn height_at(&self, x: f64, y: f64) -> Option<f64> {
        let t = self.cast(&Vec3::new(x, y, TOP), &Vec3::new(0.0, 0.0, -1.0), 2.0 * TOP)?;
        Some(TOP - t)
    }
}
