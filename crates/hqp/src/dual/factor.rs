//! The objective of the dual path: level 1's rows as the triangular factor `R` of
//! `½‖R x − y‖²` (found by its column permutation; a free row takes the regularization's
//! `√w_c (x_c − x_ref,c)` on a column level 1 leaves untouched), its inverse `J₀ = R⁻¹` in
//! `x`-space and the unconstrained minimizer `R⁻¹ y`.
use super::free;
use crate::error::HqpError;
use crate::hcod::fit;
use crate::hierarchy::Hierarchy;
use crate::kernels;

#[derive(Debug, Clone, Default)]
pub(super) struct Objective {
    n: usize,
    /// `perm[i]`: the column of row `i`'s diagonal.
    perm: Vec<usize>,
    assigned: Vec<bool>,
    /// `R` with its columns permuted (upper triangular), column-major: `rp[k·n + i] = R[i, perm[k]]`.
    rp: Vec<f64>,
    y: Vec<f64>,
    /// `R⁻¹` in `x`-space (row `perm[i]` of `J₀` is row `i` of `rp⁻¹`), column-major.
    inv: Vec<f64>,
    col: Vec<f64>,
    /// `low[c]`: no row above it is nonzero in column `c` of `rp⁻¹` (the start of the block of
    /// `rp` that column belongs to; the MPC's factor has one block per axis).
    low: Vec<usize>,
    /// `1 / R[i, perm[i]]`.
    rdiag: Vec<f64>,
    /// `perm` and `was_free` (the free rows) hold the last solve's permutation.
    known: bool,
    was_free: Vec<bool>,
}

const UNSUPPORTED: HqpError = HqpError::Unsupported { what: "level 1 is not a triangular least-squares factor (square, equality or free rows, upper triangular up to a column permutation)" };

impl Objective {
    pub fn refit(&mut self, n: usize) {
        self.n = n;
        fit(&mut self.perm, n, 0);
        fit(&mut self.assigned, n, false);
        fit(&mut self.rp, n * n, 0.0);
        fit(&mut self.y, n, 0.0);
        fit(&mut self.inv, n * n, 0.0);
        fit(&mut self.col, n, 0.0);
        fit(&mut self.low, n, 0);
        fit(&mut self.rdiag, n, 0.0);
        fit(&mut self.was_free, n, false);
        self.known = false;
    }

    /// `R⁻¹` (column-major, `x`-space).
    pub fn inverse(&self) -> &[f64] {
        &self.inv
    }

    /// Reads `R` and `y` from level 1 of `h` (and the regularization for free rows), then
    /// inverts `R`.
    pub fn factor(&mut self, h: &Hierarchy) -> Result<(), HqpError> {
        if h.levels[1].m != self.n {
            return Err(UNSUPPORTED);
        }
        let reuse = self.known && {
            self.permuted_rows(h);
            self.still_triangular(h)
        };
        if !reuse {
            self.known = false;
            self.permutation(h)?;
            self.permuted_rows(h);
            self.known = true;
        }
        self.invert();
        Ok(())
    }

    /// Whether the last solve's permutation still makes level 1 triangular (the rows read
    /// with it into `rp`): the same free rows, each other row an equality, zero before its
    /// diagonal and nonzero on it, and the free rows' columns touched by no row. Then it is the
    /// permutation [`permutation`](Self::permutation) would find (that one is unique).
    fn still_triangular(&self, h: &Hierarchy) -> bool {
        let (n, l) = (self.n, &h.levels[1]);
        (0..n).all(|i| {
            let col = &self.rp[i * n..(i + 1) * n];
            if free(l.lo[i], l.hi[i]) {
                self.was_free[i] && col.iter().enumerate().all(|(j, &v)| j == i || v == 0.0)
            } else {
                !self.was_free[i] && l.lo[i] == l.hi[i] && col[i] != 0.0 && col[i + 1..].iter().all(|&v| v == 0.0)
            }
        })
    }

