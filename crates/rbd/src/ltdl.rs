//! Sparse tree factorization of the mass matrix (Featherstone 2008, §6.3, "LTDL"):
//! `M = Lᵀ D L` with `L` unit lower triangular whose off-diagonal nonzeros are exactly the
//! (dof-level) ancestor pairs `(k, λ*(k))` of the kinematic tree, so no fill-in occurs.
//!
//! From it the thesis's whitening factor (3.38): `M⁻¹ = B Bᵀ` with
//! ```text
//! B = L⁻¹ D^{-½}   (lower triangular, free-flyer first),   B⁻¹ = D^{½} L,
//! Bᵀ = D^{-½} L⁻ᵀ,   B⁻ᵀ = Lᵀ D^{½}.
//! ```
//! Note the triangularity: `B` is **lower** triangular, the transpose of the thesis's upper
//! `B = L_chol⁻ᵀ`. Use the first form of (3.41), which holds for any invertible `B`.
//! Every product below costs `O(nv · depth)` and never forms `M⁻¹`.
use crate::data::Data;
use crate::error::{RbdError, Result};
use crate::model::Model;
use nalgebra::DMatrix;

const NONE: usize = usize::MAX;

/// Factorizes `data.M` (computed by [`crate::crba`]) in place of a private copy.
pub fn ltdl_factorize(model: &Model, data: &mut Data) -> Result<()> {
    data.check(model)?;
    let nv = model.nv;
    let lam = &model.dof_parent;
    let h = &mut data.ltdl;
    // Only the ancestor entries (k, i), i = λ*(k), and the diagonal are read and written.
    for k in 0..nv {
        h[(k, k)] = data.M[(k, k)];
        let mut i = lam[k];
        while i != NONE {
            h[(k, i)] = data.M[(k, i)];
            i = lam[i];
        }
    }
    for k in (0..nv).rev() {
        let dkk = h[(k, k)];
        if !(dkk > 0.0) || !dkk.is_finite() {
            data.ltdl_valid = false;
            return Err(RbdError::NotPositiveDefinite { index: k, pivot: dkk });
        }
        let mut i = lam[k];
        while i != NONE {
            let a = h[(k, i)] / dkk;
            let mut j = i;
            while j != NONE {
                let hkj = h[(k, j)];
                h[(i, j)] -= a * hkj;
                j = lam[j];
            }
            h[(k, i)] = a;
            i = lam[i];
        }
    }
    for k in 0..nv {
        data.d[k] = h[(k, k)];
        data.sqrt_d[k] = h[(k, k)].sqrt();
    }
    data.ltdl_valid = true;
    Ok(())
}

/// CRBA followed by the factorization.
pub fn crba_ltdl(model: &Model, data: &mut Data, q: &[f64]) -> Result<()> {
    crate::crba::crba(model, data, q)?;
    ltdl_factorize(model, data)
}

fn check(model: &Model, data: &Data, n: usize) -> Result<()> {
    data.check(model)?;
    if !data.ltdl_valid {
        return Err(RbdError::InvalidArgument("mass-matrix factorization not computed (call ltdl_factorize)".into()));
    }
    if n != model.nv {
        return Err(RbdError::WrongLength { what: "vector", expected: model.nv, got: n });
    }
    Ok(())
}

