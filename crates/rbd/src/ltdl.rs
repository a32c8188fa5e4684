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
    let (start, anc) = (&model.dof_ancestors_start, &model.dof_ancestors);
    // L is stored transposed (entry (k, i) of L at `h[i + k·nv]`, column-major), so that row k
    // of L, which the update below streams, is one contiguous column of `h`. Only the ancestor
    // entries (k, i), i = λ*(k), and the diagonal are read and written; M is symmetric, so L's
    // row k starts as M's column k.
    let h = data.ltdl.as_mut_slice();
    let m = data.M.as_slice();
    for k in 0..nv {
        h[k + k * nv] = m[k + k * nv];
        for &i in &anc[start[k]..start[k + 1]] {
            h[i + k * nv] = m[i + k * nv];
        }
    }
    // From the leaves: row k's ancestors i, nearest first; each updates row i over i's own
    // ancestors, which are the rest of k's list.
    for k in (0..nv).rev() {
        let dkk = h[k + k * nv];
        if !(dkk > 0.0) || !dkk.is_finite() {
            data.ltdl_valid = false;
            return Err(RbdError::NotPositiveDefinite { index: k, pivot: dkk });
        }
        let row = &anc[start[k]..start[k + 1]];
        for (n, &i) in row.iter().enumerate() {
            let a = h[i + k * nv] / dkk;
            h[i + i * nv] -= a * h[i + k * nv];
            for &j in &row[n + 1..] {
                h[j + i * nv] -= a * h[j + k * nv];
            }
            h[i + k * nv] = a;
        }
    }
    for k in 0..nv {
        data.d[k] = h[k + k * nv];
        data.sqrt_d[k] = data.d[k].sqrt();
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
            s -= h[(i, k)] * x.at(i);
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
            let v = x.at(i) - h[(i, k)] * xk;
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
            s += h[(i, k)] * x.at(i);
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
            let v = x.at(i) + h[(i, k)] * xk;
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
            x[i] -= h[(i, k)] * xk;
            i = lam[i];
        }
    }
    for (xk, s) in x.iter_mut().zip(data.sqrt_d.iter()) {
        *xk /= s;
    }
    Ok(())
}

/// [`bt_mul_sparse`] on the `x.len() / nv` contiguous columns of `x` (at most 4, e.g. the
/// normal and tangent rows of one contact point, which share their support): one walk of the
/// ancestor chains for all of them, skipping the rows where every column is zero. Each column's
/// result is [`bt_mul_sparse`]'s (a zero of one column under another's nonzero may change sign).
pub fn bt_mul_sparse_cols(model: &Model, data: &Data, x: &mut [f64]) -> Result<()> {
    let nv = model.nv;
    let n = x.len().checked_div(nv).unwrap_or(0);
    if n * nv != x.len() || n > 4 {
        return Err(RbdError::WrongLength { what: "x (up to 4 columns of nv)", expected: nv * n.clamp(1, 4), got: x.len() });
    }
    check(model, data, nv)?;
    let lam = &model.dof_parent[..];
    let h = &data.ltdl;
    for k in (0..nv).rev() {
        let mut xk = [0.0; 4];
        for (c, v) in xk.iter_mut().enumerate().take(n) {
            *v = x[c * nv + k];
        }
        if xk.iter().all(|&v| v == 0.0) {
            continue;
        }
        let mut i = lam[k];
        while i != NONE {
            let hik = h[(i, k)];
            for (c, &v) in xk.iter().enumerate().take(n) {
                x[c * nv + i] -= hik * v;
            }
            i = lam[i];
        }
    }
    for col in x.chunks_exact_mut(nv.max(1)) {
        for (xk, s) in col.iter_mut().zip(data.sqrt_d.iter()) {
            *xk /= s;
        }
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
            x[i] += h[(i, k)] * xk;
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
            s -= h[(i, k)] * x[i];
            i = lam[i];
        }
        x[k] = s;
    }
    Ok(())
}

/// The factor of `M = Lᵀ D L` packed by rows for repeated sparse products: for each dof `k` its
/// ancestors (nearest first) and the entries `L[k, ·]` in contiguous arrays, with `√D` and `1/√D`.
/// The products stream these arrays instead of chasing `λ` through the dense storage (the chase is
/// a chain of dependent loads), and skip structural zeros like [`bt_mul_sparse`] and
/// [`b_mul_from`]. Build once per model with [`LtdlPacked::new`], refresh the numbers after each
/// [`ltdl_factorize`] with [`LtdlPacked::update`] (allocation-free).
#[derive(Clone, Debug, Default)]
pub struct LtdlPacked {
    nv: usize,
    /// Row `k` occupies `start[k]..start[k + 1]` of `anc` / `val`.
    start: Vec<usize>,
    anc: Vec<usize>,
    val: Vec<f64>,
    sqrt_d: Vec<f64>,
    inv_sqrt_d: Vec<f64>,
    /// One past the last dof of each dof's subtree (`nv` if the dof order is not depth-first).
    subtree_end: Vec<usize>,
    valid: bool,
}

