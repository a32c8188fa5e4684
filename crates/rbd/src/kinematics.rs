//! Forward kinematics: placements, velocities and accelerations of joints and frames.
//!
//! For joint `i` with parent `λ(i)` (Featherstone 2008, §4.2; spatial vectors linear first):
//! ```text
//! λ(i)M_i = jointPlacement_i · X_J(q_i)
//! oM_i    = oM_λ(i) · λ(i)M_i
//! v_i     = λ(i)M_iᵀ⁻¹ · v_λ(i) + S_i q̇_i                     (local frame)
//! a_i     = λ(i)M_i⁻¹ · a_λ(i) + S_i q̈_i + v_i × (S_i q̇_i)    (spatial acceleration, no gravity)
//! ```
use crate::data::Data;
use crate::joint::JointKind;
use crate::error::Result;
use crate::model::{Model, check_vector};
use crate::spatial::{Motion, SE3};

/// Placements only (`oMi`, `liMi`). Checks `q`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    model.check_q(q)?;
    data.check(model)?;
    fk_placements(model, data, q);
    Ok(())
}

/// Placements and velocities (`v`). Checks `q`, `v`.
pub fn forward_kinematics_v(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    fk_placements(model, data, q);
    fk_velocities(model, data, v);
    Ok(())
}

/// Placements, velocities and accelerations (`a`, no gravity). Checks all inputs.
pub fn forward_kinematics_va(model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) -> Result<()> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    check_vector("a", a, model.nv)?;
    fk_placements(model, data, q);
    fk_velocities(model, data, v);
    fk_accelerations(model, data, v, Some(a));
    Ok(())
}

/// Placements, velocities and the bias accelerations (`a` at `q̈ = 0`), the state that the
/// drifts `J̇ q̇` are read from.
pub fn forward_kinematics_drift(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    fk_placements(model, data, q);
    fk_velocities(model, data, v);
    fk_accelerations(model, data, v, None);
    Ok(())
}

/// The placements' recursion `oMi = oM_λ(i) · (jM_i · X_J(q_i))`, after the revolute joints'
/// `(sin q_i, cos q_i)` in one pass: independent of the tree, those calls overlap, where inside
/// the recursion each waited for the previous joint's placement.
#[inline]
pub(crate) fn fk_placements(model: &Model, data: &mut Data, q: &[f64]) {
    for i in 1..model.njoints {
        if let JointKind::Revolute { .. } = model.joints[i] {
            let (s, c) = q[model.idx_q[i]].sin_cos();
            data.joint_sin_cos[i] = [s, c];
        }
    }
    data.oMi[0] = SE3::identity();
    for i in 1..model.njoints {
        let li = match &model.joints[i] {
            JointKind::Revolute { axis } => {
                let [s, c] = data.joint_sin_cos[i];
                crate::joint::rotate_about(&model.joint_placements[i], axis, c, s)
            }
            j => {
                let iq = model.idx_q[i];
                j.placement_times_transform(&model.joint_placements[i], &q[iq..iq + model.nqs[i]])
            }
        };
        data.liMi[i] = li;
        let p = model.parents[i];
        data.oMi[i] = data.oMi[p] * li;
    }
}

#[inline]
pub(crate) fn fk_velocities(model: &Model, data: &mut Data, v: &[f64]) {
    data.v[0] = Motion::zero();
    for i in 1..model.njoints {
        let iv = model.idx_v[i];
        let vj = model.joints[i].motion(&v[iv..iv + model.nvs[i]]);
        let p = model.parents[i];
        data.v[i] = data.liMi[i].act_inv_motion(&data.v[p]) + vj;
    }
}

/// Needs `liMi` and `v`. With `a = None`, computes the bias (q̈ = 0).
#[inline]
pub(crate) fn fk_accelerations(model: &Model, data: &mut Data, v: &[f64], a: Option<&[f64]>) {
    data.a[0] = Motion::zero();
    for i in 1..model.njoints {
        let iv = model.idx_v[i];
        let nvi = model.nvs[i];
        let vj = model.joints[i].motion(&v[iv..iv + nvi]);
        let p = model.parents[i];
        let mut ai = data.liMi[i].act_inv_motion(&data.a[p]) + data.v[i].cross(&vj);
        if let Some(a) = a {
            ai += model.joints[i].motion(&a[iv..iv + nvi]);
        }
        data.a[i] = ai;
    }
}

/// World placements of all frames, `oMf = oMi[parent] · placement` (needs placements).
pub fn update_frame_placements(model: &Model, data: &mut Data) {
    for (k, f) in model.frames.iter().enumerate() {
        data.oMf[k] = data.oMi[f.parent_joint] * f.placement;
    }
}

/// World placement of one frame (needs placements), `oMf = oMi[parent] · placement`.
pub fn frame_placement(model: &Model, data: &Data, frame: usize) -> SE3 {
    let f = &model.frames[frame];
    data.oMi[f.parent_joint] * f.placement
}

/// Spatial velocity of a frame, in the frame (`LOCAL`), from `data.v`.
pub fn frame_velocity_local(model: &Model, data: &Data, frame: usize) -> Motion {
    let f = &model.frames[frame];
    f.placement.act_inv_motion(&data.v[f.parent_joint])
}
