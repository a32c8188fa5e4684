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