impl LtdlPacked {
    /// The ancestor structure of `model` (no numbers yet).
    pub fn new(model: &Model) -> Self {
        let nv = model.nv;
        let lam = &model.dof_parent;
        let (start, anc) = (model.dof_ancestors_start.clone(), model.dof_ancestors.clone());
        let nnz = anc.len();
        // Subtree ranges: contiguous when the dofs are in depth-first order (Pinocchio's); checked,
        // else every range runs to nv.
        let mut end: Vec<usize> = (1..=nv).collect();
        for k in (0..nv).rev() {
            if lam[k] != NONE {
                end[lam[k]] = end[lam[k]].max(end[k]);
            }
        }
        let is_ancestor = |a: usize, mut k: usize| {
            while k != NONE && k > a {
                k = lam[k];
            }
            k == a
        };
        let contiguous = (0..nv).all(|k| lam[k] == NONE || lam[k] < k) && (0..nv).all(|k| (k + 1..end[k]).all(|j| is_ancestor(k, j)));
        if !contiguous {
            end.iter_mut().for_each(|e| *e = nv);
        }
        LtdlPacked { nv, start, anc, val: vec![0.0; nnz], sqrt_d: vec![0.0; nv], inv_sqrt_d: vec![0.0; nv], subtree_end: end, valid: false }
    }

    /// Copies the numbers of the factorization in `data` (call after [`ltdl_factorize`]).
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<()> {
        data.check(model)?;
        if self.nv != model.nv || self.start.len() != model.nv + 1 {
            *self = LtdlPacked::new(model);
        }
        if !data.ltdl_valid {
            self.valid = false;
            return Err(RbdError::InvalidArgument("mass-matrix factorization not computed (call ltdl_factorize)".into()));
        }
        let h = &data.ltdl;
        for k in 0..self.nv {
            for p in self.start[k]..self.start[k + 1] {
                self.val[p] = h[(self.anc[p], k)];
            }
            self.sqrt_d[k] = data.sqrt_d[k];
            self.inv_sqrt_d[k] = 1.0 / data.sqrt_d[k];
        }
        self.valid = true;
        Ok(())
    }

    fn check(&self, n: usize) -> Result<()> {
        if !self.valid {
            return Err(RbdError::InvalidArgument("packed factor not updated (call LtdlPacked::update)".into()));
        }
        if n != self.nv {
            return Err(RbdError::WrongLength { what: "vector", expected: self.nv, got: n });
        }
        Ok(())
    }

    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// `x ← Bᵀ x = D^{-½} L⁻ᵀ x`, skipping the zero entries of `x` (as [`bt_mul_sparse`]).
    pub fn bt_mul(&self, x: &mut [f64]) -> Result<()> {
        self.check(x.len())?;
        for k in (0..self.nv).rev() {
            let xk = x[k];
            if xk == 0.0 {
                continue;
            }
            let (a, b) = (self.start[k], self.start[k + 1]);
            for (&i, &l) in self.anc[a..b].iter().zip(&self.val[a..b]) {
                x[i] -= l * xk;
            }
        }
        for (xk, s) in x.iter_mut().zip(&self.inv_sqrt_d) {
            *xk *= s;
        }
        Ok(())
    }

    /// `x ← B⁻ᵀ x = Lᵀ D^{½} x`, skipping the zero entries of `x` (as [`b_inv_t_mul_sparse`]).
    pub fn b_inv_t_mul(&self, x: &mut [f64]) -> Result<()> {
        self.check(x.len())?;
        for k in 0..self.nv {
            let xk = x[k];
            if xk == 0.0 {
                continue;
            }
            let xk = xk * self.sqrt_d[k];
            x[k] = xk;
            let (a, b) = (self.start[k], self.start[k + 1]);
            for (&i, &l) in self.anc[a..b].iter().zip(&self.val[a..b]) {
                x[i] += l * xk;
            }
        }
        Ok(())
    }

