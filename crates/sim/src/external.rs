//! External forces on robot bodies (pushes, the perturbations of thesis §4.5): a force `F`
//! (world axes, N) at a point `p` fixed in a body enters the dynamics as the generalized force
//! `τ_ext = J_p(q)ᵀ F`, with `J_p` the point's linear Jacobian in the LOCAL_WORLD_ALIGNED
//! convention (world axes, at the point): for each dof `k` of a joint `j` supporting the body,
//! `J_p[:, k] = v_k + ω_k × p` with `(v_k, ω_k) = ⁰X_j S_j[:, k]` the world motion of the dof
//! (the columns of a contact's, [`crate::dynamics::contact_jacobian_t`]). A constant force over
//! `[t, t + d)` changes the robot's linear momentum by `F d` and its angular momentum about the
//! world origin by `∫ p × F dt`.
use crate::collision::Vec3;
use crate::error::{Result, SimError};
use osid_rbd::{Data, Model};

/// A force on a robot body, held until replaced or cleared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalForce {
    /// The body: its osid joint index (≥ 1).
    pub joint: usize,
    /// Application point in the joint's (body's) frame (m).
    pub point: Vec3,
    /// Force on the body, world axes (N).
    pub force: Vec3,
}

impl ExternalForce {
    /// Checks the joint index and that point and force are finite.
    pub fn check(&self, model: &Model) -> Result<()> {
        if self.joint == 0 || self.joint >= model.njoints {
            return Err(SimError::InvalidOption(format!("external force: joint {} is not a body of the model (1..{})", self.joint, model.njoints)));
        }
        if !(self.point.iter().chain(self.force.iter()).all(|x| x.is_finite())) {
            return Err(SimError::InvalidOption("external force: point and force must be finite".into()));
        }
        Ok(())
    }
}

/// `tau += J_pᵀ F` for each force (needs `data.oMi` at the current `q`).
pub fn add_generalized_forces(model: &Model, data: &Data, forces: &[ExternalForce], tau: &mut [f64]) {
    for f in forces {
        let p = data.oMi[f.joint].act_point(&f.point);
        for &j in &model.supports[f.joint] {
            let iv = model.idx_v[j];
            for k in 0..model.nvs[j] {
                let w = data.oMi[j].act_motion(&model.joints[j].subspace_col(k));
                tau[iv + k] += f.force.dot(&(w.linear + w.angular.cross(&p)));
            }
        }
    }
}

/// Replaces `dst` by `src` after checking each force (reuses `dst`'s storage).
pub(crate) fn replace(model: &Model, dst: &mut Vec<ExternalForce>, src: &[ExternalForce]) -> Result<()> {
    for f in src {
        f.check(model)?;
    }
    dst.clear();
    dst.extend_from_slice(src);
    Ok(())
}
