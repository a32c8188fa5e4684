//! The shared orthogonal decomposition used by the active-set solver.
//!
//! * [`ConstraintQr`]: `Q` (`n × n`, orthogonal) and `R` (upper triangular) with
//!   `Cᵀ = Q[:, :r] R`, where `C` stacks every row that is currently a *hard*
//!   constraint: active bounds, frozen rows of already-solved levels (equalities and
//!   violated rows at their optimal slack) and their active inequalities. The trailing
//!   columns `Z = Q[:, r:]` are an orthonormal basis of the free directions left to the
//!   level being solved. One decomposition is shared by all levels: a row **entering**
//!   is appended by one Householder reflection of `Z` (O(n·nz)), a row **leaving** is
//!   removed by a sequence of Givens rotations (O(n·r)). It is never recomputed from
//!   scratch within a solve.
//! * [`LevelCod`]: the complete orthogonal decomposition of the current level's
//!   working rows projected on `Z`, `Π ᵀ (A_W Z) V = [L 0; 0 0]`-style
//!   (column-pivoted Householder QR of `(A_W Z)ᵀ` with a relative rank threshold,
//!   then a QR of the trapezoid for rank-deficient / damped levels). It is
//!   **recomputed** at every active-set iteration of the level (it is small: `m_W × nz`).
use crate::kernels::norm;
use crate::kernels;
use faer::linalg::matmul::matmul;

/// Smallest `n` for which a block freeze uses compact WY with faer matmuls (below it,
/// one reflector at a time with the AVX kernels is faster).
const WY_MIN_N: usize = 48;
use faer::{Accum, MatMut, MatRef, Par};

/// `Cᵀ = Q[:, :rc] R`, `Z = Q[:, rc:]`.
#[derive(Debug, Clone)]
pub(crate) struct ConstraintQr {
    pub n: usize,
    /// `n × n` column-major.
    pub q: Vec<f64>,
    /// `n × n` column-major, upper triangular in the leading `rc × rc` block.
    pub r: Vec<f64>,
    pub rc: usize,
    /// Global row id of each column of `Cᵀ`.
    pub rows: Vec<usize>,
    work: Vec<f64>,
    work2: Vec<f64>,
    work3: Vec<f64>,
    /// block update buffers: `Y` (`n × mmax`), `T` (`mmax × mmax`), `W` (`n × mmax`)
    ybuf: Vec<f64>,
    tbuf: Vec<f64>,
    wbuf: Vec<f64>,
    wbuf2: Vec<f64>,
}

impl ConstraintQr {
    pub fn new(n: usize, mmax: usize) -> Self {
        let mb = mmax.min(n).max(1);
        let mut s = Self {
            n,
            q: vec![0.0; n * n],
            r: vec![0.0; n * n],
            rc: 0,
            rows: Vec::with_capacity(n),
            work: vec![0.0; n],
            work2: vec![0.0; n],
            work3: vec![0.0; n],
            ybuf: vec![0.0; n * mb],
            tbuf: vec![0.0; mb * mb],
            wbuf: vec![0.0; n * mb],
            wbuf2: vec![0.0; n * mb],
        };
        s.reset();
        s
    }

