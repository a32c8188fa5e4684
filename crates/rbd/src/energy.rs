//! Kinetic and potential energy (3.16)–(3.18): `K = ½ Σ_i v_iᵀ I_i v_i = ½ q̇ᵀ M q̇` and
//! `U = −Σ_i m_i gᵀ c_i` (world CoM of each body, `g = (0, 0, −9.81)`).
use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{fk_placements, fk_velocities};
use crate::model::{Model, check_vector};

/// Kinetic energy, in `data.kinetic_energy`.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<f64> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    fk_placements(model, data, q);
    fk_velocities(model, data, v);
    let mut k = 0.0;
    for i in 1..model.njoints {
        k += model.inertias[i].quad(&data.v[i]);
    }
    data.kinetic_energy = 0.5 * k;
    Ok(data.kinetic_energy)
}

/// Potential energy, in `data.potential_energy`.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64> {
    model.check_q(q)?;
    data.check(model)?;
    fk_placements(model, data, q);
    let mut u = 0.0;
    for i in 1..model.njoints {
        let y = &model.inertias[i];
        u -= y.mass * model.gravity.linear.dot(&data.oMi[i].act_point(&y.lever));
    }
    data.potential_energy = u;
    Ok(u)
}
