//! Recursive Newton–Euler algorithm (Featherstone 2008, Table 5.1) for inverse dynamics
//! `τ = M(q) q̈ + b(q, q̇) − Σ_i J_iᵀ f_ext,i`, and from it the nonlinear effects
//! `b(q, q̇) = RNEA(q, q̇, 0)` (3.20) and the generalized gravity `g(q) = RNEA(q, 0, 0)`.
//!
//! ```text
//! forward:   a_gf,0 = −g;  v_i, a_gf,i as in forward kinematics (gravity folded into a_gf)
//!            f_i = I_i a_gf,i + v_i ×* I_i v_i − f_ext,i
//! backward:  τ_i = S_iᵀ f_i;   f_λ(i) += λ(i)M_i · f_i
//! ```
//! External forces `f_ext` are given per joint, in the joint's LOCAL frame (Pinocchio's
//! convention), as the force the environment applies on the body.
use crate::data::Data;
use crate::error::Result;
use crate::joint::JointKind;
use crate::kinematics::fk_placements;
use crate::model::{Model, check_vector};
use crate::spatial::{Force, Motion};
use crate::error::RbdError;

/// `S_iᵀ f`, written into `out[0..nv_i]`.
#[inline]
pub(crate) fn project_force(kind: &JointKind, f: &Force, out: &mut [f64]) {
    match kind {
        JointKind::FreeFlyer => {
            out[0] = f.linear.x;
            out[1] = f.linear.y;
            out[2] = f.linear.z;
            out[3] = f.angular.x;
            out[4] = f.angular.y;
            out[5] = f.angular.z;
        }
        JointKind::Revolute { axis } | JointKind::RevoluteUnbounded { axis } => out[0] = axis.dot(&f.angular),
        JointKind::Prismatic { axis } => out[0] = axis.dot(&f.linear),
    }
}

pub(crate) fn check_fext(model: &Model, f_ext: Option<&[Force]>) -> Result<()> {
    if let Some(fe) = f_ext {
        if fe.len() != model.njoints {
            return Err(RbdError::WrongLength { what: "f_ext", expected: model.njoints, got: fe.len() });
        }
        if let Some(i) = fe.iter().position(|f| !(f.linear.iter().chain(f.angular.iter()).all(|x| x.is_finite()))) {
            return Err(RbdError::NonFiniteInput { what: "f_ext", index: i });
        }
    }
    Ok(())
}

/// Inverse dynamics. Result in `data.tau` (and returned as a slice).
pub fn rnea<'d>(model: &Model, data: &'d mut Data, q: &[f64], v: &[f64], a: &[f64], f_ext: Option<&[Force]>) -> Result<&'d [f64]> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    check_vector("a", a, model.nv)?;
    check_fext(model, f_ext)?;
    rnea_unchecked(model, data, q, Some(v), Some(a), f_ext, true);
    Ok(data.tau.as_slice())
}

/// RNEA core; `v = None` / `a = None` mean zero. `gravity = false` drops the gravity term.
pub(crate) fn rnea_unchecked(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: Option<&[f64]>,
    a: Option<&[f64]>,
    f_ext: Option<&[Force]>,
    gravity: bool,
) {
    fk_placements(model, data, q);
    rnea_from_placements(model, data, v, a, f_ext, gravity);
}

/// The RNEA on the current `liMi` (no input check); leaves the body velocities in `data.v`.
pub(crate) fn rnea_from_placements(model: &Model, data: &mut Data, v: Option<&[f64]>, a: Option<&[f64]>, f_ext: Option<&[Force]>, gravity: bool) {
    data.v[0] = Motion::zero();
    data.a_gf[0] = if gravity { -model.gravity } else { Motion::zero() };
    for i in 1..model.njoints {
        let iv = model.idx_v[i];
        let nvi = model.nvs[i];
        let p = model.parents[i];
        let li = data.liMi[i];
        let joint = &model.joints[i];
        let (vi, agf) = match v {
            Some(v) => {
                let vj = joint.motion(&v[iv..iv + nvi]);
                let vi = li.act_inv_motion(&data.v[p]) + vj;
                (vi, li.act_inv_motion(&data.a_gf[p]) + vi.cross(&vj))
            }
            None => (Motion::zero(), li.act_inv_motion(&data.a_gf[p])),
        };
        let agf = match a {
            Some(a) => agf + joint.motion(&a[iv..iv + nvi]),
            None => agf,
        };
        data.v[i] = vi;
        data.a_gf[i] = agf;
        let y = &model.inertias[i];
        let mut f = y.mul_motion(&agf) + vi.cross_force(&y.mul_motion(&vi));
        if let Some(fe) = f_ext {
            f -= fe[i];
        }
        data.f[i] = f;
    }
    for i in (1..model.njoints).rev() {
        let iv = model.idx_v[i];
        let nvi = model.nvs[i];
        let fi = data.f[i];
        project_force(&model.joints[i], &fi, &mut data.tau.as_mut_slice()[iv..iv + nvi]);
        if let Some(a) = a {
            for k in iv..iv + nvi {
                data.tau[k] += model.armature[k] * a[k];
            }
        }
        let p = model.parents[i];
        if p > 0 {
            let fp = data.liMi[i].act_force(&fi);
            data.f[p] += fp;
        }
    }
}

/// Nonlinear effects `b(q, q̇)` (Coriolis, centrifugal and gravity), in `data.nle`.
pub fn nonlinear_effects<'d>(model: &Model, data: &'d mut Data, q: &[f64], v: &[f64]) -> Result<&'d [f64]> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    rnea_unchecked(model, data, q, Some(v), None, None, true);
    data.nle.copy_from(&data.tau);
    Ok(data.nle.as_slice())
}

/// Generalized gravity `g(q)`, in `data.g`.
pub fn generalized_gravity<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d [f64]> {
    model.check_q(q)?;
    data.check(model)?;
    rnea_unchecked(model, data, q, None, None, None, true);
    data.g.copy_from(&data.tau);
    Ok(data.g.as_slice())
}