    pub fn reset(&mut self) {
        let n = self.n;
        self.q.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            self.q[i * n + i] = 1.0;
        }
        self.rc = 0;
        self.rows.clear();
    }

    #[inline]
    pub fn nz(&self) -> usize {
        self.n - self.rc
    }

    /// `Z` as a column-major slice (`n × nz`).
    #[inline]
    pub fn z(&self) -> &[f64] {
        &self.q[self.rc * self.n..]
    }

    #[inline]
    pub fn qcol(&self, j: usize) -> &[f64] {
        &self.q[j * self.n..(j + 1) * self.n]
    }

    /// Appends constraint row `a` (norm `anorm`) if its component in `Z` exceeds
    /// `tol · anorm`; returns whether it was added (otherwise it is linearly dependent
    /// on the current hard constraints within the rank tolerance).
    pub fn try_add(&mut self, a: &[f64], anorm: f64, tol: f64, id: usize) -> bool {
        let n = self.n;
        let rc = self.rc;
        if rc >= n {
            return false;
        }
        kernels::gemv_t(&self.q, n, n, a, &mut self.work);
        let tn = norm(&self.work[rc..n]);
        if !(tn > tol * anorm) || !tn.is_finite() {
            return false;
        }
        let nz = n - rc;
        let x0 = self.work[rc];
        let diag;
        if nz > 1 {
            // H = I − τ v vᵀ, v = [1; x[1:]/(x0 − β)], τ = (β − x0)/β  (H x = β e1)
            let beta = if x0 >= 0.0 { -tn } else { tn };
            let tau = (beta - x0) / beta;
            let inv = 1.0 / (x0 - beta);
            let v = &mut self.work2[..nz];
            v[0] = 1.0;
            for l in 1..nz {
                v[l] = self.work[rc + l] * inv;
            }
            // Z ← Z H :  w = Z v ; Z −= τ w vᵀ
            let qtail = &mut self.q[rc * n..];
            kernels::gemv_n(qtail, n, v, &mut self.work3[..n]);
            for t in v.iter_mut() {
                *t *= tau;
            }
            kernels::rank1(qtail, n, v, &self.work3[..n]);
            diag = beta;
        } else {
            diag = x0;
        }
        let rcol = &mut self.r[rc * n..(rc + 1) * n];
        rcol[..rc].copy_from_slice(&self.work[..rc]);
        rcol[rc] = diag;
        for t in rcol[rc + 1..].iter_mut() {
            *t = 0.0;
        }
        self.rows.push(id);
        self.rc += 1;
        true
    }

    /// Appends the `cod.rank` pivot rows factored in `cod` at once, when `cod` is the
    /// column-pivoted QR of `Zᵀ A_Wᵀ` for the current `Z`:
    /// `Z ← Z H₀⋯H_{m−1}` (the COD's reflectors) and the new columns of `R` are
    /// `[Q₁ᵀ a; R_cod[:, j]]` in pivot order. `q1a` holds `Q₁ᵀ A_Wᵀ` (`rc × m`,
    /// column-major, ld `rc`, unpivoted order); `ids[c]` is the row id of column `c`.
    pub fn add_block(&mut self, cod: &LevelCod, q1a: &[f64], ids: &[usize]) {
        let n = self.n;
        let rc = self.rc;
        let nz = n - rc;
        // the first `rank` pivots enter C; the remaining (dependent) rows do not
        let m = cod.rank;
        debug_assert!(cod.nz == nz && m <= nz);
        if m >= 3 && n >= WY_MIN_N {
            // compact WY: H₀⋯H_{m−1} = I − Y T Yᵀ;  Z ← Z − (Z Y) T Yᵀ  (faer matmuls)
            let y = &mut self.ybuf[..nz * m];
            for j in 0..m {
                let col = &mut y[j * nz..(j + 1) * nz];
                col[..j].iter_mut().for_each(|t| *t = 0.0);
                col[j] = 1.0;
                col[j + 1..].copy_from_slice(&cod.mt[j * nz + j + 1..(j + 1) * nz]);
            }
            let t = &mut self.tbuf[..m * m];
            t.iter_mut().for_each(|v| *v = 0.0);
            for j in 0..m {
                let tau = cod.tau[j];
                // w = Y[:, :j]ᵀ y_j  (y_j is zero above j)
                for i in 0..j {
                    self.work[i] = kernels::dot(&y[i * nz + j..(i + 1) * nz], &y[j * nz + j..(j + 1) * nz]);
                }
                // T[:j, j] = −τ T[:j, :j] w
                for i in 0..j {
                    let mut acc = 0.0;
                    for l in i..j {
                        acc += t[l * m + i] * self.work[l];
                    }
                    t[j * m + i] = -tau * acc;
                }
                t[j * m + j] = tau;
            }
            let z = MatRef::from_column_major_slice(&self.q[rc * n..], n, nz);
            let ym = MatRef::from_column_major_slice(&self.ybuf[..nz * m], nz, m);
            let w = MatMut::from_column_major_slice_mut(&mut self.wbuf[..n * m], n, m);
            matmul(w, Accum::Replace, z, ym, 1.0, Par::Seq);
            let w2 = MatMut::from_column_major_slice_mut(&mut self.wbuf2[..n * m], n, m);
            let tm = MatRef::from_column_major_slice(&self.tbuf[..m * m], m, m);
            matmul(w2, Accum::Replace, MatRef::from_column_major_slice(&self.wbuf[..n * m], n, m), tm, 1.0, Par::Seq);
            let z = MatMut::from_column_major_slice_mut(&mut self.q[rc * n..], n, nz);
            matmul(z, Accum::Add, MatRef::from_column_major_slice(&self.wbuf2[..n * m], n, m), ym.transpose(), -1.0, Par::Seq);
        } else {
            for j in 0..m {
                // reflector j acts on Z columns j..nz
                let len = nz - j;
                let tau = cod.tau[j];
                let v = &mut self.work2[..len];
                v[0] = 1.0;
                v[1..].copy_from_slice(&cod.mt[j * nz + j + 1..(j + 1) * nz]);
                let zt = &mut self.q[(rc + j) * n..];
                kernels::gemv_n(zt, n, v, &mut self.work3[..n]);
                for t in v.iter_mut() {
                    *t *= tau;
                }
                kernels::rank1(zt, n, v, &self.work3[..n]);
            }
        }
        for j in 0..m {
            let c = cod.perm[j];
            let rcol = &mut self.r[(rc + j) * n..(rc + j + 1) * n];
            rcol[..rc].copy_from_slice(&q1a[c * rc..(c + 1) * rc]);
            rcol[rc..rc + j + 1].copy_from_slice(&cod.mt[j * nz..j * nz + j + 1]);
            for t in rcol[rc + j + 1..].iter_mut() {
                *t = 0.0;
            }
            self.rows.push(ids[c]);
        }
        self.rc += m;
    }

    /// Removes the constraint in column `pos` (Givens re-triangularization).
    pub fn remove(&mut self, pos: usize) {
        let n = self.n;
        let rc = self.rc;
        debug_assert!(pos < rc);
        for j in pos..rc - 1 {
            let (dst, src) = self.r.split_at_mut((j + 1) * n);
            dst[j * n..j * n + j + 2].copy_from_slice(&src[..j + 2]);
        }
        for j in pos..rc - 1 {
            let a = self.r[j * n + j];
            let b = self.r[j * n + j + 1];
            let h = a.hypot(b);
            if h == 0.0 {
                continue;
            }
            let (c, s) = (a / h, b / h);
            for col in j..rc - 1 {
                let rj = self.r[col * n + j];
                let rj1 = self.r[col * n + j + 1];
                self.r[col * n + j] = c * rj + s * rj1;
                self.r[col * n + j + 1] = -s * rj + c * rj1;
            }
            self.r[j * n + j + 1] = 0.0;
            let (qa, qb) = self.q.split_at_mut((j + 1) * n);
            let qj = &mut qa[j * n..];
            let qj1 = &mut qb[..n];
            kernels::rot(c, s, &mut qj[..n], qj1);
        }
        self.rows.remove(pos);
        self.rc -= 1;
    }

    /// After a failed [`try_add`](Self::try_add) of a dependent row `a` (`work` = `Qᵀa`):
    /// its coefficients in the rows of `C`, `μ = R⁻¹ (Q₁ᵀ a)`.
    pub fn coefficients_of_last(&self, mu: &mut [f64]) {
        let rc = self.rc;
        mu[..rc].copy_from_slice(&self.work[..rc]);
        self.back_substitute(mu);
    }

    fn back_substitute(&self, mu: &mut [f64]) {
        let n = self.n;
        let rc = self.rc;
        for j in (0..rc).rev() {
            let mut s = mu[j];
            for l in j + 1..rc {
                s -= self.r[l * n + j] * mu[l];
            }
            let d = self.r[j * n + j];
            mu[j] = if d != 0.0 { s / d } else { 0.0 };
        }
    }

    /// Solves `Cᵀ μ = g` in the least-squares sense (`μ = R⁻¹ Q₁ᵀ g`).
    pub fn multipliers(&self, g: &[f64], mu: &mut [f64]) {
        let n = self.n;
        let rc = self.rc;
        kernels::gemv_t(&self.q, n, rc, g, mu);
        self.back_substitute(mu);
    }
}