    /// `x ← B x = L⁻¹ D^{-½} x` for an `x` whose first `start` entries are zero (as [`b_mul_from`]).
    /// The result is supported on the subtrees of the nonzeros of `x`: only that range is visited
    /// (e.g. `B e_j` costs the subtree of `j`).
    pub fn b_mul_from(&self, x: &mut [f64], start: usize) -> Result<()> {
        self.check(x.len())?;
        if start > self.nv {
            return Err(RbdError::InvalidArgument(format!("b_mul_from: start {start} > nv {}", self.nv)));
        }
        let mut end = start;
        for k in start..self.nv {
            if x[k] != 0.0 {
                end = end.max(self.subtree_end[k]);
            }
        }
        for k in start..end {
            let (a, b) = (self.start[k], self.start[k + 1]);
            let mut s = x[k] * self.inv_sqrt_d[k];
            // Ancestors come nearest first, i.e. in decreasing index order.
            for (&i, &l) in self.anc[a..b].iter().zip(&self.val[a..b]) {
                if i < start {
                    break;
                }
                s -= l * x[i];
            }
            x[k] = s;
        }
        Ok(())
    }

    /// `X ← B X` on the columns `c0 .. c0 + nc` of a row-major `nv × ld` matrix `x` (all columns at
    /// once: each tree step is an axpy over the row segment).
    pub fn b_mul_block(&self, x: &mut [f64], ld: usize, c0: usize, nc: usize) -> Result<()> {
        if x.len() != self.nv * ld || c0 + nc > ld {
            return Err(RbdError::WrongLength { what: "row-major block", expected: self.nv * ld, got: x.len() });
        }
        self.check(self.nv)?;
        for k in 0..self.nv {
            let (a, b) = (self.start[k], self.start[k + 1]);
            let (head, tail) = x.split_at_mut(k * ld);
            let row = &mut tail[c0..c0 + nc];
            let s = self.inv_sqrt_d[k];
            row.iter_mut().for_each(|v| *v *= s);
            for (&i, &l) in self.anc[a..b].iter().zip(&self.val[a..b]) {
                let src = &head[i * ld + c0..i * ld + c0 + nc];
                for (y, v) in row.iter_mut().zip(src) {
                    *y -= l * v;
                }
            }
        }
        Ok(())
    }

    /// `X ← Bᵀ X` on the columns `c0 .. c0 + nc` of a row-major `nv × ld` matrix `x`, skipping
    /// rows that are zero on those columns (e.g. `Gᵀ = Bᵀ Cᵀ` for contact rows `C`, whose
    /// column-major storage is `Cᵀ` row-major).
    pub fn bt_mul_block(&self, x: &mut [f64], ld: usize, c0: usize, nc: usize) -> Result<()> {
        if x.len() != self.nv * ld || c0 + nc > ld {
            return Err(RbdError::WrongLength { what: "row-major block", expected: self.nv * ld, got: x.len() });
        }
        self.check(self.nv)?;
        for k in (0..self.nv).rev() {
            let (head, tail) = x.split_at_mut(k * ld);
            let row = &tail[c0..c0 + nc];
            if row.iter().all(|v| *v == 0.0) {
                continue;
            }
            let (a, b) = (self.start[k], self.start[k + 1]);
            for (&i, &l) in self.anc[a..b].iter().zip(&self.val[a..b]) {
                let dst = &mut head[i * ld + c0..i * ld + c0 + nc];
                for (y, v) in dst.iter_mut().zip(row) {
                    *y -= l * v;
                }
            }
        }
        for k in 0..self.nv {
            let s = self.inv_sqrt_d[k];
            x[k * ld + c0..k * ld + c0 + nc].iter_mut().for_each(|v| *v *= s);
        }
        Ok(())
    }