    /// The diagonal column of each row, from the last row up: the one nonzero column of the
    /// row that no later row took. Free rows take the untouched columns, in order.
    fn permutation(&mut self, h: &Hierarchy) -> Result<(), HqpError> {
        let (n, l) = (self.n, &h.levels[1]);
        self.assigned.iter_mut().for_each(|a| *a = false);
        for i in (0..n).rev() {
            if free(l.lo[i], l.hi[i]) {
                continue;
            }
            if l.lo[i] != l.hi[i] {
                return Err(UNSUPPORTED);
            }
            let row = l.row(i);
            let mut diag = None;
            for c in (0..n).filter(|&c| row[c] != 0.0 && !self.assigned[c]) {
                if diag.replace(c).is_some() {
                    return Err(UNSUPPORTED);
                }
            }
            let c = diag.ok_or(UNSUPPORTED)?;
            self.perm[i] = c;
            self.assigned[c] = true;
        }
        let mut next = 0;
        for i in (0..n).filter(|&i| free(l.lo[i], l.hi[i])) {
            while self.assigned[next] {
                next += 1;
            }
            self.perm[i] = next;
            self.assigned[next] = true;
        }
        for i in 0..n {
            self.was_free[i] = free(l.lo[i], l.hi[i]);
        }
        Ok(())
    }

    /// `rp[k][i] = A₁[i][perm[k]]` and `y_i = b_i`; a free row `√w_c` on its diagonal with
    /// `y_i = √w_c x_ref,c`.
    fn permuted_rows(&mut self, h: &Hierarchy) {
        let (n, l) = (self.n, &h.levels[1]);
        for i in 0..n {
            if free(l.lo[i], l.hi[i]) {
                let c = self.perm[i];
                let w = h.reg.weights.as_ref().map_or(1.0, |w| w[c]).sqrt();
                (0..n).for_each(|k| self.rp[k * n + i] = 0.0);
                self.rp[i * n + i] = w;
                self.y[i] = w * h.reg.x_ref.as_ref().map_or(0.0, |r| r[c]);
            } else {
                let row = l.row(i);
                for (k, &c) in self.perm.iter().enumerate() {
                    self.rp[k * n + i] = row[c];
                }
                self.y[i] = l.lo[i];
            }
        }
    }

    /// `low[c]`: column `c` of `rp⁻¹` is zero above the first nonzero row `f` of column `c`
    /// of `rp` and above `low[k]` of every column `k ∈ [f, c)` (back substitution reaches row
    /// `i` only through those).
    fn blocks(&mut self) {
        let n = self.n;
        for c in 0..n {
            let first = (0..c).find(|&i| self.rp[c * n + i] != 0.0).unwrap_or(c);
            self.low[c] = (first..c).map(|k| self.low[k]).fold(first, usize::min);
        }
    }

    /// `J₀ = R⁻¹` column by column (column-oriented back substitution in the permuted
    /// coordinates, from the diagonal up to the column's `low`).
    fn invert(&mut self) {
        let n = self.n;
        self.blocks();
        self.inv.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..n {
            self.rdiag[k] = 1.0 / self.rp[k * n + k];
        }
        for c in 0..n {
            let (lo, v) = (self.low[c], &mut self.col);
            v[lo..=c].iter_mut().for_each(|t| *t = 0.0);
            v[c] = 1.0;
            for k in (lo..=c).rev() {
                v[k] *= self.rdiag[k];
                let vk = v[k];
                kernels::axpy(-vk, &self.rp[k * n + lo..k * n + k], &mut v[lo..k]);
            }
            for (&row, &vi) in self.perm[lo..=c].iter().zip(&v[lo..=c]) {
                self.inv[c * n + row] = vi;
            }
        }
    }

    /// The unconstrained minimizer `x = R⁻¹ y`.
    pub fn minimizer(&self, x: &mut [f64]) {
        kernels::gemv_n(&self.inv, self.n, &self.y, x);
    }
}
