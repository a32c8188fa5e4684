//! Articulated-body algorithm (Featherstone 2008, Table 7.1): forward dynamics
//! `q̈ = M⁻¹ (τ − b + Σ J_iᵀ f_ext,i)` in `O(n)`, without forming `M`.
//!
//! ```text
//! pass 1 (root → leaves): v_i, c_i = v_i × S_i q̇_i, I^A_i = I_i, p^A_i = v_i ×* I_i v_i − f_ext,i
//! pass 2 (leaves → root): U_i = I^A_i S_i, D_i = S_iᵀ U_i, u_i = τ_i − S_iᵀ p^A_i
//!                         I^a = I^A_i − U_i D_i⁻¹ U_iᵀ,  p^a = p^A_i + I^a c_i + U_i D_i⁻¹ u_i
//!                         I^A_λ += X* I^a X⁻¹,  p^A_λ += X* p^a        (X = λ(i)M_i)
//! pass 3 (root → leaves): a' = X⁻¹ a_λ + c_i (a_0 = −g),  q̈_i = D_i⁻¹ (u_i − U_iᵀ a'),
//!                         a_i = a' + S_i q̈_i
//! ```
use crate::data::Data;
use crate::error::{RbdError, Result};
use crate::joint::JointKind;
use crate::kinematics::fk_placements;
use crate::model::{Model, check_vector};
use crate::spatial::{Force, Mat3, Mat6, Motion, Vec3, Vec6, skew};

#[inline]
fn force_of(v: &Vec6) -> Force {
    Force { linear: Vec3::new(v[0], v[1], v[2]), angular: Vec3::new(v[3], v[4], v[5]) }
}
#[inline]
fn motion_vec(m: &Motion) -> Vec6 {
    m.to_vec6()
}
#[inline]
fn force_vec(f: &Force) -> Vec6 {
    f.to_vec6()
}

/// `X* I X⁻¹` for a symmetric articulated inertia `I` given in the child frame, with
/// `X = (R, p)` the child's placement in the parent: blockwise, with `P = [p]×`,
/// `A' = R A Rᵀ`, `B' = R B Rᵀ`, `C' = R C Rᵀ`, then `[A', B' − A'P; ·, C' + P B' − B'ᵀ P − P A' P]`.
#[inline]
pub(crate) fn transform_articulated(r: &Mat3, p: &Vec3, ia: &Mat6) -> Mat6 {
    let a = ia.fixed_view::<3, 3>(0, 0).into_owned();
    let b = ia.fixed_view::<3, 3>(0, 3).into_owned();
    let c = ia.fixed_view::<3, 3>(3, 3).into_owned();
    let rt = r.transpose();
    let a1 = r * a * rt;
    let b1 = r * b * rt;
    let c1 = r * c * rt;
    let pp = skew(p);
    let ap = a1 * pp;
    let b2 = b1 - ap;
    let pb = pp * b1;
    let c2 = c1 + pb + pb.transpose() - pp * ap;
    let mut out = Mat6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&a1);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&b2);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b2.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&c2);
    out
}

#[inline]
fn subspace_vec(kind: &JointKind) -> Vec6 {
    match kind {
        JointKind::Revolute { axis } | JointKind::RevoluteUnbounded { axis } => {
            Vec6::new(0.0, 0.0, 0.0, axis.x, axis.y, axis.z)
        }
        JointKind::Prismatic { axis } => Vec6::new(axis.x, axis.y, axis.z, 0.0, 0.0, 0.0),
        JointKind::FreeFlyer => Vec6::zeros(),
    }
}

/// Forward dynamics. Result in `data.ddq` (and returned as a slice).
pub fn aba<'d>(model: &Model, data: &'d mut Data, q: &[f64], v: &[f64], tau: &[f64], f_ext: Option<&[Force]>) -> Result<&'d [f64]> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    check_vector("tau", tau, model.nv)?;
    crate::rnea::check_fext(model, f_ext)?;
    aba_unchecked(model, data, q, v, tau, f_ext)?;
    Ok(data.ddq.as_slice())
}

