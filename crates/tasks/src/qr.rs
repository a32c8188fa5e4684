//! Householder QR with column pivoting on a preallocated workspace: rank, an orthonormal basis of
//! the kernel of `A` (from the QR of `Aᵀ`), and the minimum-norm solution of a consistent
//! `A x = b`. Used for `V = ker(J_c B)` and `K = ker(S̄ J_fᵀ)` (thesis §3.3.4), allocation-free once
//! sized.
use osid_hqp::kernels::portable::{axpy_lanes as axpy, dot_lanes as dot};
use osid_hqp::multiversion;
use nalgebra::{DMatrix, DVector};

/// QR of `Aᵀ` (`n × m` for `A` of size `m × n`): `Aᵀ Π = Q R`.
#[derive(Clone, Debug)]
pub struct KernelQr {
    /// Householder vectors below the diagonal of the factored `Aᵀ`, `R` on and above it.
    qr: DMatrix<f64>,
    tau: DVector<f64>,
    perm: Vec<usize>,
    norms: DVector<f64>,
    rank: usize,
    work: DVector<f64>,
}

impl KernelQr {
    pub fn new(n: usize, m: usize) -> Self {
        KernelQr {
            qr: DMatrix::zeros(n, m),
            tau: DVector::zeros(m.min(n)),
            perm: (0..m).collect(),
            norms: DVector::zeros(m),
            rank: 0,
            work: DVector::zeros(n.max(m)),
        }
    }

    /// Resizes the workspace if needed (allocates only when the shape changes).
    pub fn resize(&mut self, n: usize, m: usize) {
        if self.qr.nrows() != n || self.qr.ncols() != m {
            *self = KernelQr::new(n, m);
        }
    }

    /// Factors `Aᵀ` for `A` (m × n). Rank decided with `|R_kk| > tol · |R_00|`.
    pub fn factor(&mut self, a: &DMatrix<f64>, rel_tol: f64) {
        let (m, n) = (a.nrows(), a.ncols());
        self.resize(n, m);
        for i in 0..m {
            for j in 0..n {
                self.qr[(j, i)] = a[(i, j)];
            }
        }
        self.factor_in_place(rel_tol);
    }

    /// Like [`factor`](Self::factor) with `Aᵀ` given directly: `at` is `n × m` column-major
    /// (column `i` = row `i` of `A`).
    pub fn factor_transposed(&mut self, at: &[f64], n: usize, m: usize, rel_tol: f64) {
        assert_eq!(at.len(), n * m, "factor_transposed: at has {} entries, expected {n}·{m}", at.len());
        self.resize(n, m);
        self.qr.as_mut_slice().copy_from_slice(at);
        self.factor_in_place(rel_tol);
    }

    fn factor_in_place(&mut self, rel_tol: f64) {
        factor_mv(self, rel_tol)
    }