// In-place kernels on an indexed vector (slices, matrix columns and rows).
#[inline]
fn l_solve(lam: &[usize], h: &DMatrix<f64>, x: &mut (impl IndexVec + ?Sized)) {
    // L y = x, forward.
    for k in 0..lam.len() {
        let mut i = lam[k];
        let mut s = x.at(k);
        while i != NONE {
            s -= h[(k, i)] * x.at(i);
            i = lam[i];
        }
        x.put(k, s);
    }
}
#[inline]
fn lt_solve(lam: &[usize], h: &DMatrix<f64>, x: &mut (impl IndexVec + ?Sized)) {
    // Lᵀ y = x, backward.
    for k in (0..lam.len()).rev() {
        let xk = x.at(k);
        let mut i = lam[k];
        while i != NONE {
            let v = x.at(i) - h[(k, i)] * xk;
            x.put(i, v);
            i = lam[i];
        }
    }
}
#[inline]
fn l_mul(lam: &[usize], h: &DMatrix<f64>, x: &mut (impl IndexVec + ?Sized)) {
    // x ← L x (uses original values of ancestors: go from the leaves up).
    for k in (0..lam.len()).rev() {
        let mut i = lam[k];
        let mut s = x.at(k);
        while i != NONE {
            s += h[(k, i)] * x.at(i);
            i = lam[i];
        }
        x.put(k, s);
    }
}
#[inline]
fn lt_mul(lam: &[usize], h: &DMatrix<f64>, x: &mut (impl IndexVec + ?Sized)) {
    // x ← Lᵀ x.
    for k in 0..lam.len() {
        let xk = x.at(k);
        let mut i = lam[k];
        while i != NONE {
            let v = x.at(i) + h[(k, i)] * xk;
            x.put(i, v);
            i = lam[i];
        }
    }
}

/// Minimal indexed-vector abstraction (contiguous slices, matrix columns and rows).
pub(crate) trait IndexVec {
    fn at(&self, i: usize) -> f64;
    fn put(&mut self, i: usize, v: f64);
}
impl IndexVec for [f64] {
    #[inline]
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
    #[inline]
    fn put(&mut self, i: usize, v: f64) {
        self[i] = v
    }
}
struct Strided<'a> {
    data: &'a mut [f64],
    offset: usize,
    stride: usize,
}
impl IndexVec for Strided<'_> {
    #[inline]
    fn at(&self, i: usize) -> f64 {
        self.data[self.offset + i * self.stride]
    }
    #[inline]
    fn put(&mut self, i: usize, v: f64) {
        self.data[self.offset + i * self.stride] = v
    }
}

#[derive(Clone, Copy)]
enum Op {
    B,
    Bt,
    BInv,
    BInvT,
}

fn apply(op: Op, model: &Model, data: &Data, x: &mut (impl IndexVec + ?Sized)) {
    let lam = &model.dof_parent[..];
    let h = &data.ltdl;
    let nv = model.nv;
    match op {
        Op::B => {
            for k in 0..nv {
                x.put(k, x.at(k) / data.sqrt_d[k]);
            }
            l_solve(lam, h, x);
        }
        Op::Bt => {
            lt_solve(lam, h, x);
            for k in 0..nv {
                x.put(k, x.at(k) / data.sqrt_d[k]);
            }
        }
        Op::BInv => {
            l_mul(lam, h, x);
            for k in 0..nv {
                x.put(k, x.at(k) * data.sqrt_d[k]);
            }
        }
        Op::BInvT => {
            for k in 0..nv {
                x.put(k, x.at(k) * data.sqrt_d[k]);
            }
            lt_mul(lam, h, x);
        }
    }
}

fn apply_vec(op: Op, model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    check(model, data, x.len())?;
    apply(op, model, data, x);
    Ok(())
}

/// `x ← B x`.
pub fn b_mul(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    apply_vec(Op::B, model, data, x)
}
/// `x ← Bᵀ x`.
pub fn bt_mul(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    apply_vec(Op::Bt, model, data, x)
}
/// `x ← B⁻¹ x`.
pub fn b_inv_mul(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    apply_vec(Op::BInv, model, data, x)
}
/// `x ← B⁻ᵀ x`.
pub fn b_inv_t_mul(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    apply_vec(Op::BInvT, model, data, x)
}
/// `x ← M⁻¹ x = B Bᵀ x`.
pub fn minv_mul(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    apply_vec(Op::Bt, model, data, x)?;
    apply_vec(Op::B, model, data, x)
}

