//! Sensor outputs computed from the contact impulses of the last (sub)step.
//!
//! * Contact force of contact `k`: `f_k = (λₙ n + λ_t₁ t₁ + λ_t₂ t₂) / h` (world, on the robot).
//! * Ankle force/torque wrench at frame `F` with world placement `(R, o)` on body `j`: the sum of
//!   the contact wrenches on `j`, expressed at `F` in `F`'s axes (what an F/T sensor between the
//!   foot and the ground would read, without the foot's own inertia):
//!   ```text
//!   f_F = Rᵀ Σ_k f_k,      n_F = Rᵀ Σ_k (p_k − o) × f_k
//!   ```
//! * Touching corners: a corner frame touches when a contact of its body with a normal force
//!   above `min_force` lies within `radius` of the corner.
use crate::collision::Vec3;
use osid_rbd::{Force, SE3};

/// One resolved contact of the last substep.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// Index of the robot collision shape (see [`crate::Simulator::collision_shapes`]).
    pub shape: usize,
    /// Index of the scene object.
    pub object: usize,
    /// Robot joint (body) in contact.
    pub joint: usize,
    /// World contact point on the robot surface.
    pub point: Vec3,
    /// Unit normal from the environment into the robot.
    pub normal: Vec3,
    /// Signed distance at detection (negative: penetration).
    pub gap: f64,
    /// Contact force on the robot (world), impulse / h.
    pub force: Vec3,
}

impl Contact {
    /// Normal component of the force.
    pub fn normal_force(&self) -> f64 {
        self.force.dot(&self.normal)
    }
}

/// Sum of the contact wrenches on `joint`, at the frame with world placement `omf`, in its axes.
pub fn body_wrench(contacts: &[Contact], joint: usize, omf: &SE3) -> Force {
    let mut f = Vec3::zeros();
    let mut n = Vec3::zeros();
    for c in contacts.iter().filter(|c| c.joint == joint) {
        f += c.force;
        n += (c.point - omf.translation).cross(&c.force);
    }
    let rt = omf.rotation.transpose();
    Force { linear: rt * f, angular: rt * n }
}

/// Whether a corner at world point `p` on `joint` is touching.
pub fn corner_touches(contacts: &[Contact], joint: usize, p: &Vec3, radius: f64, min_force: f64) -> bool {
    contacts.iter().any(|c| c.joint == joint && c.normal_force() > min_force && (c.point - p).norm() <= radius)
}
