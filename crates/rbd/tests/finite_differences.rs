//! Analytic kinematic derivatives against central finite differences along `q(t) = q ⊕ t v`.
//!
//! Step `H = 1e-6`; a central difference then has truncation error `O(H²) ≈ 1e-12` and
//! round-off `≈ ε · |x| / H ≈ 1e-10` relative, so the tolerance `TOL = 1e-6` relative
//! (`‖analytic − fd‖ ≤ TOL · max(1, ‖analytic‖)`) leaves a wide margin while still catching any
//! wrong term (a wrong sign or a missing cross product gives errors of order 1).
mod common;
use common::*;
use nalgebra::DMatrix;
use osid_rbd::spatial::{Vec3, log3};
use osid_rbd::*;

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;
const N_CONFIGS: u64 = 3;

/// World placement of a frame at `q`.
fn placement(m: &Model, d: &mut Data, q: &[f64], frame: usize) -> SE3 {
    forward_kinematics(m, d, q).unwrap();
    frame_placement(m, d, frame)
}

fn jac(m: &Model, d: &mut Data, q: &[f64], frame: usize, r: ReferenceFrame) -> DMatrix<f64> {
    forward_kinematics(m, d, q).unwrap();
    frame_jacobian(m, d, frame, r)
}

fn mat_vec(a: &DMatrix<f64>, v: &[f64]) -> Vec<f64> {
    (a * dvec(v)).as_slice().to_vec()
}

fn v3(x: &Vec3) -> [f64; 3] {
    [x.x, x.y, x.z]
}

#[test]
fn frame_jacobians_match_finite_difference_velocity() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(1);
        for _ in 0..N_CONFIGS {
            let (q, v) = random_state(&m, &mut r, 1.0);
            let qp = integ(&m, &q, &scaled(&v, H));
            let qm = integ(&m, &q, &scaled(&v, -H));
            for f in test_frames(&m) {
                let fname = &m.frames[f].name;
                let mp = placement(&m, &mut d, &qp, f);
                let mm = placement(&m, &mut d, &qm, f);
                let m0 = placement(&m, &mut d, &q, f);
                // LOCAL_WORLD_ALIGNED: (ṗ, ω) with [ω]× ≈ log(R(h) R(−h)ᵀ) / 2h.
                let pdot = (mp.translation - mm.translation) / (2.0 * H);
                let omega = log3(&(mp.rotation * mm.rotation.transpose())) / (2.0 * H);
                let lwa_fd: Vec<f64> = v3(&pdot).into_iter().chain(v3(&omega)).collect();
                let lwa = mat_vec(&jac(&m, &mut d, &q, f, ReferenceFrame::LocalWorldAligned), &v);
                assert_close(&format!("{name} {fname} J_LWA v"), &lwa, &lwa_fd, TOL);
                // LOCAL = Rᵀ · LWA.
                let rt = m0.rotation.transpose();
                let local_fd: Vec<f64> = v3(&(rt * pdot)).into_iter().chain(v3(&(rt * omega))).collect();
                let local = mat_vec(&jac(&m, &mut d, &q, f, ReferenceFrame::Local), &v);
                assert_close(&format!("{name} {fname} J_LOCAL v"), &local, &local_fd, TOL);
                // WORLD: (ṗ − ω × p, ω).
                let world_fd: Vec<f64> =
                    v3(&(pdot - omega.cross(&m0.translation))).into_iter().chain(v3(&omega)).collect();
                let world = mat_vec(&jac(&m, &mut d, &q, f, ReferenceFrame::World), &v);
                assert_close(&format!("{name} {fname} J_WORLD v"), &world, &world_fd, TOL);
                // frame_velocity after forward_kinematics_v agrees with J v in each convention
                // (round-off only: 1e-12 relative).
                forward_kinematics_v(&m, &mut d, &q, &v).unwrap();
                for (rf, jv) in [
                    (ReferenceFrame::LocalWorldAligned, &lwa),
                    (ReferenceFrame::Local, &local),
                    (ReferenceFrame::World, &world),
                ] {
                    let fv = m6(&frame_velocity(&m, &d, f, rf));
                    assert_close(&format!("{name} {fname} frame_velocity {rf:?}"), &fv, jv, 1e-12);
                }
            }
        }
    }
}

