//! Configuration-space operations on the joint Lie groups (Pinocchio's `integrate`,
//! `difference`, `neutral`, `randomConfiguration`).
//!
//! * free-flyer (SE(3)): `q ⊕ v = q · exp6(v)` with `v` the body-frame twist (the quaternion is
//!   updated by `quat ⊗ exp(ω)` and renormalised); `q1 ⊖ q0 = log6(q0⁻¹ q1)`;
//! * revolute-unbounded (SO(2) as `(cos, sin)`): rotation by `v`; difference is the signed angle;
//! * revolute, prismatic: Euclidean.
use crate::error::{RbdError, Result};
use crate::joint::JointKind;
use crate::model::{Model, check_vector};
use crate::spatial::{Motion, exp6, log6, quat_exp};
use rand::Rng;

fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    // (x, y, z, w) Hamilton product a ⊗ b.
    let (ax, ay, az, aw) = (a[0], a[1], a[2], a[3]);
    let (bx, by, bz, bw) = (b[0], b[1], b[2], b[3]);
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

/// The neutral configuration (identity placement for the free-flyer, zero angles).
pub fn neutral(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq];
    for j in 1..model.njoints {
        let iq = model.idx_q[j];
        match model.joints[j] {
            JointKind::FreeFlyer => q[iq + 6] = 1.0,
            JointKind::RevoluteUnbounded { .. } => q[iq] = 1.0,
            _ => {}
        }
    }
    q
}

/// `q ⊕ v` into `out` (length nq). Checks inputs.
pub fn integrate(model: &Model, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<()> {
    model.check_q(q)?;
    check_vector("v", v, model.nv)?;
    if out.len() != model.nq {
        return Err(RbdError::WrongLength { what: "out", expected: model.nq, got: out.len() });
    }
    for j in 1..model.njoints {
        let iq = model.idx_q[j];
        let iv = model.idx_v[j];
        match model.joints[j] {
            JointKind::FreeFlyer => {
                let m0 = JointKind::FreeFlyer.transform(&q[iq..iq + 7]);
                let tw = Motion::from_slice(&v[iv..iv + 6]);
                let m1 = m0 * exp6(&tw);
                let nq0 = (q[iq + 3].powi(2) + q[iq + 4].powi(2) + q[iq + 5].powi(2) + q[iq + 6].powi(2)).sqrt();
                let q0 = [q[iq + 3] / nq0, q[iq + 4] / nq0, q[iq + 5] / nq0, q[iq + 6] / nq0];
                let mut q1 = quat_mul(q0, quat_exp(&tw.angular));
                let n = q1.iter().map(|x| x * x).sum::<f64>().sqrt();
                for x in q1.iter_mut() {
                    *x /= n;
                }
                out[iq..iq + 3].copy_from_slice(m1.translation.as_slice());
                out[iq + 3..iq + 7].copy_from_slice(&q1);
            }
            JointKind::RevoluteUnbounded { .. } => {
                let (c0, s0) = (q[iq], q[iq + 1]);
                let (s, c) = v[iv].sin_cos();
                let (c1, s1) = (c0 * c - s0 * s, s0 * c + c0 * s);
                let n = (c1 * c1 + s1 * s1).sqrt();
                out[iq] = c1 / n;
                out[iq + 1] = s1 / n;
            }
            _ => out[iq] = q[iq] + v[iv],
        }
    }
    Ok(())
}

/// `q1 ⊖ q0`: the velocity `v` with `q0 ⊕ v = q1`, into `out` (length nv).
pub fn difference(model: &Model, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<()> {
    model.check_q(q0)?;
    model.check_q(q1)?;
    if out.len() != model.nv {
        return Err(RbdError::WrongLength { what: "out", expected: model.nv, got: out.len() });
    }
    for j in 1..model.njoints {
        let iq = model.idx_q[j];
        let iv = model.idx_v[j];
        match model.joints[j] {
            JointKind::FreeFlyer => {
                let m0 = JointKind::FreeFlyer.transform(&q0[iq..iq + 7]);
                let m1 = JointKind::FreeFlyer.transform(&q1[iq..iq + 7]);
                let tw = log6(&m0.inv_mul(&m1));
                out[iv..iv + 3].copy_from_slice(tw.linear.as_slice());
                out[iv + 3..iv + 6].copy_from_slice(tw.angular.as_slice());
            }
            JointKind::RevoluteUnbounded { .. } => {
                let (c0, s0) = (q0[iq], q0[iq + 1]);
                let (c1, s1) = (q1[iq], q1[iq + 1]);
                out[iv] = (c0 * s1 - s0 * c1).atan2(c0 * c1 + s0 * s1);
            }
            _ => out[iv] = q1[iq] - q0[iq],
        }
    }
    Ok(())
}

/// A random configuration: uniform within the position limits of bounded joints, a uniform
/// random orientation for the free-flyer (its translation uniform in `[lo, hi]` if the model's
/// limits are finite, otherwise in `[−1, 1]³`), a uniform angle for continuous joints.
pub fn random_configuration<R: Rng + ?Sized>(model: &Model, rng: &mut R) -> Vec<f64> {
    let mut q = neutral(model);
    for j in 1..model.njoints {
        let iq = model.idx_q[j];
        match model.joints[j] {
            JointKind::FreeFlyer => {
                for k in 0..3 {
                    let (lo, hi) = (model.lower_position_limit[iq + k], model.upper_position_limit[iq + k]);
                    let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo <= hi { (lo, hi) } else { (-1.0, 1.0) };
                    q[iq + k] = lo + (hi - lo) * rng.random::<f64>();
                }
                // Uniform unit quaternion (Shoemake).
                let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
                let tau = std::f64::consts::TAU;
                let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                q[iq + 3] = a * (tau * u2).sin();
                q[iq + 4] = a * (tau * u2).cos();
                q[iq + 5] = b * (tau * u3).sin();
                q[iq + 6] = b * (tau * u3).cos();
            }
            JointKind::RevoluteUnbounded { .. } => {
                let t = std::f64::consts::TAU * (rng.random::<f64>() - 0.5);
                q[iq] = t.cos();
                q[iq + 1] = t.sin();
            }
            _ => {
                let (lo, hi) = (model.lower_position_limit[iq], model.upper_position_limit[iq]);
                let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo <= hi { (lo, hi) } else { (-std::f64::consts::PI, std::f64::consts::PI) };
                q[iq] = lo + (hi - lo) * rng.random::<f64>();
            }
        }
    }
    q
}
