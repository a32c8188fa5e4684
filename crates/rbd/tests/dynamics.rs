//! Inverse / forward dynamics consistency and the mass matrix.
//!
//! Tolerances (all relative, `‖err‖ ≤ tol · max(1, scale)`):
//! * `RNEA(q, v, ABA(q, v, τ)) = τ`: 1e-9, scale `‖τ‖ + ‖b‖` (the magnitudes cancelled inside);
//! * `ABA = M⁻¹(τ − b)` (dense Cholesky solve): 1e-9, scale `‖q̈‖`;
//! * `M` symmetric: `max|M − Mᵀ| ≤ 1e-13 · max|M|`; `M = Σ J_iᵀ Y_i J_i`: 1e-12 · max|M|.
mod common;
use common::*;
use nalgebra::DMatrix;
use osid_rbd::*;

const N_CONFIGS: u64 = 5;

/// Per-joint external forces (local joint frames), the universe's entry zero.
fn random_fext(m: &Model, r: &mut rand_chacha::ChaCha8Rng) -> Vec<Force> {
    let mut f: Vec<Force> = (0..m.njoints).map(|_| rand_force(r, 20.0)).collect();
    f[0] = Force::zero();
    f
}

#[test]
fn rnea_inverts_aba_with_and_without_external_forces() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(10);
        for it in 0..N_CONFIGS {
            let (q, v) = random_state(&m, &mut r, 2.0);
            let tau = rand_vec(&mut r, m.nv, 30.0);
            for fext in [None, Some(random_fext(&m, &mut r))] {
                let fe = fext.as_deref();
                let b = nonlinear_effects(&m, &mut d, &q, &v).unwrap().to_vec();
                let a = aba(&m, &mut d, &q, &v, &tau, fe).unwrap().to_vec();
                let tau2 = rnea(&m, &mut d, &q, &v, &a, fe).unwrap().to_vec();
                let e = dist(&tau2, &tau);
                let s = (norm(&tau) + norm(&b)).max(1.0);
                assert!(e <= 1e-9 * s, "{name} #{it} fext={}: ‖RNEA(ABA(τ)) − τ‖ = {e:.3e} (scale {s:.3e})", fe.is_some());
            }
        }
    }
}

#[test]
fn aba_equals_dense_solve_of_crba_and_nle() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(11);
        for _ in 0..N_CONFIGS {
            let (q, v) = random_state(&m, &mut r, 2.0);
            let tau = rand_vec(&mut r, m.nv, 30.0);
            let mm = crba(&m, &mut d, &q).unwrap().clone();
            let b = nonlinear_effects(&m, &mut d, &q, &v).unwrap().to_vec();
            let rhs = dvec(&tau) - dvec(&b);
            let want = mm.clone().cholesky().expect("M SPD").solve(&rhs);
            let a = aba(&m, &mut d, &q, &v, &tau, None).unwrap().to_vec();
            assert_close(&format!("{name} ABA vs M⁻¹(τ − b)"), &a, want.as_slice(), 1e-9);
            // nle = RNEA(q, v, 0), g = RNEA(q, 0, 0); RNEA(q, v, a) = M a + b (1e-10 relative to ‖b‖+‖Ma‖).
            let zeros = vec![0.0; m.nv];
            let b2 = rnea(&m, &mut d, &q, &v, &zeros, None).unwrap().to_vec();
            assert_close(&format!("{name} nle"), &b, &b2, 1e-13);
            let g = generalized_gravity(&m, &mut d, &q).unwrap().to_vec();
            let g2 = rnea(&m, &mut d, &q, &zeros, &zeros, None).unwrap().to_vec();
            assert_close(&format!("{name} g"), &g, &g2, 1e-13);
            let acc = rand_vec(&mut r, m.nv, 3.0);
            let t = rnea(&m, &mut d, &q, &v, &acc, None).unwrap().to_vec();
            let want = &mm * dvec(&acc) + dvec(&b);
            assert_close(&format!("{name} RNEA = M a + b"), &t, want.as_slice(), 1e-10);
        }
    }
}

