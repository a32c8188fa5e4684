//! Householder QR with column pivoting on a preallocated workspace: rank, an orthonormal basis of
//! the kernel of `A` (from the QR of `Aᵀ`), and the minimum-norm solution of a consistent
//! `A x = b`. Used for `V = ker(J_c B)` and `K = ker(S̄ J_fᵀ)` (digest §D2.10), allocation-free once
//! sized.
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
        for (k, p) in self.perm.iter_mut().enumerate() {
            *p = k;
        }
        for c in 0..m {
            self.norms[c] = self.qr.column(c).norm_squared();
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
                self.qr.swap_columns(k, best);
                self.perm.swap(k, best);
                self.norms.swap_rows(k, best);
            }
            // Householder reflector for column k, rows k..n.
            let mut alpha = 0.0;
            for i in k..n {
                alpha += self.qr[(i, k)] * self.qr[(i, k)];
            }
            let alpha = alpha.sqrt();
            if k == 0 {
                r00 = alpha;
            }
            if alpha <= rel_tol * r00.max(f64::MIN_POSITIVE) || alpha == 0.0 {
                self.tau[k] = 0.0;
                // Remaining columns are (numerically) dependent: stop.
                for kk in k..kmax {
                    self.tau[kk] = 0.0;
                }
                break;
            }
            self.rank = k + 1;
            let x0 = self.qr[(k, k)];
            let beta = if x0 >= 0.0 { -alpha } else { alpha };
            let v0 = x0 - beta;
            // v = [1; x[k+1..]/v0], tau = (beta − x0)/beta
            for i in k + 1..n {
                self.qr[(i, k)] /= v0;
            }
            self.tau[k] = (beta - x0) / beta;
            self.qr[(k, k)] = beta;
            // Apply H = I − tau v vᵀ to the remaining columns.
            for c in k + 1..m {
                let mut s = self.qr[(k, c)];
                for i in k + 1..n {
                    s += self.qr[(i, k)] * self.qr[(i, c)];
                }
                s *= self.tau[k];
                self.qr[(k, c)] -= s;
                for i in k + 1..n {
                    let vik = self.qr[(i, k)];
                    self.qr[(i, c)] -= s * vik;
                }
                // Downdate the column norm (recompute exactly: columns are short).
                let mut nn = 0.0;
                for i in k + 1..n {
                    nn += self.qr[(i, c)] * self.qr[(i, c)];
                }
                self.norms[c] = nn;
            }
        }
    }

    pub fn rank(&self) -> usize {
        self.rank
    }

    /// `x ← Q x` (`transpose = false`) or `x ← Qᵀ x`: the reflectors applied in reverse or forward order.
    fn apply_reflectors(&self, x: &mut [f64], transpose: bool) {
        let n = self.qr.nrows();
        for step in 0..self.rank {
            let k = if transpose { step } else { self.rank - 1 - step };
            let t = self.tau[k];
            if t == 0.0 {
                continue;
            }
            let mut s = x[k];
            for i in k + 1..n {
                s += self.qr[(i, k)] * x[i];
            }
            s *= t;
            x[k] -= s;
            for i in k + 1..n {
                x[i] -= s * self.qr[(i, k)];
            }
        }
    }

    fn apply_q(&self, x: &mut [f64]) {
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

    /// Minimum-norm `x` with `A x = b` in the least-squares sense (rows of `A` beyond the rank
    /// are treated as consistent). `x` has length n, `b` length m.
    pub fn min_norm_solve(&mut self, b: &[f64], x: &mut [f64]) {
        let r = self.rank;
        // A = Π Rᵀ Qᵀ ⇒ (Πᵀ b)[..r] = R11ᵀ y1, x = Q [y1; 0].
        for k in 0..r {
            let mut s = b[self.perm[k]];
            for i in 0..k {
                s -= self.qr[(i, k)] * self.work[i];
            }
            self.work[k] = s / self.qr[(k, k)];
        }
        x.fill(0.0);
        x[..r].copy_from_slice(&self.work.as_slice()[..r]);
        self.apply_q(x);
    }

    /// `x ← Qᵀ x`.
    pub fn qt_mul(&self, x: &mut [f64]) {
        self.apply_reflectors(x, true)
    }
}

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
    }
}
