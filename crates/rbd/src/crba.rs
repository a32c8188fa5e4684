//! Composite rigid-body algorithm (Featherstone 2008, Table 6.2): the joint-space inertia matrix
//! `M(q) = Σ_i J_iᵀ N_i J_i` (3.17), written as the full symmetric matrix in `data.M`.
//!
//! ```text
//! Y_i^c = I_i + Σ_{children c} λ(c)M_c · Y_c^c                    (composite inertia, local)
//! F = Y_i^c S_i;  M_ii = S_iᵀ F;  then for j = λ(i), λ(λ(i)), …:  F ← λ(j')M_j' · F,  M_ji = S_jᵀ F
//! ```
//! Cost `O(n · depth)`.
use crate::data::Data;
use crate::error::Result;
use crate::kinematics::fk_placements;
use crate::model::Model;
use crate::rnea::project_force;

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

/// The CRBA on the current `liMi` (no input check).
pub(crate) fn crba_from_placements(model: &Model, data: &mut Data) {
    for i in 0..model.njoints {
        data.Ycrb[i] = crate::spatial::OriginInertia::from_inertia(&model.inertias[i]);
    }
    let mut col = [0.0f64; 6];
    for i in (1..model.njoints).rev() {
        let iv = model.idx_v[i];
        for k in 0..model.nvs[i] {
            let mut f = data.Ycrb[i].mul_motion(&model.joints[i].subspace_col(k));
            // Diagonal block column.
            project_force(&model.joints[i], &f, &mut col);
            for r in 0..model.nvs[i] {
                data.M[(iv + r, iv + k)] = col[r];
            }
            data.M[(iv + k, iv + k)] += model.armature[iv + k];
            // Walk up the support.
            let mut j = i;
            while model.parents[j] > 0 {
                f = data.liMi[j].act_force(&f);
                j = model.parents[j];
                let jv = model.idx_v[j];
                project_force(&model.joints[j], &f, &mut col);
                for r in 0..model.nvs[j] {
                    data.M[(jv + r, iv + k)] = col[r];
                    data.M[(iv + k, jv + r)] = col[r];
                }
            }
        }
        let p = model.parents[i];
        if p > 0 {
            let x = &data.liMi[i];
            let yc = data.Ycrb[i].transformed(&x.rotation, &x.translation);
            data.Ycrb[p].add_assign(&yc);
        }
    }
    // Entries between joints on different branches are structurally zero: they are zero from
    // `Data::new` and no algorithm writes them (do not write into `data.M` yourself).
}