/// Column-pivoted Householder QR of `Mᵀ = (A_W Z)ᵀ` (`nz × m`, column-major with
/// leading dimension `nz`) and the least-squares / damped solve built on it.
#[derive(Debug, Clone)]
pub(crate) struct LevelCod {
    /// `nz × m`, factored in place (R on and above the diagonal, reflectors below).
    pub mt: Vec<f64>,
    pub tau: Vec<f64>,
    pub perm: Vec<usize>,
    /// Row norms `‖a_i‖` of the working rows (permuted along with the columns).
    pub rnorm: Vec<f64>,
    cn: Vec<f64>,
    /// column norms at their last explicit computation (for the downdate test)
    cn0: Vec<f64>,
    pub rank: usize,
    pub nz: usize,
    pub m: usize,
    /// trapezoid buffer ((m + nz) × nz)
    t: Vec<f64>,
    trhs: Vec<f64>,
}

impl LevelCod {
    pub fn new(n: usize, mmax: usize) -> Self {
        Self {
            mt: vec![0.0; n * mmax.max(1)],
            tau: vec![0.0; n.min(mmax).max(1)],
            perm: vec![0; mmax.max(1)],
            rnorm: vec![0.0; mmax.max(1)],
            cn: vec![0.0; mmax.max(1)],
            cn0: vec![0.0; mmax.max(1)],
            rank: 0,
            nz: 0,
            m: 0,
            t: vec![0.0; (mmax + n).max(1) * n.max(1)],
            trhs: vec![0.0; (mmax + n).max(1)],
        }
    }