/// `d/dt [J_LWA(q(t)) v]` with `q(t) = q ⊕ t v` (constant `v`, so `q̈ = 0`) equals the classical
/// acceleration in LOCAL_WORLD_ALIGNED after `forward_kinematics_drift`; LOCAL is its rotation
/// `Rᵀ ·` (round-off tolerance 1e-12).
#[test]
fn frame_drift_matches_finite_difference_of_jacobian_times_v() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(2);
        for _ in 0..N_CONFIGS {
            let (q, v) = random_state(&m, &mut r, 1.0);
            let qp = integ(&m, &q, &scaled(&v, H));
            let qm = integ(&m, &q, &scaled(&v, -H));
            for f in test_frames(&m) {
                let fname = &m.frames[f].name;
                let jp = mat_vec(&jac(&m, &mut d, &qp, f, ReferenceFrame::LocalWorldAligned), &v);
                let jm = mat_vec(&jac(&m, &mut d, &qm, f, ReferenceFrame::LocalWorldAligned), &v);
                let fd: Vec<f64> = jp.iter().zip(&jm).map(|(a, b)| (a - b) / (2.0 * H)).collect();
                forward_kinematics_drift(&m, &mut d, &q, &v).unwrap();
                let acc = m6(&frame_classical_acceleration(&m, &d, f, ReferenceFrame::LocalWorldAligned));
                assert_close(&format!("{name} {fname} LWA drift"), &acc, &fd, TOL);
                let rt = frame_placement(&m, &d, f).rotation.transpose();
                let local = frame_classical_acceleration(&m, &d, f, ReferenceFrame::Local);
                let want: Vec<f64> = v3(&(rt * Vec3::new(acc[0], acc[1], acc[2])))
                    .into_iter()
                    .chain(v3(&(rt * Vec3::new(acc[3], acc[4], acc[5]))))
                    .collect();
                assert_close(&format!("{name} {fname} LOCAL drift"), &m6(&local), &want, 1e-12);
            }
        }
    }
}

#[test]
fn com_jacobian_and_drift_match_finite_differences() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(3);
        for _ in 0..N_CONFIGS {
            let (q, v) = random_state(&m, &mut r, 1.0);
            let qp = integ(&m, &q, &scaled(&v, H));
            let qm = integ(&m, &q, &scaled(&v, -H));
            // J_com v = d/dt c(q ⊕ t v).
            let cp = center_of_mass(&m, &mut d, &qp, None, None).unwrap();
            let cm = center_of_mass(&m, &mut d, &qm, None, None).unwrap();
            let cdot_fd = v3(&((cp - cm) / (2.0 * H)));
            let jc = jacobian_center_of_mass(&m, &mut d, &q).unwrap().clone();
            let jcv = mat_vec(&jc, &v);
            assert_close(&format!("{name} J_com v"), &jcv, &cdot_fd, TOL);
            // center_of_mass with v gives the same ċ (round-off).
            center_of_mass(&m, &mut d, &q, Some(&v), None).unwrap();
            assert_close(&format!("{name} vcom"), &v3(&d.vcom), &jcv, 1e-12);
            // Drift: d/dt (J_com(q(t)) v) = center_of_mass_drift.
            let jp = mat_vec(&jacobian_center_of_mass(&m, &mut d, &qp).unwrap().clone(), &v);
            let jm = mat_vec(&jacobian_center_of_mass(&m, &mut d, &qm).unwrap().clone(), &v);
            let fd: Vec<f64> = jp.iter().zip(&jm).map(|(a, b)| (a - b) / (2.0 * H)).collect();
            let drift = center_of_mass_drift(&m, &mut d, &q, &v).unwrap();
            assert_close(&format!("{name} CoM drift"), &v3(&drift), &fd, TOL);
            // center_of_mass with a = 0 gives the same drift; with a, c̈ = J_com a + drift.
            let a = rand_vec(&mut r, m.nv, 1.0);
            center_of_mass(&m, &mut d, &q, Some(&v), Some(&a)).unwrap();
            let want = axpy(&mat_vec(&jc, &a), 1.0, &v3(&drift));
            assert_close(&format!("{name} acom"), &v3(&d.acom), &want, 1e-12);
        }
    }
}