fn apply_cols(op: Op, model: &Model, data: &Data, x: &mut DMatrix<f64>) -> Result<()> {
    check(model, data, x.nrows())?;
    let nr = x.nrows();
    let nc = x.ncols();
    let s = x.as_mut_slice();
    for c in 0..nc {
        apply(op, model, data, &mut s[c * nr..(c + 1) * nr]);
    }
    Ok(())
}
fn apply_rows(op: Op, model: &Model, data: &Data, x: &mut DMatrix<f64>) -> Result<()> {
    check(model, data, x.ncols())?;
    let nr = x.nrows();
    let s = x.as_mut_slice();
    for r in 0..nr {
        let mut v = Strided { data: &mut *s, offset: r, stride: nr };
        apply(op, model, data, &mut v);
    }
    Ok(())
}

/// `X ← B X` (X has nv rows).
pub fn b_mul_mat(model: &Model, data: &Data, x: &mut DMatrix<f64>) -> Result<()> {
    apply_cols(Op::B, model, data, x)
}
/// `X ← Bᵀ X`.
pub fn bt_mul_mat(model: &Model, data: &Data, x: &mut DMatrix<f64>) -> Result<()> {
    apply_cols(Op::Bt, model, data, x)
}
/// `X ← B⁻¹ X`.
pub fn b_inv_mul_mat(model: &Model, data: &Data, x: &mut DMatrix<f64>) -> Result<()> {
    apply_cols(Op::BInv, model, data, x)
}
/// `X ← B⁻ᵀ X`.
pub fn b_inv_t_mul_mat(model: &Model, data: &Data, x: &mut DMatrix<f64>) -> Result<()> {
    apply_cols(Op::BInvT, model, data, x)
}
/// `J ← J B` (J has nv columns), e.g. `G = J_c B` of (3.38).
pub fn mul_b_right(model: &Model, data: &Data, j: &mut DMatrix<f64>) -> Result<()> {
    // (J B)ᵀ = Bᵀ Jᵀ: apply Bᵀ to every row.
    apply_rows(Op::Bt, model, data, j)
}
/// `J ← J Bᵀ` (J has nv columns).
pub fn mul_bt_right(model: &Model, data: &Data, j: &mut DMatrix<f64>) -> Result<()> {
    apply_rows(Op::B, model, data, j)
}

/// The dense `B` (for tests and inspection only; allocates).
pub fn b_dense(model: &Model, data: &Data) -> Result<DMatrix<f64>> {
    let mut b = DMatrix::identity(model.nv, model.nv);
    b_mul_mat(model, data, &mut b)?;
    Ok(b)
}
/// The pivots `D` of `M = Lᵀ D L`.
pub fn ltdl_d(data: &Data) -> &[f64] {
    data.d.as_slice()
}

// ---------------------------------------------------------------- sparsity-aware products
//
// The same products on vectors with structural zeros (a frame-Jacobian row is nonzero only on its
// support joints, a unit vector on one dof, …): the zero entries are skipped instead of
// multiplied, so the cost is that of the nonzeros' ancestor chains instead of `O(nv · depth)`.
// The results equal the dense kernels' (the skipped terms are exact zeros).

/// `x ← Bᵀ x`, skipping the zero entries of `x` (`Bᵀ = D^{-½} L⁻ᵀ`: the nonzeros of the result
/// are those of `x` and their ancestors; cost `O(nv + Σ_{x_k ≠ 0} depth(k))`).
pub fn bt_mul_sparse(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    check(model, data, x.len())?;
    let lam = &model.dof_parent[..];
    let h = &data.ltdl;
    for k in (0..x.len()).rev() {
        let xk = x[k];
        if xk == 0.0 {
            continue;
        }
        let mut i = lam[k];
        while i != NONE {
            x[i] -= h[(k, i)] * xk;
            i = lam[i];
        }
    }
    for (xk, s) in x.iter_mut().zip(data.sqrt_d.iter()) {
        *xk /= s;
    }
    Ok(())
}

