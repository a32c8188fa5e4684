//! The sparse factorization `M = Lᵀ D L`, `M⁻¹ = B Bᵀ` with `B = L⁻¹ D^{-½}`.
//!
//! Tolerances:
//! * `B Bᵀ M = I`: `max|B Bᵀ M − I| ≤ 1e-10 · max(1, κ(M) · 1e-6)` — i.e. a flat 1e-10 for every
//!   model whose condition number is below 1e6 (all of ours; the κ term only keeps the bound
//!   honest, since the error of any inverse grows like ε κ);
//! * the fast products against the same products with the dense `B` / `M⁻¹`: 1e-12 relative to
//!   the result's norm (they are the same arithmetic in another order);
//! * structure: exact (entries that must be zero are compared with `== 0.0`).
mod common;
use common::*;
use nalgebra::DMatrix;
use osid_rbd::*;

const N_CONFIGS: u64 = 3;

/// `anc[k][j]`: `j` is `k` or a dof-level ancestor of `k`.
fn ancestors(m: &Model) -> Vec<Vec<bool>> {
    let mut a = vec![vec![false; m.nv]; m.nv];
    for k in 0..m.nv {
        let mut i = k;
        loop {
            a[k][i] = true;
            if m.dof_parent[i] == usize::MAX {
                break;
            }
            i = m.dof_parent[i];
        }
    }
    a
}

fn cond(mm: &DMatrix<f64>) -> f64 {
    let ev = mm.clone().symmetric_eigenvalues();
    let (lo, hi) = ev.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &e| (l.min(e), h.max(e)));
    hi / lo
}

#[test]
fn whitening_factor_inverts_the_mass_matrix() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(20);
        for _ in 0..N_CONFIGS {
            let q = random_configuration(&m, &mut r);
            crba_ltdl(&m, &mut d, &q).unwrap();
            let mm = d.M.clone();
            let b = b_dense(&m, &d).unwrap();
            let e = max_abs(&(&b * b.transpose() * &mm - DMatrix::identity(m.nv, m.nv)));
            let k = cond(&mm);
            let tol = 1e-10 * (k * 1e-6).max(1.0);
            eprintln!("{name}: max|BBᵀM − I| = {e:.3e}, κ(M) = {k:.3e}");
            assert!(e <= tol, "{name}: max|BBᵀM − I| = {e:.3e} > {tol:.1e} (κ(M) = {k:.3e})");
            // B is lower triangular (exactly) with positive diagonal.
            for i in 0..m.nv {
                assert!(b[(i, i)] > 0.0);
                for j in i + 1..m.nv {
                    assert_eq!(b[(i, j)], 0.0, "{name}: B[{i},{j}] above the diagonal");
                }
            }
        }
    }
}

#[test]
fn factor_sparsity_follows_the_tree() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(21);
        let anc = ancestors(&m);
        let q = random_configuration(&m, &mut r);
        crba_ltdl(&m, &mut d, &q).unwrap();
        let n = m.nv;
        // Columns of B⁻¹ = D^{½} L from b_inv_mul on unit vectors, and of B from b_mul.
        let mut binv = DMatrix::zeros(n, n);
        let mut bm = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let mut x = e.clone();
            b_inv_mul(&m, &d, &mut x).unwrap();
            binv.set_column(j, &dvec(&x));
            b_mul(&m, &d, &mut e).unwrap();
            bm.set_column(j, &dvec(&e));
        }
        let mut off = 0;
        for k in 0..n {
            for j in 0..n {
                if !anc[k][j] {
                    assert_eq!(binv[(k, j)], 0.0, "{name}: B⁻¹[{k},{j}] ≠ 0 but dof {j} is not an ancestor of {k}");
                    assert_eq!(bm[(k, j)], 0.0, "{name}: B[{k},{j}] ≠ 0 but dof {j} is not an ancestor of {k}");
                } else if k != j && binv[(k, j)] != 0.0 {
                    off += 1;
                }
            }
        }
        // The pattern is not trivially diagonal: ancestor pairs do fill in (generic configuration).
        assert!(off > 0, "{name}: B⁻¹ unexpectedly diagonal");
        // B⁻¹ B = I (round-off).
        let e = max_abs(&(&binv * &bm - DMatrix::identity(n, n)));
        assert!(e < 1e-10, "{name}: B⁻¹ B − I = {e:.3e}");
        // M = B⁻ᵀ B⁻¹ (round-off relative to max|M|).
        let e = max_abs(&(binv.transpose() * &binv - &d.M));
        assert!(e <= 1e-12 * max_abs(&d.M), "{name}: B⁻ᵀB⁻¹ − M = {e:.3e}");
    }
}

