//! Every quantity an inverse-dynamics tick needs from `(q, v)`, with one forward pass of the
//! placements (Pinocchio's `computeAllTerms`): calling [`crate::crba`],
//! [`crate::nonlinear_effects`], [`crate::center_of_mass_drift`] and
//! [`crate::jacobian_com_from_placements`] one after the other computes the placements three
//! times, the velocities twice and the subtree CoMs twice.
//!
//! After [`compute_all_terms`], `data` holds:
//!
//! | field | quantity |
//! |---|---|
//! | `liMi`, `oMi` | joint placements (parent-relative, world) |
//! | `M` | joint-space inertia `M(q)` (3.17), both triangles (CRBA) |
//! | `nle` | `b(q, v)`: Coriolis, centrifugal and gravity terms (RNEA with `q̈ = 0`) |
//! | `v` | body velocities (local) |
//! | `a` | body bias accelerations at `q̈ = 0`, without gravity (the state the drifts `J̇ q̇` read) |
//! | `com`, `mass` | subtree CoMs (world) and masses; `com[0]` is the robot's CoM |
//! | `vcom`, `acom` | CoM velocity and drift `J̇_com q̇` |
//! | `Jcom` | CoM Jacobian (3 × nv) |
//!
//! The numbers are bit-for-bit those of the separate calls (the same kernels in the same order;
//! tested).
use crate::com::{com_derivatives, jacobian_com_from_subtree_coms, subtree_coms};
use crate::crba::crba_from_placements;
use crate::data::Data;
use crate::error::Result;
use crate::kinematics::{fk_accelerations, fk_placements};
use crate::model::{Model, check_vector};
use crate::rnea::rnea_from_placements;

/// Computes `M`, `b`, the kinematics (placements, velocities, bias accelerations), the CoM, its
/// velocity, drift and Jacobian into `data` (see the module table). Checks `q` and `v`.
pub fn compute_all_terms(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    mass_matrix_and_bias(model, data, q, v)?;
    // `data.v` is the RNEA's forward velocities, the same recursion as `fk_velocities`.
    fk_accelerations(model, data, v, None);
    subtree_coms(model, data);
    com_derivatives(model, data, true, true);
    jacobian_com_from_subtree_coms(model, data);
    Ok(())
}

/// `M(q)` into `data.M` and `b(q, v)` into `data.nle`, with one forward pass of the placements
/// (a time stepper's terms: [`crate::crba`] then [`crate::nonlinear_effects`] compute the
/// placements twice). Leaves `oMi`, `liMi`, the joint Jacobians `J` and the body velocities `v`
/// as those calls do, bit for bit. Checks `q` and `v`.
pub fn mass_matrix_and_bias(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> Result<()> {
    model.check_q(q)?;
    data.check(model)?;
    check_vector("v", v, model.nv)?;
    fk_placements(model, data, q);
    crba_from_placements(model, data);
    rnea_from_placements(model, data, Some(v), None, None, true);
    data.nle.copy_from(&data.tau);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{UrdfOptions, center_of_mass_drift, crba, jacobian_com_from_placements, nonlinear_effects};

    /// Bit-for-bit equal to the separate algorithms on hrp2c at random states.
    #[test]
    fn equals_the_separate_calls() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/hrp2c/hrp2c.urdf");
        let m = Model::from_urdf_file(path, &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap();
        let mut rng = 12345u64;
        let mut next = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((rng >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..20 {
            let mut q = crate::neutral(&m);
            for x in q.iter_mut().take(3) {
                *x = next();
            }
            let quat: Vec<f64> = (0..4).map(|_| next()).collect();
            let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
            for k in 0..4 {
                q[3 + k] = quat[k] / n;
            }
            for x in q.iter_mut().skip(7) {
                *x = next();
            }
            let v: Vec<f64> = (0..m.nv).map(|_| 3.0 * next()).collect();
            let mut d1 = m.create_data();
            crba(&m, &mut d1, &q).unwrap();
            nonlinear_effects(&m, &mut d1, &q, &v).unwrap();
            center_of_mass_drift(&m, &mut d1, &q, &v).unwrap();
            jacobian_com_from_placements(&m, &mut d1);
            let mut d2 = m.create_data();
            compute_all_terms(&m, &mut d2, &q, &v).unwrap();
            assert_eq!(d1.M, d2.M);
            assert_eq!(d1.nle, d2.nle);
            let mut d3 = m.create_data();
            mass_matrix_and_bias(&m, &mut d3, &q, &v).unwrap();
            assert_eq!((&d1.M, &d1.nle, &d1.J), (&d3.M, &d3.nle, &d3.J));
            assert_eq!(d1.Jcom, d2.Jcom);
            assert_eq!((d1.vcom, d1.acom), (d2.vcom, d2.acom));
            assert_eq!(d1.com, d2.com);
            for i in 0..m.njoints {
                assert_eq!(d1.oMi[i].translation, d2.oMi[i].translation);
                assert_eq!(d1.oMi[i].rotation, d2.oMi[i].rotation);
                assert_eq!(d1.v[i].linear, d2.v[i].linear);
                assert_eq!(d1.v[i].angular, d2.v[i].angular);
                assert_eq!(d1.a[i].linear, d2.a[i].linear);
                assert_eq!(d1.a[i].angular, d2.a[i].angular);
            }
        }
        // Bad input is a typed error.
        let mut d = m.create_data();
        let mut q = crate::neutral(&m);
        q[8] = f64::NAN;
        assert!(compute_all_terms(&m, &mut d, &q, &vec![0.0; m.nv]).is_err());
        assert!(compute_all_terms(&m, &mut d, &crate::neutral(&m), &[0.0; 3]).is_err());
        assert!(mass_matrix_and_bias(&m, &mut d, &q, &vec![0.0; m.nv]).is_err());
        assert!(mass_matrix_and_bias(&m, &mut d, &crate::neutral(&m), &[0.0; 3]).is_err());
    }
}