/// RNEA with `f_ext` subtracts the generalized forces `Σ_i J_iᵀ f_i`, with `J_i` the LOCAL Jacobian
/// of joint `i`'s own frame (Pinocchio's convention: `f_ext` in the local joint frames).
#[test]
fn external_forces_enter_as_local_jacobian_transpose() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(12);
        let (q, v) = random_state(&m, &mut r, 1.0);
        let a = rand_vec(&mut r, m.nv, 1.0);
        let fext = random_fext(&m, &mut r);
        let t0 = rnea(&m, &mut d, &q, &v, &a, None).unwrap().to_vec();
        let t1 = rnea(&m, &mut d, &q, &v, &a, Some(&fext)).unwrap().to_vec();
        forward_kinematics(&m, &mut d, &q).unwrap();
        let mut jtf = nalgebra::DVector::zeros(m.nv);
        for j in 1..m.njoints {
            let fr = m
                .frames
                .iter()
                .position(|f| f.name == m.names[j] && f.parent_joint == j && f.kind == FrameKind::Joint)
                .expect("joint frame");
            let jl = frame_jacobian(&m, &d, fr, ReferenceFrame::Local);
            jtf += jl.transpose() * nalgebra::DVector::from_column_slice(&f6(&fext[j]));
        }
        let want = dvec(&t0) - jtf;
        assert_close(&format!("{name} RNEA f_ext"), &t1, want.as_slice(), 1e-11);
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_a_jacobian_sum() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(13);
        for _ in 0..N_CONFIGS {
            let q = random_configuration(&m, &mut r);
            let mm = crba(&m, &mut d, &q).unwrap().clone();
            let scale = max_abs(&mm);
            let asym = max_abs(&(&mm - mm.transpose()));
            assert!(asym <= 1e-13 * scale, "{name}: M asymmetric by {asym:.3e} (max |M| = {scale:.3e})");
            let chol = mm.clone().cholesky();
            assert!(chol.is_some(), "{name}: Cholesky of M failed");
            let ev = mm.clone().symmetric_eigenvalues();
            let min = ev.iter().cloned().fold(f64::INFINITY, f64::min);
            assert!(min > 0.0, "{name}: smallest eigenvalue of M is {min}");
            // M = Σ_i J_iᵀ Y_i J_i with J_i the LOCAL Jacobian of joint i's frame.
            forward_kinematics(&m, &mut d, &q).unwrap();
            let mut sum = DMatrix::zeros(m.nv, m.nv);
            for j in 1..m.njoints {
                let fr = m.frames.iter().position(|f| f.parent_joint == j && f.kind == FrameKind::Joint).unwrap();
                let jl = frame_jacobian(&m, &d, fr, ReferenceFrame::Local);
                let y = m.inertias[j].matrix();
                let y = DMatrix::from_column_slice(6, 6, y.as_slice());
                sum += jl.transpose() * y * &jl;
            }
            let e = max_abs(&(&sum - &mm));
            assert!(e <= 1e-12 * scale, "{name}: ‖M − Σ JᵀYJ‖ = {e:.3e}");
        }
    }
}

/// Armature is added to the diagonal of M and is consistent across CRBA / RNEA / ABA.
#[test]
fn armature_is_consistent() {
    let m0 = synth(true);
    let mut r = rng(14);
    let arm = rand_vec(&mut r, m0.nv, 1.0).iter().map(|x| x.abs() * 0.1).collect::<Vec<_>>();
    let m = m0.with_armature(&arm).unwrap();
    let mut d = m.create_data();
    let mut d0 = m0.create_data();
    let (q, v) = random_state(&m, &mut r, 1.0);
    let tau = rand_vec(&mut r, m.nv, 10.0);
    let mm = crba(&m, &mut d, &q).unwrap().clone();
    let mm0 = crba(&m0, &mut d0, &q).unwrap().clone();
    let diff = &mm - &mm0 - DMatrix::from_diagonal(&dvec(&arm));
    assert!(max_abs(&diff) < 1e-14);
    let a = aba(&m, &mut d, &q, &v, &tau, None).unwrap().to_vec();
    let t = rnea(&m, &mut d, &q, &v, &a, None).unwrap().to_vec();
    assert_close("armature RNEA(ABA)", &t, &tau, 1e-10);
    assert!(matches!(m0.with_armature(&[0.0]), Err(RbdError::WrongLength { what: "armature", .. })));
    let mut neg = arm.clone();
    neg[2] = -1.0;
    assert!(matches!(m0.with_armature(&neg), Err(RbdError::InvalidArgument(s)) if s.contains("armature[2]")));
}