    /// Factors the `nz × m` matrix stored in `mt`; rank decided by the relative
    /// threshold `remaining column norm ≤ tol · ‖a_i‖`.
    #[inline(never)]
    pub fn factor(&mut self, nz: usize, m: usize, tol: f64) {
        self.nz = nz;
        self.m = m;
        for j in 0..m {
            self.perm[j] = j;
            self.cn[j] = norm(&self.mt[j * nz..j * nz + nz]);
            self.cn0[j] = self.cn[j];
        }
        let kmax = nz.min(m);
        let mut rank = 0;
        for j in 0..kmax {
            // relative pivoting
            let mut best = j;
            let mut bestv = -1.0;
            for l in j..m {
                let rn = self.rnorm[l];
                let v = if rn > 0.0 { self.cn[l] / rn } else { 0.0 };
                if v > bestv {
                    bestv = v;
                    best = l;
                }
            }
            if !(bestv > tol) {
                break;
            }
            if best != j {
                for i in 0..nz {
                    self.mt.swap(j * nz + i, best * nz + i);
                }
                self.perm.swap(j, best);
                self.rnorm.swap(j, best);
                self.cn.swap(j, best);
                self.cn0.swap(j, best);
            }
            let col = &mut self.mt[j * nz..j * nz + nz];
            let xn = norm(&col[j..]);
            if xn == 0.0 {
                break;
            }
            let x0 = col[j];
            let beta = if x0 >= 0.0 { -xn } else { xn };
            let tau = (beta - x0) / beta;
            let inv = 1.0 / (x0 - beta);
            for v in col[j + 1..].iter_mut() {
                *v *= inv;
            }
            col[j] = beta;
            self.tau[j] = tau;
            let (head, tail) = self.mt.split_at_mut((j + 1) * nz);
            let vcol = &head[j * nz..];
            for l in 0..(m - j - 1) {
                let c = &mut tail[l * nz..(l + 1) * nz];
                let s = tau * (c[j] + kernels::dot(&vcol[j + 1..nz], &c[j + 1..nz]));
                c[j] -= s;
                kernels::axpy(-s, &vcol[j + 1..nz], &mut c[j + 1..nz]);
                // downdate the remaining column norm (LAPACK xLAQP2 style), recompute
                // when cancellation makes the downdate inaccurate
                let old = self.cn[j + 1 + l];
                let t = if old > 0.0 { c[j].abs() / old } else { 0.0 };
                let f = (1.0 - t * t).max(0.0);
                let o0 = self.cn0[j + 1 + l];
                if old == 0.0 || f * (old / o0) * (old / o0) <= 1e-4 {
                    let v = norm(&c[j + 1..nz]);
                    self.cn[j + 1 + l] = v;
                    self.cn0[j + 1 + l] = v;
                } else {
                    self.cn[j + 1 + l] = old * f.sqrt();
                }
            }
            rank += 1;
        }
        self.rank = rank;
    }

    /// `u ← V u` (`V = H_0 ⋯ H_{r−1}`), `u` of length `nz`.
    pub fn apply_v(&self, u: &mut [f64]) {
        let nz = self.nz;
        for j in (0..self.rank).rev() {
            self.apply_h(j, u, nz);
        }
    }
    /// `u ← Vᵀ u`.
    pub fn apply_vt(&self, u: &mut [f64]) {
        let nz = self.nz;
        for j in 0..self.rank {
            self.apply_h(j, u, nz);
        }
    }
    #[inline]
    fn apply_h(&self, j: usize, u: &mut [f64], nz: usize) {
        let v = &self.mt[j * nz..(j + 1) * nz];
        let s = self.tau[j] * (u[j] + kernels::dot(&v[j + 1..nz], &u[j + 1..nz]));
        u[j] -= s;
        kernels::axpy(-s, &v[j + 1..nz], &mut u[j + 1..nz]);
    }

