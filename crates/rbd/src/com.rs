//! Centre of mass (3.52): position, velocity, acceleration, Jacobian and drift.
//!
//! ```text
//! c = (1/m) Σ_i m_i oM_i c_i                 (c_i: body CoM in its joint frame)
//! ċ = (1/m) Σ_i m_i R_i (v_i + ω_i × c_i)
//! c̈ = (1/m) Σ_i m_i R_i (a_i + α_i × c_i + ω_i × (v_i + ω_i × c_i))
//! J_com[:, k] = (m_sub,j / m) (v_o,k + ω_k × c_sub,j)   for column k of joint j, (v_o,k, ω_k) = oM_j S_j[:, k]
//! ```
//! where `m_sub,j`, `c_sub,j` are the mass and CoM of the subtree rooted at `j`. The drift
//! `J̇_com q̇` is `c̈` at `q̈ = 0`.
use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{fk_accelerations, fk_placements, fk_velocities};
use crate::model::{Model, check_vector};
use crate::spatial::Vec3;

/// Subtree masses and CoMs (world) from the current placements: `data.mass`, `data.com`.
pub(crate) fn subtree_coms(model: &Model, data: &mut Data) {
    // The universe's inertia (a fixed base's root link and what is welded to it) does not move
    // and is left out, as in Pinocchio (`data.mass[0] = 0`) and as in `Model::total_mass`.
    data.mass[0] = 0.0;
    data.com[0] = Vec3::zeros();
    for i in 1..model.njoints {
        let y = &model.inertias[i];
        data.mass[i] = y.mass;
        data.com[i] = data.oMi[i].act_point(&y.lever) * y.mass;
    }
    for i in (1..model.njoints).rev() {
        let p = model.parents[i];
        data.mass[p] += data.mass[i];
        let ci = data.com[i];
        data.com[p] += ci;
    }
    for i in 0..model.njoints {
        if data.mass[i] > 0.0 {
            data.com[i] /= data.mass[i];
        }
    }
}

/// CoM position (and velocity / acceleration when `v` / `a` are given; `a` needs `v`).
/// Results in `data.com[0]`, `data.vcom`, `data.acom`. Returns the CoM position.
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[f64], v: Option<&[f64]>, a: Option<&[f64]>) -> Result<Vec3> {
    model.check_q(q)?;
    data.check(model)?;
    if let Some(v) = v {
        check_vector("v", v, model.nv)?;
    }
    if let Some(a) = a {
        check_vector("a", a, model.nv)?;
    }
    fk_placements(model, data, q);
    if let Some(v) = v {
        fk_velocities(model, data, v);
        if let Some(a) = a {
            fk_accelerations(model, data, v, Some(a));
        }
    }
    subtree_coms(model, data);
    com_derivatives(model, data, v.is_some(), v.is_some() && a.is_some());
    Ok(data.com[0])
}

/// CoM position, velocity and drift `J̇_com q̇` (`data.acom` at `q̈ = 0`).
pub fn center_of_mass_drift(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<Vec3> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    fk_placements(model, data, q);
    fk_velocities(model, data, v);
    fk_accelerations(model, data, v, None);
    subtree_coms(model, data);
    com_derivatives(model, data, true, true);
    Ok(data.acom)
}

/// `ċ` and `c̈` from the current kinematic state.
pub(crate) fn com_derivatives(model: &Model, data: &mut Data, vel: bool, acc: bool) {
    let m = data.mass[0];
    let mut vc = Vec3::zeros();
    let mut ac = Vec3::zeros();
    if vel {
        for i in 1..model.njoints {
            let y = &model.inertias[i];
            let r = &data.oMi[i].rotation;
            let v = &data.v[i];
            let vp = v.linear + v.angular.cross(&y.lever);
            vc += r * vp * y.mass;
            if acc {
                let a = &data.a[i];
                let ap = a.linear + a.angular.cross(&y.lever) + v.angular.cross(&vp);
                ac += r * ap * y.mass;
            }
        }
    }
    data.vcom = vc / m;
    data.acom = if acc { ac / m } else { Vec3::zeros() };
}

/// CoM Jacobian (3 × nv) into `data.Jcom`; also updates `data.com`. Checks `q`.
pub fn jacobian_center_of_mass<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d nalgebra::DMatrix<f64>> {
    model.check_q(q)?;
    data.check(model)?;
    fk_placements(model, data, q);
    jacobian_com_from_placements(model, data);
    Ok(&data.Jcom)
}

/// CoM Jacobian from the current placements (no input check).
pub fn jacobian_com_from_placements(model: &Model, data: &mut Data) {
    subtree_coms(model, data);
    jacobian_com_from_subtree_coms(model, data);
}

/// The CoM Jacobian from the current placements and subtree CoMs.
pub(crate) fn jacobian_com_from_subtree_coms(model: &Model, data: &mut Data) {
    let m = data.mass[0];
    for j in 1..model.njoints {
        let iv = model.idx_v[j];
        let ratio = data.mass[j] / m;
        let cs = data.com[j];
        for k in 0..model.nvs[j] {
            let w = model.joints[j].world_subspace_col(&data.oMi[j], k);
            let col = (w.linear + w.angular.cross(&cs)) * ratio;
            data.Jcom[(0, iv + k)] = col.x;
            data.Jcom[(1, iv + k)] = col.y;
            data.Jcom[(2, iv + k)] = col.z;
        }
    }
}