    #[inline(always)]
    fn factor_kernel(&mut self, rel_tol: f64) {
        let (n, m) = (self.qr.nrows(), self.qr.ncols());
        for (k, p) in self.perm.iter_mut().enumerate() {
            *p = k;
        }
        let qr = self.qr.as_mut_slice();
        for c in 0..m {
            let col = &qr[c * n..(c + 1) * n];
            self.norms[c] = dot(col, col);
        }
        let kmax = m.min(n);
        let mut r00 = 0.0f64;
        self.rank = 0;
        for k in 0..kmax {
            // Pivot: the remaining column of largest norm.
            let mut best = k;
            for c in k + 1..m {
                if self.norms[c] > self.norms[best] {
                    best = c;
                }
            }
            if best != k {
                let (a, b) = qr.split_at_mut(best * n);
                a[k * n..(k + 1) * n].swap_with_slice(&mut b[..n]);
                self.perm.swap(k, best);
                self.norms.swap_rows(k, best);
            }
            // Householder reflector for column k, rows k..n.
            let (head, tail) = qr.split_at_mut((k + 1) * n);
            let colk = &mut head[k * n..];
            let alpha = dot(&colk[k..], &colk[k..]).sqrt();
            if k == 0 {
                r00 = alpha;
            }
            if alpha <= rel_tol * r00.max(f64::MIN_POSITIVE) || alpha == 0.0 {
                // Remaining columns are (numerically) dependent: stop.
                for kk in k..kmax {
                    self.tau[kk] = 0.0;
                }
                break;
            }
            self.rank = k + 1;
            let x0 = colk[k];
            let beta = if x0 >= 0.0 { -alpha } else { alpha };
            let v0 = x0 - beta;
            // v = [1; x[k+1..]/v0], tau = (beta − x0)/beta
            for x in colk[k + 1..].iter_mut() {
                *x /= v0;
            }
            let tk = (beta - x0) / beta;
            self.tau[k] = tk;
            colk[k] = beta;
            let v = &colk[k + 1..];
            // Apply H = I − tau v vᵀ to the remaining columns.
            for (ci, colc) in tail.chunks_exact_mut(n).enumerate() {
                let (ck, cr) = colc[k..].split_first_mut().unwrap();
                let s = tk * (*ck + dot(v, cr));
                *ck -= s;
                axpy(-s, v, cr);
                // Downdate the column norm (recomputed exactly: columns are short).
                self.norms[k + 1 + ci] = dot(cr, cr);
            }
        }
    }

    pub fn rank(&self) -> usize {
        self.rank
    }

    /// `x ← Q x` (`transpose = false`) or `x ← Qᵀ x`: the reflectors applied in reverse or forward order.
    fn apply_reflectors(&self, x: &mut [f64], transpose: bool) {
        reflectors_mv(self, x, transpose)
    }

    #[inline(always)]
    fn reflectors_kernel(&self, x: &mut [f64], transpose: bool) {
        let n = self.qr.nrows();
        let qr = self.qr.as_slice();
        for step in 0..self.rank {
            let k = if transpose { step } else { self.rank - 1 - step };
            let t = self.tau[k];
            if t == 0.0 {
                continue;
            }
            let v = &qr[k * n + k + 1..(k + 1) * n];
            let (xk, xr) = x[k..n].split_first_mut().unwrap();
            let s = t * (*xk + dot(v, xr));
            *xk -= s;
            axpy(-s, v, xr);
        }
    }

    fn apply_q(&self, x: &mut [f64]) {
        self.apply_reflectors(x, false)
    }

    /// `x ← Q x` (x of length n).
    pub fn q_mul(&self, x: &mut [f64]) {
        self.apply_reflectors(x, false)
    }

    /// Orthonormal basis of `ker A` (n × (n − rank)) into `out` (resized if needed).
    pub fn kernel(&mut self, out: &mut DMatrix<f64>) {
        let n = self.qr.nrows();
        let r = self.rank;
        if out.nrows() != n || out.ncols() != n - r {
            *out = DMatrix::zeros(n, n - r);
        }
        for j in 0..n - r {
            let col = out.column_mut(j);
            let s = col.data.into_slice_mut();
            s.fill(0.0);
            s[r + j] = 1.0;
            self.apply_q(s);
        }
    }

    /// Columns `from..n` of `Q` into `out` (`n × (n − from)` column-major, resized if needed):
    /// `from = rank` gives the kernel basis of [`kernel`](Self::kernel), `from = 0` all of `Q`.
    /// Each column applies only the reflectors that can touch it (`H_k e_j = e_j` for `j < k`).
    pub fn q_columns(&self, from: usize, out: &mut Vec<f64>) {
        q_columns_mv(self, from, out)
    }

