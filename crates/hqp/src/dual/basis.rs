//! The dual method's factorization and its updates: `J = R⁻¹ Q` (columns in `x`-space, so
//! that `J Jᵀ` is the inverse Hessian `(RᵀR)⁻¹`) and the upper triangular `R_A` with
//! `Jᵀ N_A = [R_A; 0]` for the `q` active normals. The first `q` columns of `J` span the
//! active normals' part, the others `J₂` the directions that keep the active rows: the primal
//! step of a normal `n` is `z = J₂ J₂ᵀ n`, its dual step `r = R_A⁻¹ J₁ᵀ n`. A row enters with
//! `n − q − 1` Givens rotations of `J` (zeroing `J₂ᵀ n` below its first entry), and leaves with
//! a Givens sweep that restores the triangle of `R_A` (columns of `J` rotated alike).
use super::Act;
use crate::hcod::{fast_hypot, fit};
use crate::kernels;

#[derive(Debug, Clone, Default)]
pub(super) struct Basis {
    n: usize,
    /// `J`, column-major `n × n`.
    j: Vec<f64>,
    /// `R_A`, column-major `n × n` (column `c` holds rows `0..=c`).
    ra: Vec<f64>,
    active: Vec<Act>,
    u: Vec<f64>,
    /// The rows `[lo, hi)` outside which each column of `J` is zero (the MPC's `J₀` has one
    /// block per axis, and a row of one axis rotates only that axis's columns).
    span: Vec<(usize, usize)>,
}

/// `(c, s, h)` with `c a + s b = h`, `−s a + c b = 0`.
fn givens(a: f64, b: f64) -> (f64, f64, f64) {
    let h = fast_hypot(a, b);
    if h == 0.0 { (1.0, 0.0, 0.0) } else { (a / h, b / h, h) }
}

impl Basis {
    pub fn refit(&mut self, n: usize) {
        self.n = n;
        fit(&mut self.j, n * n, 0.0);
        fit(&mut self.ra, n * n, 0.0);
        self.active.clear();
        self.active.reserve(n);
        self.u.clear();
        self.u.reserve(n);
        fit(&mut self.span, n, (0, 0));
    }

    /// `J = inverse` (the objective's `R⁻¹`, column-major), no active row.
    pub fn reset(&mut self, inverse: &[f64]) {
        self.j.copy_from_slice(inverse);
        let n = self.n;
        for c in 0..n {
            let col = &self.j[c * n..(c + 1) * n];
            let lo = col.iter().position(|&v| v != 0.0).unwrap_or(0);
            self.span[c] = (lo, kernels::support(col).max(lo));
        }
        self.active.clear();
        self.u.clear();
    }

    pub fn active(&self) -> &[Act] {
        &self.active
    }

    pub fn multipliers(&self) -> &[f64] {
        &self.u
    }

    /// `u += alpha r` over the active rows.
    pub fn add_to_multipliers(&mut self, alpha: f64, r: &[f64]) {
        self.u.iter_mut().zip(r).for_each(|(u, r)| *u += alpha * r);
    }

    /// `d = Jᵀ n_p` (over the span of `n_p`'s nonzero entries), `z = J₂ d₂` (over the nonzero
    /// `d_j`: a row of one MPC axis meets only that axis's columns), `r = R_A⁻¹ d₁` (`r` beyond
    /// `q` is left alone).
    pub fn directions(&self, np: &[f64], d: &mut [f64], z: &mut [f64], r: &mut [f64]) {
        let (n, q) = (self.n, self.active.len());
        let lo = np.iter().position(|&v| v != 0.0).unwrap_or(0);
        let hi = kernels::support(np).max(lo);
        kernels::gemv_t(&self.j[lo..], n, n, &np[lo..hi], d);
        z.iter_mut().for_each(|v| *v = 0.0);
        for c in (q..n).filter(|&c| d[c] != 0.0) {
            let (a, b) = self.span[c];
            kernels::axpy(d[c], &self.j[c * n + a..c * n + b], &mut z[a..b]);
        }
        for i in (0..q).rev() {
            let s: f64 = (i + 1..q).map(|c| self.ra[c * n + i] * r[c]).sum();
            r[i] = (d[i] - s) / self.ra[i * n + i];
        }
    }

    /// The row `act` with `d = Jᵀ n` enters with multiplier `u`: an orthogonal change of `J`'s
    /// columns `q..n` folds `d₂` into its first entry, which closes column `q` of `R_A`. Only
    /// the nonzero entries of `d₂` are folded: the first one's column is swapped to `q`, then one
    /// rotation of the pair `(q, c)` per other nonzero `d_c` (the columns of `J₂` are any
    /// orthonormal basis of the free directions; a row that involves only some variables, such
    /// as one axis of the MPC, leaves the columns of the others untouched).
    pub fn add(&mut self, d: &mut [f64], act: Act, u: f64) {
        let (n, q) = (self.n, self.active.len());
        if let Some(p) = (q + 1..n).find(|&c| d[c] != 0.0).filter(|_| d[q] == 0.0) {
            d.swap(p, q);
            self.span.swap(p, q);
            let (left, right) = self.j.split_at_mut(p * n);
            left[q * n..(q + 1) * n].swap_with_slice(&mut right[..n]);
        }
        for c in (q + 1..n).rev() {
            if d[c] == 0.0 {
                continue;
            }
            let (cs, sn, h) = givens(d[q], d[c]);
            (d[q], d[c]) = (h, 0.0);
            let (a, b) = self.rotate(q, c, cs, sn);
            (self.span[q], self.span[c]) = ((a, b), (a, b));
        }
        self.ra[q * n..q * n + q + 1].copy_from_slice(&d[..=q]);
        self.active.push(act);
        self.u.push(u);
    }

    /// The active row at position `k` leaves: its column of `R_A` is deleted and the Givens
    /// sweep over the rows `k..q` restores the triangle (the same rotations on `J`).
    pub fn remove(&mut self, k: usize) {
        let (n, q) = (self.n, self.active.len());
        for c in k..q - 1 {
            self.ra.copy_within((c + 1) * n..(c + 1) * n + c + 2, c * n);
        }
        for c in k..q - 1 {
            let (cs, sn, h) = givens(self.ra[c * n + c], self.ra[c * n + c + 1]);
            (self.ra[c * n + c], self.ra[c * n + c + 1]) = (h, 0.0);
            for col in c + 1..q - 1 {
                let (a, b) = (self.ra[col * n + c], self.ra[col * n + c + 1]);
                self.ra[col * n + c] = cs * a + sn * b;
                self.ra[col * n + c + 1] = -sn * a + cs * b;
            }
            let span = self.rotate(c, c + 1, cs, sn);
            (self.span[c], self.span[c + 1]) = (span, span);
        }
        self.active.remove(k);
        self.u.remove(k);
    }

    /// The rotation `(J_a, J_b) ← (c J_a + s J_b, −s J_a + c J_b)` (`a < b`) over the union of
    /// the two columns' spans, which it returns.
    fn rotate(&mut self, a: usize, b: usize, cs: f64, sn: f64) -> (usize, usize) {
        let n = self.n;
        let (sa, sb) = (self.span[a], self.span[b]);
        let (lo, hi) = (sa.0.min(sb.0), sa.1.max(sb.1));
        let (left, right) = self.j.split_at_mut(b * n);
        kernels::rot(cs, sn, &mut left[a * n + lo..a * n + hi], &mut right[lo..hi]);
        (lo, hi)
    }
}
