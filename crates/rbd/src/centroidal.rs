//! Centroidal momentum (Orin, Goswami & Lee 2013): `h_g = A_g(q) q̇`, the robot's linear and
//! angular momentum about its CoM in world axes (linear first, as Pinocchio's `Ag`), and its drift
//! `Ȧ_g q̇`.
//!
//! ```text
//! oY_i^c = Σ_{k ∈ subtree(i)} oM_k · I_k                     (composite inertia, world frame)
//! (f, n) = oY_j^c · (oM_j S_j[:, k])                          (momentum at the world origin)
//! A_g[:, k] = (f, n − c × f)                                  (shifted to the CoM)
//! ḣ_o = Σ_i oM_i · (I_i a_i + v_i ×* I_i v_i)   at q̈ = 0, no gravity;   ḣ_g = (ḣ_o,lin, ḣ_o,ang − c × ḣ_o,lin)
//! ```
use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{fk_accelerations, fk_placements, fk_velocities};
use crate::model::{Model, check_vector};
use crate::spatial::{Force, OriginInertia};

/// Centroidal momentum matrix into `data.Ag` (6 × nv); also sets `data.com[0]`.
pub fn centroidal_map<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d nalgebra::DMatrix<f64>> {
    model.check_q(q)?;
    data.check(model)?;
    fk_placements(model, data, q);
    centroidal_map_from_placements(model, data);
    Ok(&data.Ag)
}

/// `A_g` from the current placements.
pub fn centroidal_map_from_placements(model: &Model, data: &mut Data) {
    crate::crba::world_composite_inertias(model, data);
    let c = data.oYcrb[0].h / data.oYcrb[0].mass;
    data.com[0] = c;
    data.mass[0] = data.oYcrb[0].mass;
    for j in 1..model.njoints {
        let iv = model.idx_v[j];
        for k in 0..model.nvs[j] {
            let w = model.joints[j].world_subspace_col(&data.oMi[j], k);
            let h = data.oYcrb[j].mul_motion(&w);
            let ang = h.angular - c.cross(&h.linear);
            let col = data.Ag.column_mut(iv + k);
            let dst = col.data.into_slice_mut();
            dst[..3].copy_from_slice(h.linear.as_slice());
            dst[3..6].copy_from_slice(ang.as_slice());
        }
    }
}

/// Centroidal momentum `h_g` (in `data.hg`) and its drift `Ȧ_g q̇` (in `data.dhg`); also `A_g`.
pub fn centroidal_momentum_drift(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<(Force, Force)> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    fk_placements(model, data, q);
    fk_velocities(model, data, v);
    fk_accelerations(model, data, v, None);
    centroidal_map_from_placements(model, data);
    let c = data.com[0];
    let mut h = Force::zero();
    let mut dh = Force::zero();
    for i in 1..model.njoints {
        let y = &model.inertias[i];
        let vi = data.v[i];
        let hi = y.mul_motion(&vi);
        h += data.oMi[i].act_force(&hi);
        let fi = y.mul_motion(&data.a[i]) + vi.cross_force(&hi);
        dh += data.oMi[i].act_force(&fi);
    }
    data.hg = Force { linear: h.linear, angular: h.angular - c.cross(&h.linear) };
    data.dhg = Force { linear: dh.linear, angular: dh.angular - c.cross(&dh.linear) };
    Ok((data.hg, data.dhg))
}

/// A body's inertia about the world origin in world axes, `(m, m p, R I_c Rᵀ − m [p]×²)` with
/// `p = oMi · c` its world CoM (the symmetric product computed once per entry).
#[inline]
pub(crate) fn world_origin_inertia(x: &crate::spatial::SE3, y: &crate::spatial::Inertia) -> OriginInertia {
    let r = &x.rotation;
    let p = x.act_point(&y.lever);
    let t = r * y.rotational;
    let mut io = crate::spatial::Mat3::zeros();
    for a in 0..3 {
        for b in a..3 {
            let v = t[(a, 0)] * r[(b, 0)] + t[(a, 1)] * r[(b, 1)] + t[(a, 2)] * r[(b, 2)] - y.mass * p[a] * p[b];
            io[(a, b)] = v;
            io[(b, a)] = v;
        }
    }
    let d = y.mass * p.norm_squared();
    io[(0, 0)] += d;
    io[(1, 1)] += d;
    io[(2, 2)] += d;
    OriginInertia { mass: y.mass, h: p * y.mass, io }
}