    #[inline(always)]
    fn q_columns_kernel(&self, from: usize, out: &mut Vec<f64>) {
        let n = self.qr.nrows();
        let qr = self.qr.as_slice();
        out.clear();
        out.resize(n * (n - from), 0.0);
        for (jj, col) in out.chunks_exact_mut(n).enumerate() {
            let j = from + jj;
            col[j] = 1.0;
            // Q e_j = H_0 ⋯ H_{r−1} e_j, and H_k e_j = e_j for k > j (v_k vanishes above row k).
            let top = self.rank.min(j + 1);
            for k in (0..top).rev() {
                let t = self.tau[k];
                if t == 0.0 {
                    continue;
                }
                let v = &qr[k * n + k + 1..(k + 1) * n];
                let (xk, xr) = col[k..n].split_first_mut().unwrap();
                let s = t * (*xk + dot(v, xr));
                *xk -= s;
                axpy(-s, v, xr);
            }
        }
    }

    /// `X ← Q X` for `X` row-major `n × ld` (all columns at once: each reflector is two passes of
    /// row axpys).
    pub fn q_mul_rows(&self, x: &mut [f64], ld: usize, w: &mut Vec<f64>) {
        let n = self.qr.nrows();
        assert_eq!(x.len(), n * ld, "q_mul_rows: X has {} entries, expected {n}·{ld}", x.len());
        w.resize(ld, 0.0);
        q_mul_rows_mv(self, x, ld, w)
    }

    #[inline(always)]
    fn q_mul_rows_kernel(&self, x: &mut [f64], ld: usize, w: &mut [f64]) {
        let n = self.qr.nrows();
        {
            let qr = self.qr.as_slice();
            for k in (0..self.rank).rev() {
                let t = self.tau[k];
                if t == 0.0 {
                    continue;
                }
                let v = &qr[k * n + k + 1..(k + 1) * n];
                // w = Xₖ + Σ_{i>k} v_i X_i, then X_k −= τ w, X_i −= τ v_i w.
                w.copy_from_slice(&x[k * ld..(k + 1) * ld]);
                for (i, &vi) in v.iter().enumerate() {
                    if vi != 0.0 {
                        let r = k + 1 + i;
                        axpy(vi, &x[r * ld..(r + 1) * ld], w);
                    }
                }
                axpy(-t, w, &mut x[k * ld..(k + 1) * ld]);
                for (i, &vi) in v.iter().enumerate() {
                    if vi != 0.0 {
                        let r = k + 1 + i;
                        axpy(-t * vi, w, &mut x[r * ld..(r + 1) * ld]);
                    }
                }
            }
        }
    }

    /// Minimum-norm `x` with `A x = b` in the least-squares sense (rows of `A` beyond the rank
    /// are treated as consistent). `x` has length n, `b` length m.
    pub fn min_norm_solve(&mut self, b: &[f64], x: &mut [f64]) {
        let r = self.rank;
        self.r_transpose_solve(b);
        x.fill(0.0);
        x[..r].copy_from_slice(&self.work.as_slice()[..r]);
        self.apply_q(x);
    }

    /// `work[..r] = R11⁻ᵀ (Πᵀ b)[..r]`.
    fn r_transpose_solve(&mut self, b: &[f64]) {
        let r = self.rank;
        let n = self.qr.nrows();
        let qr = self.qr.as_slice();
        // A = Π Rᵀ Qᵀ ⇒ (Πᵀ b)[..r] = R11ᵀ y1, x = Q [y1; 0].
        for k in 0..r {
            let colk = &qr[k * n..k * n + k];
            let s = b[self.perm[k]] - dot(colk, &self.work.as_slice()[..k]);
            self.work[k] = s / qr[k * n + k];
        }
    }

    /// `y = R11⁻ᵀ (Πᵀ b)[..rank]` (length rank) into `y[..rank]`: the coordinates of the
    /// minimum-norm solution in the first `rank` columns of `Q` (`x = Q [y; 0]`).
    pub fn min_norm_coords(&mut self, b: &[f64], y: &mut [f64]) {
        self.r_transpose_solve(b);
        let r = self.rank;
        y[..r].copy_from_slice(&self.work.as_slice()[..r]);
    }