/// `x ← B⁻ᵀ x = Lᵀ D^{½} x`, skipping the zero entries of `x` (same support rule and cost as
/// [`bt_mul_sparse`]).
pub fn b_inv_t_mul_sparse(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    check(model, data, x.len())?;
    let lam = &model.dof_parent[..];
    let h = &data.ltdl;
    for (xk, s) in x.iter_mut().zip(data.sqrt_d.iter()) {
        *xk *= s;
    }
    for k in 0..x.len() {
        let xk = x[k];
        if xk == 0.0 {
            continue;
        }
        let mut i = lam[k];
        while i != NONE {
            x[i] += h[(k, i)] * xk;
            i = lam[i];
        }
    }
    Ok(())
}

/// `x ← B x = L⁻¹ D^{-½} x` for an `x` whose first `start` entries are zero (they stay zero: `B`
/// is lower triangular). Only the ancestors at or after `start` are visited, e.g. `B e_j` costs
/// `O(Σ_{k ≥ j} #(ancestors of k in [j, k)))` instead of `O(nv · depth)`.
pub fn b_mul_from(model: &Model, data: &Data, x: &mut [f64], start: usize) -> Result<()> {
    check(model, data, x.len())?;
    if start > x.len() {
        return Err(RbdError::InvalidArgument(format!("b_mul_from: start {start} > nv {}", x.len())));
    }
    let lam = &model.dof_parent[..];
    let h = &data.ltdl;
    for k in start..x.len() {
        x[k] /= data.sqrt_d[k];
    }
    for k in start..x.len() {
        let mut s = x[k];
        let mut i = lam[k];
        while i != NONE && i >= start {
            s -= h[(k, i)] * x[i];
            i = lam[i];
        }
        x[k] = s;
    }
    Ok(())
}

#[cfg(test)]
mod sparse_tests {
    use super::*;

    fn model() -> Model {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let opts = crate::UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], ..Default::default() };
        Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts).unwrap()
    }

    #[test]
    fn sparse_products_equal_dense() {
        let m = model();
        let mut d = m.create_data();
        let mut q = crate::neutral(&m);
        for (i, x) in q.iter_mut().enumerate().skip(7) {
            *x = 0.3 * ((i as f64) * 1.7).sin();
        }
        crba_ltdl(&m, &mut d, &q).unwrap();
        let nv = m.nv;
        // Sparse vectors: unit vectors, a frame-Jacobian-like row (root + one chain), dense.
        let mut cases: Vec<Vec<f64>> = (0..nv).map(|j| (0..nv).map(|k| if k == j { 1.5 } else { 0.0 }).collect()).collect();
        let fid = m.frame_id("r_sole").unwrap();
        let j = crate::frame_jacobian(&m, &d, fid, crate::ReferenceFrame::LocalWorldAligned);
        cases.push((0..nv).map(|c| j[(2, c)]).collect());
        cases.push((0..nv).map(|k| (k as f64 * 0.37).cos()).collect());
        for x0 in &cases {
            for (sparse, dense) in [
                (bt_mul_sparse as fn(&Model, &Data, &mut [f64]) -> Result<()>, bt_mul as fn(&Model, &Data, &mut [f64]) -> Result<()>),
                (b_inv_t_mul_sparse, b_inv_t_mul),
            ] {
                let (mut a, mut b) = (x0.clone(), x0.clone());
                sparse(&m, &d, &mut a).unwrap();
                dense(&m, &d, &mut b).unwrap();
                assert!(a.iter().zip(&b).all(|(u, v)| (u - v).abs() <= 1e-14 * (1.0 + v.abs())));
            }
            let start = x0.iter().position(|v| *v != 0.0).unwrap_or(nv);
            let (mut a, mut b) = (x0.clone(), x0.clone());
            b_mul_from(&m, &d, &mut a, start).unwrap();
            b_mul(&m, &d, &mut b).unwrap();
            assert!(a.iter().zip(&b).all(|(u, v)| (u - v).abs() <= 1e-14 * (1.0 + v.abs())));
        }
    }
}