    /// Solves `min ‖Tᵀ... ‖`: given the residual `s` of the working rows (original
    /// order, length m) and optionally the damping pair `(d, e1)` (`e1 = (Vᵀe)[:r]`),
    /// writes `y` (length `rank`) into `y`.
    #[inline(never)]
    pub fn solve_y(&mut self, s: &[f64], damping: f64, e1: &[f64], y: &mut [f64]) {
        let (nz, m, r) = (self.nz, self.m, self.rank);
        if r == 0 {
            return;
        }
        // T[i, j] = R[j, i] = mt[i*nz + j]  (j <= min(i, r-1)), rows in pivoted order.
        if r == m && damping == 0.0 {
            for i in 0..r {
                let mut acc = s[self.perm[i]];
                let ci = &self.mt[i * nz..];
                for j in 0..i {
                    acc -= ci[j] * y[j];
                }
                y[i] = acc / ci[i];
            }
            return;
        }
        let mm = if damping > 0.0 { m + r } else { m };
        let t = &mut self.t[..mm * r];
        for j in 0..r {
            let tc = &mut t[j * mm..(j + 1) * mm];
            for i in 0..m {
                tc[i] = if j <= i { self.mt[i * nz + j] } else { 0.0 };
            }
            for i in m..mm {
                tc[i] = if i - m == j { damping } else { 0.0 };
            }
        }
        let rhs = &mut self.trhs[..mm];
        for i in 0..m {
            rhs[i] = s[self.perm[i]];
        }
        for i in m..mm {
            rhs[i] = damping * e1[i - m];
        }
        // Householder QR of t (mm × r), applied to rhs
        for j in 0..r {
            let (head, tail) = t.split_at_mut((j + 1) * mm);
            let col = &mut head[j * mm..];
            let xn = norm(&col[j..mm]);
            if xn == 0.0 {
                continue;
            }
            let x0 = col[j];
            let beta = if x0 >= 0.0 { -xn } else { xn };
            let tau = (beta - x0) / beta;
            let inv = 1.0 / (x0 - beta);
            for v in col[j + 1..mm].iter_mut() {
                *v *= inv;
            }
            col[j] = beta;
            let apply = |c: &mut [f64]| {
                let mut sacc = c[j];
                for i in j + 1..mm {
                    sacc += col[i] * c[i];
                }
                sacc *= tau;
                c[j] -= sacc;
                for i in j + 1..mm {
                    c[i] -= sacc * col[i];
                }
            };
            for l in 0..(r - j - 1) {
                apply(&mut tail[l * mm..(l + 1) * mm]);
            }
            apply(rhs);
        }
        for j in (0..r).rev() {
            let mut acc = rhs[j];
            for l in j + 1..r {
                acc -= t[l * mm + j] * y[l];
            }
            let d = t[j * mm + j];
            y[j] = if d != 0.0 { acc / d } else { 0.0 };
        }
    }
}

/// In-place Cholesky (`a` = `k × k` column-major SPD, lower factor) and solve; returns
/// false if not positive definite.
pub(crate) fn cholesky_solve(a: &mut [f64], k: usize, b: &mut [f64]) -> bool {
    for j in 0..k {
        let mut d = a[j * k + j];
        for l in 0..j {
            d -= a[l * k + j] * a[l * k + j];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        a[j * k + j] = d;
        for i in j + 1..k {
            let mut s = a[j * k + i];
            for l in 0..j {
                s -= a[l * k + i] * a[l * k + j];
            }
            a[j * k + i] = s / d;
        }
    }
    for i in 0..k {
        let mut s = b[i];
        for l in 0..i {
            s -= a[l * k + i] * b[l];
        }
        b[i] = s / a[i * k + i];
    }
    for i in (0..k).rev() {
        let mut s = b[i];
        for l in i + 1..k {
            s -= a[i * k + l] * b[l];
        }
        b[i] = s / a[i * k + i];
    }
    true
}