    /// `x ← Qᵀ x`.
    pub fn qt_mul(&self, x: &mut [f64]) {
        self.apply_reflectors(x, true)
    }
}

multiversion!(fn factor_mv(q: &mut KernelQr, rel_tol: f64) = KernelQr::factor_kernel);
multiversion!(fn reflectors_mv(q: &KernelQr, x: &mut [f64], transpose: bool) = KernelQr::reflectors_kernel);
multiversion!(fn q_columns_mv(q: &KernelQr, from: usize, out: &mut Vec<f64>) = KernelQr::q_columns_kernel);
multiversion!(fn q_mul_rows_mv(q: &KernelQr, x: &mut [f64], ld: usize, w: &mut [f64]) = KernelQr::q_mul_rows_kernel);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_and_min_norm() {
        // A: 3 × 5 of rank 2 (third row = first + second).
        let a = DMatrix::from_row_slice(3, 5, &[1.0, 2.0, 0.0, -1.0, 0.5, 0.0, 1.0, 3.0, 1.0, -2.0, 1.0, 3.0, 3.0, 0.0, -1.5]);
        let mut qr = KernelQr::new(5, 3);
        qr.factor(&a, 1e-12);
        assert_eq!(qr.rank(), 2);
        let mut k = DMatrix::zeros(0, 0);
        qr.kernel(&mut k);
        assert_eq!(k.ncols(), 3);
        assert!((&a * &k).abs().max() < 1e-12);
        assert!((k.transpose() * &k - DMatrix::identity(3, 3)).abs().max() < 1e-12);
        let b = [1.0, 2.0, 3.0];
        let mut x = [0.0; 5];
        qr.min_norm_solve(&b, &mut x);
        let xv = DVector::from_column_slice(&x);
        assert!((&a * &xv - DVector::from_column_slice(&b)).norm() < 1e-12);
        // Minimum norm: x ⟂ ker A.
        assert!((k.transpose() * &xv).norm() < 1e-12);
        // Qᵀ Q = I.
        let mut y = [0.3, -1.0, 2.0, 0.5, 1.5];
        let y0 = y;
        qr.apply_q(&mut y);
        qr.qt_mul(&mut y);
        assert!(y.iter().zip(y0).all(|(a, b)| (a - b).abs() < 1e-12));
        // All of Q: orthonormal, its last n − rank columns are the kernel basis; the coordinates
        // of the minimum-norm solution in its first rank columns.
        let mut qf = vec![];
        qr.q_columns(0, &mut qf);
        let qm = DMatrix::from_column_slice(5, 5, &qf);
        // Q applied to a row-major block equals the explicit product.
        let xb: Vec<f64> = (0..15).map(|i| (i as f64 * 0.9).sin()).collect();
        let mut yb = xb.clone();
        qr.q_mul_rows(&mut yb, 3, &mut vec![]);
        let prod = &qm * DMatrix::from_row_slice(5, 3, &xb);
        assert!((DMatrix::from_row_slice(5, 3, &yb) - &prod).abs().max() < 1e-14);
        assert!((qm.transpose() * &qm - DMatrix::identity(5, 5)).abs().max() < 1e-12);
        assert!((qm.columns(2, 3) - &k).abs().max() < 1e-14);
        let mut y = [0.0; 5];
        qr.min_norm_coords(&b, &mut y);
        assert!((qm.columns(0, 2) * DVector::from_column_slice(&y[..2]) - &xv).norm() < 1e-12);
        // The same factorization from Aᵀ given directly.
        let at = a.transpose();
        let mut qr2 = KernelQr::new(0, 0);
        qr2.factor_transposed(at.as_slice(), 5, 3, 1e-12);
        let mut k2 = DMatrix::zeros(0, 0);
        qr2.kernel(&mut k2);
        assert_eq!(qr2.rank(), 2);
        assert!((k2 - &k).abs().max() == 0.0);
    }
}