#[test]
fn centroidal_map_and_drift_match_finite_differences() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(4);
        let mass = m.total_mass();
        for _ in 0..N_CONFIGS {
            let (q, v) = random_state(&m, &mut r, 1.0);
            let qp = integ(&m, &q, &scaled(&v, H));
            let qm = integ(&m, &q, &scaled(&v, -H));
            let ag = centroidal_map(&m, &mut d, &q).unwrap().clone();
            let h = mat_vec(&ag, &v);
            // Linear momentum = m ċ, ċ by finite differences of the CoM.
            let cp = center_of_mass(&m, &mut d, &qp, None, None).unwrap();
            let cm = center_of_mass(&m, &mut d, &qm, None, None).unwrap();
            let mcdot = v3(&((cp - cm) * (mass / (2.0 * H))));
            assert_close(&format!("{name} A_g v linear = m ċ"), &h[..3], &mcdot, TOL);
            // Angular momentum about the CoM: Σ_i oM_i · (I_i v_i), shifted to c (independent
            // evaluation from body velocities; round-off tolerance).
            forward_kinematics_v(&m, &mut d, &q, &v).unwrap();
            let c = center_of_mass(&m, &mut d, &q, None, None).unwrap();
            forward_kinematics_v(&m, &mut d, &q, &v).unwrap();
            let mut hw = Force::zero();
            for i in 1..m.njoints {
                hw += d.oMi[i].act_force(&m.inertias[i].mul_motion(&d.v[i]));
            }
            let ang = hw.angular - c.cross(&hw.linear);
            let want: Vec<f64> = v3(&hw.linear).into_iter().chain(v3(&ang)).collect();
            assert_close(&format!("{name} A_g v vs Σ body momenta"), &h, &want, 1e-12);
            // Drift: d/dt (A_g(q(t)) v) = centroidal_momentum_drift's dhg.
            let hp = mat_vec(&centroidal_map(&m, &mut d, &qp).unwrap().clone(), &v);
            let hm = mat_vec(&centroidal_map(&m, &mut d, &qm).unwrap().clone(), &v);
            let fd: Vec<f64> = hp.iter().zip(&hm).map(|(a, b)| (a - b) / (2.0 * H)).collect();
            let (hg, dhg) = centroidal_momentum_drift(&m, &mut d, &q, &v).unwrap();
            assert_close(&format!("{name} centroidal hg"), &f6(&hg), &h, 1e-12);
            assert_close(&format!("{name} centroidal drift"), &f6(&dhg), &fd, TOL);
        }
    }
}

/// `kinetic_energy = ½ vᵀ M v`, and the generalized gravity is the gradient of the potential:
/// `g(q) · v = d/dt U(q ⊕ t v)` (finite differences, TOL).
#[test]
fn energies_match_mass_matrix_and_gravity() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(5);
        for _ in 0..N_CONFIGS {
            let (q, v) = random_state(&m, &mut r, 1.0);
            let k = kinetic_energy(&m, &mut d, &q, &v).unwrap();
            let mm = crba(&m, &mut d, &q).unwrap().clone();
            let vmv = 0.5 * (dvec(&v).transpose() * &mm * dvec(&v))[0];
            assert!((k - vmv).abs() <= 1e-12 * vmv.abs().max(1.0), "{name}: K {k} vs ½vᵀMv {vmv}");
            let up = potential_energy(&m, &mut d, &integ(&m, &q, &scaled(&v, H))).unwrap();
            let um = potential_energy(&m, &mut d, &integ(&m, &q, &scaled(&v, -H))).unwrap();
            let g = generalized_gravity(&m, &mut d, &q).unwrap().to_vec();
            let gv: f64 = g.iter().zip(&v).map(|(a, b)| a * b).sum();
            let fd = (up - um) / (2.0 * H);
            assert!((gv - fd).abs() <= TOL * gv.abs().max(1.0), "{name}: g·v {gv} vs dU/dt {fd}");
        }
    }
}
