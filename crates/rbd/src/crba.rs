//! Composite rigid-body algorithm (Featherstone 2008, Table 6.2): the joint-space inertia matrix
//! `M(q) = Σ_i J_iᵀ N_i J_i` (3.17), written as the full symmetric matrix in `data.M`.
//!
//! In the world frame, so that no force is carried from joint to joint:
//! ```text
//! oY_i^c = Σ_{k ∈ subtree(i)} oM_k · I_k              (composite inertias, world frame, about its origin)
//! J[:, c] = oM_i · S_i[:, k]                           (joint Jacobian columns, c = idx_v(i) + k)
//! F = oY_i^c J[:, c];   M_rc = M_cr = J[:, r]ᵀ F   for r = c, λ*(c), λ*(λ*(c)), …
//! ```
//! Each pair of a dof and one of its ancestors costs one 6-vector dot product. Cost
//! `O(n · depth)`. The joint Jacobians are left in `data.J` (as `compute_joint_jacobians` leaves
//! them) and the composite inertias in `data.oYcrb`.
use crate::data::Data;
use crate::error::Result;
use crate::kinematics::fk_placements;
use crate::model::Model;
use crate::spatial::{Force, Motion, OriginInertia};

/// Computes `M(q)` into `data.M` (both triangles).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d nalgebra::DMatrix<f64>> {
    model.check_q(q)?;
    data.check(model)?;
    crba_unchecked(model, data, q);
    Ok(&data.M)
}

pub(crate) fn crba_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    fk_placements(model, data, q);
    crba_from_placements(model, data);
}

/// The CRBA on the current `oMi` (no input check).
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    world_composite_inertias(model, data);
    crate::jacobian::compute_joint_jacobians(model, data);
    for i in (1..model.njoints).rev() {
        let iv = model.idx_v[i];
        for c in iv..iv + model.nvs[i] {
            let f = data.oYcrb[i].mul_motion(&Motion::from_slice(&data.J.as_slice()[6 * c..6 * c + 6]));
            fill_support_row(model, data, c, &f);
            data.M[(c, c)] += model.armature[c];
        }
    }
    // Entries between joints on different branches are structurally zero: they are zero from
    // `Data::new` and no algorithm writes them (do not write into `data.M` yourself).
}

/// `M_rc = M_cr = J[:, r]ᵀ f` for `r` = `c` and every ancestor dof of `c` (the model's stored
/// ancestor list, streamed instead of following `λ`).
#[inline]
fn fill_support_row(model: &Model, data: &mut Data, c: usize, f: &Force) {
    let fv = [f.linear.x, f.linear.y, f.linear.z, f.angular.x, f.angular.y, f.angular.z];
    let nv = model.nv;
    let (jac, m) = (data.J.as_slice(), data.M.as_mut_slice());
    let dot = |r: usize| {
        let j = &jac[6 * r..6 * r + 6];
        j[0] * fv[0] + j[1] * fv[1] + j[2] * fv[2] + j[3] * fv[3] + j[4] * fv[4] + j[5] * fv[5]
    };
    m[c * nv + c] = dot(c);
    for &r in &model.dof_ancestors[model.dof_ancestors_start[c]..model.dof_ancestors_start[c + 1]] {
        let x = dot(r);
        m[c * nv + r] = x;
        m[r * nv + c] = x;
    }
}

/// `oY_i^c` for every joint into `data.oYcrb`, from the current `oMi`. The universe's (fixed)
/// inertia is left out, as in Pinocchio's ccrba (`oYcrb[0] = 0`), the CoM functions and
/// `Model::total_mass`; `oYcrb[0]` is then the whole robot's.
pub(crate) fn world_composite_inertias(model: &Model, data: &mut Data) {
    data.oYcrb[0] = OriginInertia::zero();
    for i in 1..model.njoints {
        data.oYcrb[i] = crate::centroidal::world_origin_inertia(&data.oMi[i], &model.inertias[i]);
    }
    for i in (1..model.njoints).rev() {
        let p = model.parents[i];
        let yi = data.oYcrb[i];
        data.oYcrb[p].add_assign(&yi);
    }
}