    /// The first `r` rows of `B⁻ᵀ = Lᵀ D^{½}` into `out` (row-major `r × nv`): row `i` holds
    /// `√d_k L[k, i]` on the descendants `k` of `i` and `√d_i` on the diagonal.
    pub fn b_inv_t_top_rows(&self, r: usize, out: &mut [f64]) -> Result<()> {
        let nv = self.nv;
        if r > nv || out.len() != r * nv {
            return Err(RbdError::WrongLength { what: "top rows of B⁻ᵀ", expected: r * nv, got: out.len() });
        }
        self.check(nv)?;
        out.fill(0.0);
        for k in 0..nv {
            if k < r {
                out[k * nv + k] = self.sqrt_d[k];
            }
            let (a, b) = (self.start[k], self.start[k + 1]);
            for (&i, &l) in self.anc[a..b].iter().zip(&self.val[a..b]) {
                if i < r {
                    out[i * nv + k] = l * self.sqrt_d[k];
                }
            }
        }
        Ok(())
    }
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
            // Several columns in one walk: each equals its own sparse product (== also takes a
            // zero of either sign for the other: a column's zero row under another's nonzero).
            let cols: Vec<f64> = x0.iter().chain(&cases[nv - 1]).chain(&cases[3]).copied().collect();
            let mut many = cols.clone();
            bt_mul_sparse_cols(&m, &d, &mut many).unwrap();
            for (c, col) in cols.chunks(nv).enumerate() {
                let mut one = col.to_vec();
                bt_mul_sparse(&m, &d, &mut one).unwrap();
                assert!(one.iter().zip(&many[c * nv..(c + 1) * nv]).all(|(u, v)| u == v), "column {c}");
            }
            assert!(bt_mul_sparse_cols(&m, &d, &mut vec![0.0; 5 * nv]).is_err() && bt_mul_sparse_cols(&m, &d, &mut vec![0.0; nv + 1]).is_err());
            let start = x0.iter().position(|v| *v != 0.0).unwrap_or(nv);
            let (mut a, mut b) = (x0.clone(), x0.clone());
            b_mul_from(&m, &d, &mut a, start).unwrap();
            b_mul(&m, &d, &mut b).unwrap();
            assert!(a.iter().zip(&b).all(|(u, v)| (u - v).abs() <= 1e-14 * (1.0 + v.abs())));
            // The packed factor: the same products.
            let mut pk = LtdlPacked::new(&m);
            pk.update(&m, &d).unwrap();
            let mut c = x0.clone();
            pk.b_mul_from(&mut c, start).unwrap();
            assert!(c.iter().zip(&b).all(|(u, v)| (u - v).abs() <= 1e-14 * (1.0 + v.abs())));
            // Block form on two columns of a row-major matrix, and the top rows of B⁻ᵀ.
            let mut blk = vec![0.0; nv * 3];
            for k in 0..nv {
                blk[k * 3 + 1] = x0[k];
                blk[k * 3 + 2] = 2.0 * x0[k];
            }
            let blk0 = blk.clone();
            let mut bt = x0.clone();
            bt_mul(&m, &d, &mut bt).unwrap();
            let mut blt = blk0.clone();
            pk.bt_mul_block(&mut blt, 3, 1, 2).unwrap();
            assert!((0..nv).all(|k| blt[k * 3] == 0.0 && (blt[k * 3 + 1] - bt[k]).abs() <= 1e-14 * (1.0 + bt[k].abs()) && (blt[k * 3 + 2] - 2.0 * bt[k]).abs() <= 1e-14 * (1.0 + bt[k].abs())));
            pk.b_mul_block(&mut blk, 3, 1, 2).unwrap();
            // Column 2 holds 2·x: doubling is exact in floating point and the block treats its
            // columns alike, so it is exactly twice column 1 (comparing it with 2·b instead
            // doubles the rounding difference of the two summation orders: 1.1e-14 relative
            // on hrp2c's hands).
            assert!((0..nv).all(|k| blk[k * 3] == 0.0 && (blk[k * 3 + 1] - b[k]).abs() <= 1e-14 * (1.0 + b[k].abs()) && blk[k * 3 + 2] == 2.0 * blk[k * 3 + 1]));
            let mut w = vec![0.0; 6 * nv];
            pk.b_inv_t_top_rows(6, &mut w).unwrap();
            let mut bi = x0.clone();
            b_inv_t_mul(&m, &d, &mut bi).unwrap();
            for i in 0..6 {
                let wi: f64 = (0..nv).map(|k| w[i * nv + k] * x0[k]).sum();
                assert!((wi - bi[i]).abs() <= 1e-13 * (1.0 + bi[i].abs()));
            }
            for (packed, dense) in [
                (LtdlPacked::bt_mul as fn(&LtdlPacked, &mut [f64]) -> Result<()>, bt_mul as fn(&Model, &Data, &mut [f64]) -> Result<()>),
                (LtdlPacked::b_inv_t_mul, b_inv_t_mul),
            ] {
                let (mut a, mut b) = (x0.clone(), x0.clone());
                packed(&pk, &mut a).unwrap();
                dense(&m, &d, &mut b).unwrap();
                assert!(a.iter().zip(&b).all(|(u, v)| (u - v).abs() <= 1e-14 * (1.0 + v.abs())));
            }
        }
    }
}