pub(crate) fn aba_unchecked(model: &Model, data: &mut Data, q: &[f64], v: &[f64], tau: &[f64], f_ext: Option<&[Force]>) -> Result<()> {
    fk_placements(model, data, q);
    data.v[0] = Motion::zero();
    for i in 1..model.njoints {
        let iv = model.idx_v[i];
        let nvi = model.nvs[i];
        let p = model.parents[i];
        let vj = model.joints[i].motion(&v[iv..iv + nvi]);
        let vi = data.liMi[i].act_inv_motion(&data.v[p]) + vj;
        data.v[i] = vi;
        data.c[i] = vi.cross(&vj);
        let y = &model.inertias[i];
        data.yaba[i] = y.matrix();
        let mut pa = vi.cross_force(&y.mul_motion(&vi));
        if let Some(fe) = f_ext {
            pa -= fe[i];
        }
        data.pa[i] = pa;
    }
    for i in (1..model.njoints).rev() {
        let iv = model.idx_v[i];
        let p = model.parents[i];
        let joint = &model.joints[i];
        let ia = data.yaba[i];
        let pa = force_vec(&data.pa[i]);
        let c = motion_vec(&data.c[i]);
        let (ia_a, pa_a) = match joint {
            JointKind::FreeFlyer => {
                // S = I: U = I^A, D = I^A, I^a = 0 — only matters if the free-flyer had a parent.
                let mut ia = ia;
                for k in 0..6 {
                    ia[(k, k)] += model.armature[iv + k];
                }
                let chol = ia.cholesky().ok_or(RbdError::NotPositiveDefinite { index: iv, pivot: 0.0 })?;
                let dinv = chol.inverse();
                data.dinv[i] = dinv;
                let mut u = [0.0; 6];
                for k in 0..6 {
                    u[k] = tau[iv + k] - pa[k];
                }
                data.uu[i] = u;
                // With S = I: I^a = 0 and p^a = p^A + U D⁻¹ u = τ_i.
                (Mat6::zeros(), Vec6::from_row_slice(&tau[iv..iv + 6]))
            }
            _ => {
                let s = subspace_vec(joint);
                let u_col = ia * s;
                let d = s.dot(&u_col) + model.armature[iv];
                if !(d > 0.0) {
                    return Err(RbdError::NotPositiveDefinite { index: iv, pivot: d });
                }
                let dinv = 1.0 / d;
                let u = tau[iv] - s.dot(&pa);
                data.u_col[i].set_column(0, &u_col);
                data.dinv[i][(0, 0)] = dinv;
                data.uu[i][0] = u;
                let ia_a = ia - u_col * u_col.transpose() * dinv;
                let pa_a = pa + ia_a * c + u_col * (u * dinv);
                (ia_a, pa_a)
            }
        };
        if p > 0 {
            let x = &data.liMi[i];
            let t = transform_articulated(&x.rotation, &x.translation, &ia_a);
            data.yaba[p] += t;
            let fp = x.act_force(&force_of(&pa_a));
            data.pa[p] += fp;
        }
    }
    data.a_gf[0] = -model.gravity;
    for i in 1..model.njoints {
        let iv = model.idx_v[i];
        let p = model.parents[i];
        let joint = &model.joints[i];
        let ap = data.liMi[i].act_inv_motion(&data.a_gf[p]) + data.c[i];
        match joint {
            JointKind::FreeFlyer => {
                let u = Vec6::from_row_slice(&data.uu[i]);
                let rhs = u - data.yaba[i] * motion_vec(&ap);
                let qdd = data.dinv[i] * rhs;
                for k in 0..6 {
                    data.ddq[iv + k] = qdd[k];
                }
                data.a_gf[i] = ap + Motion::from_vec6(&qdd);
            }
            _ => {
                let u_col = data.u_col[i].column(0).into_owned();
                let qdd = data.dinv[i][(0, 0)] * (data.uu[i][0] - u_col.dot(&motion_vec(&ap)));
                data.ddq[iv] = qdd;
                data.a_gf[i] = ap + joint.motion(&[qdd]);
            }
        }
    }
    Ok(())
}