#[test]
fn fast_products_agree_with_dense_ones() {
    for (name, m) in models() {
        let mut d = m.create_data();
        let mut r = rng(22);
        for _ in 0..N_CONFIGS {
            let q = random_configuration(&m, &mut r);
            crba_ltdl(&m, &mut d, &q).unwrap();
            let n = m.nv;
            let b = b_dense(&m, &d).unwrap();
            let binv = b.clone().try_inverse().unwrap();
            let minv = d.M.clone().cholesky().unwrap().inverse();
            let x = rand_vec(&mut r, n, 1.0);
            let check = |what: &str, f: fn(&Model, &Data, &mut [f64]) -> Result<()>, dense: &DMatrix<f64>| {
                let mut y = x.clone();
                f(&m, &d, &mut y).unwrap();
                let want = dense * dvec(&x);
                let e = dist(&y, want.as_slice());
                assert!(e <= 1e-10 * norm(want.as_slice()).max(1.0), "{name} {what}: error {e:.3e}");
            };
            check("b_mul", b_mul, &b);
            check("bt_mul", bt_mul, &b.transpose());
            check("b_inv_mul", b_inv_mul, &binv);
            check("b_inv_t_mul", b_inv_t_mul, &binv.transpose());
            check("minv_mul", minv_mul, &minv);
            // Matrix versions, column by column (X has nv rows, 4 columns).
            let xm = DMatrix::from_fn(n, 4, |_, _| 0.0) + DMatrix::from_column_slice(n, 4, &rand_vec(&mut r, 4 * n, 1.0));
            type MatOp = fn(&Model, &Data, &mut DMatrix<f64>) -> Result<()>;
            for (what, f, dense) in [
                ("b_mul_mat", b_mul_mat as MatOp, b.clone()),
                ("bt_mul_mat", bt_mul_mat as MatOp, b.transpose()),
                ("b_inv_mul_mat", b_inv_mul_mat as MatOp, binv.clone()),
                ("b_inv_t_mul_mat", b_inv_t_mul_mat as MatOp, binv.transpose()),
            ] {
                let mut y = xm.clone();
                f(&m, &d, &mut y).unwrap();
                let want = &dense * &xm;
                let e = max_abs(&(&y - &want));
                assert!(e <= 1e-10 * max_abs(&want).max(1.0), "{name} {what}: error {e:.3e}");
            }
            // Right products on a Jacobian (6 × nv): J B and J Bᵀ.
            let f = *test_frames(&m).last().unwrap();
            forward_kinematics(&m, &mut d, &q).unwrap();
            let j = frame_jacobian(&m, &d, f, ReferenceFrame::LocalWorldAligned);
            let mut jb = j.clone();
            mul_b_right(&m, &d, &mut jb).unwrap();
            let want = &j * &b;
            assert!(max_abs(&(&jb - &want)) <= 1e-10 * max_abs(&want).max(1.0), "{name} mul_b_right");
            let mut jbt = j.clone();
            mul_bt_right(&m, &d, &mut jbt).unwrap();
            let want = &j * b.transpose();
            assert!(max_abs(&(&jbt - &want)) <= 1e-10 * max_abs(&want).max(1.0), "{name} mul_bt_right");
            // (J B)(J B)ᵀ = J M⁻¹ Jᵀ, the operational-space inverse inertia.
            let lam_inv = &j * &minv * j.transpose();
            assert!(max_abs(&(&jb * jb.transpose() - &lam_inv)) <= 1e-10 * max_abs(&lam_inv).max(1.0));
        }
    }
}

#[test]
fn products_need_a_factorization_and_the_right_sizes() {
    let m = synth(true);
    let mut d = m.create_data();
    let mut x = vec![1.0; m.nv];
    let e = b_mul(&m, &d, &mut x).unwrap_err();
    assert!(matches!(e, RbdError::InvalidArgument(ref s) if s.contains("ltdl_factorize")), "{e}");
    crba_ltdl(&m, &mut d, &neutral(&m)).unwrap();
    let mut short = vec![1.0; m.nv - 1];
    let e = minv_mul(&m, &d, &mut short).unwrap_err();
    assert!(matches!(e, RbdError::WrongLength { expected, got, .. } if expected == m.nv && got == m.nv - 1), "{e}");
    let mut jw = DMatrix::zeros(6, m.nv + 1);
    assert!(matches!(mul_b_right(&m, &d, &mut jw), Err(RbdError::WrongLength { .. })));
    let mut xw = DMatrix::zeros(m.nv + 2, 3);
    assert!(matches!(b_mul_mat(&m, &d, &mut xw), Err(RbdError::WrongLength { .. })));
    // A massless moving body (allowed by the option) makes M singular: the factorization says so.
    let urdf = r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <link name="b"/><joint name="jb" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    let opts = UrdfOptions { allow_massless_bodies: true, ..Default::default() };
    let m = Model::from_urdf_str(urdf, &opts).unwrap();
    let mut d = m.create_data();
    let e = crba_ltdl(&m, &mut d, &neutral(&m)).unwrap_err();
    assert!(matches!(e, RbdError::NotPositiveDefinite { .. }), "{e}");
    assert!(matches!(aba(&m, &mut d, &[0.0], &[0.0], &[0.0], None), Err(RbdError::NotPositiveDefinite { .. })));
}
