//! The mobility of a closed-chain posture (§4.6.2): the Chebychev–Grübler–Kutzbach count
//! `M = λ (N_l − 1 − N_j) + Σ f_i` (4.10), with `λ = 6` in space, and beside it the
//! instantaneous mobility `nv − rank J_c` of the same posture, which the count equals away from
//! singular configurations.
//!
//! A robot model is a tree of `N_l − 1` bodies on the ground link, each on one joint of `f_i`
//! degrees of freedom (the free flyer's 6 included); each contact closes a loop with the ground
//! as one more joint: a welded contact (a sole flat on the ground, a grasp) has `f = 0`, a point
//! contact that does not slip is a spherical joint, `f = 3`.
use crate::error::{Result, StabilityError, finite};
use nalgebra::DMatrix;
use osid_rbd::{Data, Model, ReferenceFrame};

/// Spatial motion: six degrees of freedom per free body.
pub const LAMBDA_SPACE: i64 = 6;

/// How a contact joins a robot frame to the ground.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactJoint {
    /// No relative motion (a planar contact, a grasp): 0 degrees of freedom, 6 constraints.
    Weld(String),
    /// A point that does not slip but may rotate: 3 degrees of freedom, 3 constraints.
    Point(String),
}

impl ContactJoint {
    fn frame(&self) -> &str {
        match self {
            ContactJoint::Weld(f) | ContactJoint::Point(f) => f,
        }
    }
    /// Degrees of freedom of the contact as a joint.
    pub fn freedom(&self) -> usize {
        match self {
            ContactJoint::Weld(_) => 0,
            ContactJoint::Point(_) => 3,
        }
    }
}

/// The Grübler count (4.10): `λ (N_l − 1 − N_j) + Σ f_i`, links counting the ground.
pub fn grubler(lambda: i64, links: usize, freedoms: &[usize]) -> i64 {
    lambda * (links as i64 - 1 - freedoms.len() as i64) + freedoms.iter().map(|&f| f as i64).sum::<i64>()
}

/// The mobility of a posture by both counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mobility {
    /// The Grübler count (4.10).
    pub grubler: i64,
    /// `nv − rank J_c`: the velocities `v` with `J_c v = 0` at this configuration.
    pub instantaneous: usize,
    pub links: usize,
    pub joints: usize,
    pub constraint_rank: usize,
}

/// The mobility of `model` at `q` with `contacts` closing loops with the ground.
pub fn posture_mobility(model: &Model, q: &[f64], contacts: &[ContactJoint]) -> Result<Mobility> {
    finite("q", q)?;
    let frames = contacts
        .iter()
        .map(|c| model.frame_id(c.frame()).map_err(|_| StabilityError::UnknownFrame(c.frame().to_string())))
        .collect::<Result<Vec<_>>>()?;
    let mut freedoms: Vec<usize> = (1..model.njoints).map(|j| model.nvs[j]).collect();
    freedoms.extend(contacts.iter().map(ContactJoint::freedom));
    let links = model.njoints; // the moving bodies and the ground
    let rank = constraint_rank(model, q, contacts, &frames)?;
    Ok(Mobility {
        grubler: grubler(LAMBDA_SPACE, links, &freedoms),
        instantaneous: model.nv - rank,
        links,
        joints: freedoms.len(),
        constraint_rank: rank,
    })
}

/// The rank of the stacked contact Jacobians (LOCAL: 6 rows per weld, 3 linear per point).
fn constraint_rank(model: &Model, q: &[f64], contacts: &[ContactJoint], frames: &[usize]) -> Result<usize> {
    let mut data = Data::new(model);
    osid_rbd::kinematics::forward_kinematics(model, &mut data, q).map_err(|e| StabilityError::Invalid(e.to_string()))?;
    let rows: usize = contacts.iter().map(|c| 6 - c.freedom()).sum();
    if rows == 0 {
        return Ok(0);
    }
    let mut jc = DMatrix::zeros(rows, model.nv);
    let mut r = 0;
    for (c, &f) in contacts.iter().zip(frames) {
        let j = osid_rbd::frame_jacobian(model, &data, f, ReferenceFrame::Local);
        let n = 6 - c.freedom();
        jc.rows_mut(r, n).copy_from(&j.rows(0, n));
        r += n;
    }
    let sv = jc.singular_values();
    let tol = sv.max() * 1e-9 * rows.max(model.nv) as f64;
    Ok(sv.iter().filter(|&&s| s > tol).count())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_thesis_count_for_chimp() {
        // four 5-DoF limb chains to tracks on the ground: N_l = 18, N_j = 20, M = 2
        assert_eq!(grubler(6, 18, &[1; 20]), 2);
        // a free body: 6; a four-bar linkage in the plane (λ = 3): 1
        assert_eq!(grubler(6, 2, &[6]), 6);
        assert_eq!(grubler(3, 4, &[1; 4]), 1);
    }
}
