//! Frame and joint Jacobians in the three reference conventions of [`ReferenceFrame`].
//!
//! Column `k` of joint `j`'s motion subspace in world coordinates is `oM_j · S_j[:, k]`, the
//! velocity field at the world origin (`WORLD`). For a frame with world placement `(R, p)` on joint
//! `i`, only the joints supporting `i` contribute:
//! ```text
//! J_WORLD[:, k] = oM_j · S_j[:, k]                     for j ∈ support(i)
//! J_LWA          = [I, −[p]×; 0, I] · J_WORLD           (linear part shifted to the frame origin)
//! J_LOCAL        = oM_f⁻¹ · J_WORLD
//! ```
//! Call a forward-kinematics function first (placements are read from `data.oMi`).
use crate::data::Data;
use crate::frames::ReferenceFrame;
use crate::model::Model;
use crate::spatial::Motion;
use nalgebra::{DMatrix, DMatrixViewMut};

/// Fills `data.J` with all joint Jacobian columns in the world frame (`oMi · S`).
pub fn compute_joint_jacobians(model: &Model, data: &mut Data) {
    for j in 1..model.njoints {
        let iv = model.idx_v[j];
        for k in 0..model.nvs[j] {
            let c = model.joints[j].world_subspace_col(&data.oMi[j], k);
            write_col(&mut data.J.column_mut(iv + k), &c);
        }
    }
}

#[inline]
fn write_col(col: &mut nalgebra::MatrixViewMut<f64, nalgebra::Dyn, nalgebra::U1, nalgebra::U1, nalgebra::Dyn>, m: &Motion) {
    col[0] = m.linear.x;
    col[1] = m.linear.y;
    col[2] = m.linear.z;
    col[3] = m.angular.x;
    col[4] = m.angular.y;
    col[5] = m.angular.z;
}

/// 6 × nv Jacobian of `frame` in `reference`, written into `out` (zeroed first). Needs placements.
pub fn frame_jacobian_into(model: &Model, data: &Data, frame: usize, reference: ReferenceFrame, mut out: DMatrixViewMut<f64>) {
    out.fill(0.0);
    let f = &model.frames[frame];
    let omf = data.oMi[f.parent_joint] * f.placement;
    let p = omf.translation;
    for &j in &model.supports[f.parent_joint] {
        let iv = model.idx_v[j];
        for k in 0..model.nvs[j] {
            let w = model.joints[j].world_subspace_col(&data.oMi[j], k);
            let c = match reference {
                ReferenceFrame::World => w,
                ReferenceFrame::LocalWorldAligned => Motion { linear: w.linear + w.angular.cross(&p), angular: w.angular },
                ReferenceFrame::Local => omf.act_inv_motion(&w),
            };
            let col = iv + k;
            out[(0, col)] = c.linear.x;
            out[(1, col)] = c.linear.y;
            out[(2, col)] = c.linear.z;
            out[(3, col)] = c.angular.x;
            out[(4, col)] = c.angular.y;
            out[(5, col)] = c.angular.z;
        }
    }
}

/// Allocating convenience wrapper of [`frame_jacobian_into`].
pub fn frame_jacobian(model: &Model, data: &Data, frame: usize, reference: ReferenceFrame) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, model.nv);
    frame_jacobian_into(model, data, frame, reference, j.as_view_mut());
    j
}

/// Spatial velocity of a frame in `reference` (needs velocities): equals `J(q) v`.
pub fn frame_velocity(model: &Model, data: &Data, frame: usize, reference: ReferenceFrame) -> Motion {
    let f = &model.frames[frame];
    let omf = data.oMi[f.parent_joint] * f.placement;
    let vl = f.placement.act_inv_motion(&data.v[f.parent_joint]);
    match reference {
        ReferenceFrame::Local => vl,
        ReferenceFrame::LocalWorldAligned => {
            Motion { linear: omf.rotation * vl.linear, angular: omf.rotation * vl.angular }
        }
        ReferenceFrame::World => omf.act_motion(&vl),
    }
}
