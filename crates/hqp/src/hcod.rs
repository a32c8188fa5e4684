//! The shared orthogonal decomposition used by the active-set solver (a hierarchical
//! complete orthogonal decomposition in the sense of Escande–Mansard–Wieber, IJRR 2014,
//! restricted to the constraints `C` and the working rows of the level being solved).
//!
//! * [`ConstraintQr`]: `Q` (`n × n`, orthogonal) and `R` (upper triangular) with
//!   `Cᵀ = Q[:, :r] R`, where `C` stacks every row that is currently a *hard*
//!   constraint: active bounds, frozen rows of already-solved levels (equalities and
//!   violated rows at their optimal slack) and their active inequalities. The trailing
//!   columns `Z = Q[:, r:]` are an orthonormal basis of the free directions left to the
//!   level being solved. It is never recomputed from scratch within a solve.
//! * **Working rows of the current level, in the same basis.** `Z` is split as
//!   `Z = [Z_W | Z_F]` and the working rows `A_W` (`m` rows) are kept as
//!   `P = Qᵀ A_Wᵀ` (`n × m`), so that the level's own decomposition is
//!   `A_W [Q₁ | Z_W | Z_F] = [P₁ᵀ | R_Wᵀ | 0]` (the `L` block of the HCOD, up to
//!   the dependent rows), i.e. `Zᵀ A_Wᵀ = [R_W; 0]`: the first `r_W`
//!   columns of `P` (the *pivots*) are upper triangular in the `Z_W` rows with nonzero
//!   diagonal (`|R_W[j, j]| > tol · ‖a_j‖`), the others (*dependent* rows) have a
//!   component `≤ tol · ‖a‖` in `Z_F`. This is the level's complete orthogonal
//!   decomposition; it is **updated** when
//!   - a row enters `W` (`w_add`): `Qᵀa`, one Householder reflection of `Z_F`;
//!   - a row leaves `W` (`w_remove`): Givens rotations of `Z_W` restore the triangle;
//!   - a row enters `C` (`try_add`): a Householder reflection of `Z_F` and a sweep of
//!     Givens rotations of `Z_W` move the new direction to the front of `Z` while the
//!     triangle stays triangular (an upper Hessenberg with its first row removed); a
//!     pivot whose diagonal fell to the tolerance (the row became dependent on `C`) is
//!     demoted to a dependent row by a further Givens sweep;
//!   - a row leaves `C` (`remove`): the released direction enters `Z` in front and a
//!     sweep of Givens rotations re-triangularizes (Hessenberg QR).
//!   After a removal a dependent row whose `Z_F` component now exceeds the tolerance is
//!   promoted to a pivot (Householder of `Z_F`). The decomposition is **recomputed**
//!   (`w_rebuild`: `Qᵀ A_Wᵀ` and a column-pivoted Householder QR of its `Z` part,
//!   applied to `Z`) when a level starts (and, as a fallback, whenever an update left
//!   `w_current` false; no update does so at present). When the level is frozen with full rank its
//!   rows enter `C` without any further transformation: `Z_W` is already their part of
//!   the basis and the new columns of `R` are the columns of `P`.
//! * [`LevelCod`]: the column-pivoted Householder QR used by the rebuild, and the
//!   least-squares / damped solve on the level's triangle.
use crate::kernels::norm;
use crate::kernels;
use faer::linalg::matmul::matmul;

/// Smallest `n` for which the rebuild applies its reflectors with compact WY and faer
/// matmuls (below it, one reflector at a time with the AVX kernels is faster).
const WY_MIN_N: usize = 48;
use faer::{Accum, MatMut, MatRef, Par};

/// `Cᵀ = Q[:, :c_rank] R`, `Z = Q[:, c_rank:] = [Z_W | Z_F]`, `P = Qᵀ A_Wᵀ`.
#[derive(Debug, Clone)]
pub(crate) struct ConstraintQr {
    pub n: usize,
    /// `n × n` column-major.
    pub q: Vec<f64>,
    /// `n × n` column-major, upper triangular in the leading `c_rank × c_rank` block.
    pub r: Vec<f64>,
    /// Number of rows of `C` (all linearly independent: its rank).
    pub c_rank: usize,
    /// Active dimension `s`: `Q = diag(Q₁₁, I)` with `Q₁₁` of size `s × s` (every row
    /// that entered `C` or `P` so far is zero beyond its first `s` entries, the rows of
    /// `P` from `s` on are zero). Only that block is transformed; it grows when a row
    /// with a later nonzero arrives (column block structure of the levels).
    pub active_dim: usize,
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
    /// `P = Qᵀ A_Wᵀ` (`n × mmax`, column-major): pivots in columns `[0, w_pivots)`, dependent
    /// working rows in `[w_pivots, w_rows)`.
    pub w_proj: Vec<f64>,
    /// number of working rows / pivots
    pub w_rows: usize,
    pub w_pivots: usize,
    /// global row id of each column of `P`
    pub w_ids: Vec<usize>,
    /// `P` and `Z_W` describe the current working set (false: rebuild before use)
    pub w_current: bool,
    /// `‖a‖` of each column of `P`
    pub w_norms: Vec<f64>,
    /// plain mode: `P` kept current, no triangle (`w_pivots = 0`, no promotion)
    pub w_plain_mode: bool,
    /// relative rank tolerance of the working rows
    pub tol_rank: f64,
    /// scratch for the rebuild's permutation (`n × mmax`)
    wtmp: Vec<f64>,
    widtmp: Vec<usize>,
    wntmp: Vec<f64>,
    /// number of updates / rebuilds of the working-row decomposition (diagnostics)
    pub w_updates: usize,
    pub w_rebuilds: usize,
    /// `w_updates` at the last rebuild (equal: the decomposition is fresh).
    pub w_updates_at_rebuild: usize,
}

/// `v` becomes `len` copies of `x`. Its allocation is kept when large enough; otherwise it is
/// replaced by one with room for `HEADROOM × len` (reserved, not written: the pages beyond `len`
/// are touched only if a later shape needs them). A controller changes shape on the ticks where
/// its contact set changes (the armchair: 42, 48, 54 then 60 variables, contact levels of 40 to
/// 100 rows); with the room reserved at the first shape those ticks neither allocate nor copy.
pub(crate) fn fit<T: Copy>(v: &mut Vec<T>, len: usize, x: T) {
    if v.capacity() < len {
        *v = Vec::with_capacity(HEADROOM * len);
    }
    v.clear();
    v.resize(len, x);
}
const HEADROOM: usize = 4;

impl ConstraintQr {
    pub fn new(n: usize, mmax: usize) -> Self {
        let mut s = Self {
            n: 0,
            q: Vec::new(),
            r: Vec::new(),
            c_rank: 0,
            active_dim: 0,
            rows: Vec::new(),
            work: Vec::new(),
            work2: Vec::new(),
            work3: Vec::new(),
            ybuf: Vec::new(),
            tbuf: Vec::new(),
            wbuf: Vec::new(),
            wbuf2: Vec::new(),
            w_proj: Vec::new(),
            w_ids: Vec::new(),
            w_norms: Vec::new(),
            w_rows: 0,
            w_pivots: 0,
            w_current: false,
            w_plain_mode: false,
            tol_rank: 1e-9,
            wtmp: Vec::new(),
            widtmp: Vec::new(),
            wntmp: Vec::new(),
            w_updates: 0,
            w_rebuilds: 0,
            w_updates_at_rebuild: 0,
        };
        s.refit(n, mmax);
        s
    }

    /// Re-initializes for `n` variables and levels of at most `mmax` rows, as [`new`](Self::new)
    /// would, reusing the buffers' allocations (see [`fit`]).
    pub fn refit(&mut self, n: usize, mmax: usize) {
        let mb = mmax.min(n).max(1);
        let mm = mmax.max(1);
        self.n = n;
        fit(&mut self.q, n * n, 0.0);
        fit(&mut self.r, n * n, 0.0);
        self.c_rank = 0;
        self.active_dim = n;
        self.rows.clear();
        self.rows.reserve(n);
        fit(&mut self.work, n, 0.0);
        fit(&mut self.work2, n, 0.0);
        fit(&mut self.work3, n, 0.0);
        fit(&mut self.ybuf, n * mb, 0.0);
        fit(&mut self.tbuf, mb * mb, 0.0);
        fit(&mut self.wbuf, n * mb, 0.0);
        fit(&mut self.wbuf2, n * mb, 0.0);
        fit(&mut self.w_proj, n * mm, 0.0);
        fit(&mut self.w_ids, mm, 0);
        fit(&mut self.w_norms, mm, 0.0);
        self.w_rows = 0;
        self.w_pivots = 0;
        self.w_current = false;
        self.w_plain_mode = false;
        self.tol_rank = 1e-9;
        fit(&mut self.wtmp, n * mm, 0.0);
        fit(&mut self.widtmp, mm, 0);
        fit(&mut self.wntmp, mm, 0.0);
        self.w_updates = 0;
        self.w_rebuilds = 0;
        self.reset();
    }

    pub fn reset(&mut self) {
        let n = self.n;
        // only the leading `active_dim × active_dim` block differs from the identity
        let qs = self.active_dim;
        for j in 0..qs {
            let col = &mut self.q[j * n..j * n + qs];
            col.iter_mut().for_each(|v| *v = 0.0);
            col[j] = 1.0;
        }
        self.active_dim = 0;
        self.c_rank = 0;
        self.rows.clear();
        self.w_clear();
    }

    /// Forgets the working rows (`Z_W` becomes part of `Z_F`; `Q` is unchanged).
    pub fn w_clear(&mut self) {
        self.w_rows = 0;
        self.w_pivots = 0;
        self.w_current = false;
        self.w_plain_mode = false;
    }

    #[inline]
    pub fn nz(&self) -> usize {
        self.n - self.c_rank
    }

    /// `Z` as a column-major slice (`n × nz`).
    #[inline]
    pub fn z(&self) -> &[f64] {
        &self.q[self.c_rank * self.n..]
    }

    #[inline]
    pub fn qcol(&self, j: usize) -> &[f64] {
        &self.q[j * self.n..(j + 1) * self.n]
    }

    /// Grows the active dimension to at least `s` (the new rows and columns of `Q`
    /// already are the identity's, the new rows of `P` zero).
    #[inline]
    pub fn grow(&mut self, s: usize) {
        if s > self.active_dim {
            self.active_dim = s.min(self.n);
        }
    }

    /// `work = Qᵀ a` (a unit vector `e_i` is read off row `i` of `Q`); only the active
    /// block is multiplied (after growing it to `a`'s support).
    fn qt_into_work(&mut self, a: &[f64]) {
        let n = self.n;
        self.grow(kernels::support(a));
        let qs = self.active_dim;
        kernels::gemv_t(&self.q, n, qs, &a[..qs], &mut self.work[..qs]);
        self.work[qs..n].iter_mut().for_each(|t| *t = 0.0);
    }

    /// Householder reflector `H` with `H x = β e₀` for `x = work[f..n]` (`‖x‖ = xn`):
    /// `Q[:, f..] ← Q[:, f..] H` and `P[f.., c] ← H P[f.., c]` for the dependent columns
    /// `c ∈ [w_pivots, w_rows)` (the pivots are zero in those rows). Leaves `work[f..] = β e₀` and
    /// returns `β`.
    fn reflect_tail(&mut self, f: usize, xn: f64) -> f64 {
        let n = self.n;
        // `work` is zero from `active_dim` on: the reflector acts on Z columns `[f, active_dim)`, whose
        // rows from `active_dim` on are zero
        self.grow(f + 1);
        let qs = self.active_dim;
        let len = qs - f;
        let x0 = self.work[f];
        if len == 1 {
            return x0;
        }
        let (beta, tau, inv) = householder(x0, xn);
        let v = &mut self.work2[..len];
        v[0] = 1.0;
        for l in 1..len {
            v[l] = self.work[f + l] * inv;
        }
        for c in self.w_pivots..self.w_rows {
            let col = &mut self.w_proj[c * n + f..c * n + qs];
            let s = tau * kernels::dot(v, col);
            kernels::axpy(-s, v, col);
        }
        let qtail = &mut self.q[f * n..];
        kernels::gemv_n(qtail, n, v, &mut self.work3[..qs]);
        for t in v.iter_mut() {
            *t *= tau;
        }
        kernels::rank1(qtail, n, v, &self.work3[..qs]);
        self.work[f] = beta;
        self.work[f + 1..qs].iter_mut().for_each(|t| *t = 0.0);
        beta
    }

    /// Restores the upper-triangular `R_W` (rows `c_rank + j` of `P`) from upper Hessenberg
    /// form on the columns `j ∈ [from, to)`: one Givens rotation of rows `(c_rank + j, c_rank + j + 1)`
    /// per subdiagonal entry (applied to `Q` and `P` by [`rot_pair`](Self::rot_pair)).
    fn retriangulate(&mut self, from: usize, to: usize) {
        let (n, rc) = (self.n, self.c_rank);
        for j in from..to {
            let x = self.w_proj[j * n + rc + j];
            let y = self.w_proj[j * n + rc + j + 1];
            if y == 0.0 {
                continue;
            }
            let h = fast_hypot(x, y);
            self.rot_pair(rc + j, x / h, y / h, j, false);
            self.w_proj[j * n + rc + j + 1] = 0.0;
        }
    }

    /// Plane rotation of `Q` columns `(i, i+1)` and, identically, of rows `(i, i+1)` of
    /// `P` for the columns `[c0, w_rows)` (and of `work` when `with_work`):
    /// `(u, v) ← (c u + s v, −s u + c v)`.
    fn rot_pair(&mut self, i: usize, c: f64, s: f64, c0: usize, with_work: bool) {
        let n = self.n;
        self.grow(i + 2);
        let qs = self.active_dim;
        for col in c0..self.w_rows {
            let a = self.w_proj[col * n + i];
            let b = self.w_proj[col * n + i + 1];
            self.w_proj[col * n + i] = c * a + s * b;
            self.w_proj[col * n + i + 1] = -s * a + c * b;
        }
        if with_work {
            let a = self.work[i];
            let b = self.work[i + 1];
            self.work[i] = c * a + s * b;
            self.work[i + 1] = -s * a + c * b;
        }
        let (qa, qb) = self.q.split_at_mut((i + 1) * n);
        kernels::rot(c, s, &mut qa[i * n..i * n + qs], &mut qb[..qs]);
    }

    /// Appends constraint row `a` (norm `anorm`) if its component in `Z` exceeds
    /// `tol · anorm`; returns whether it was added (otherwise it is linearly dependent
    /// on the current hard constraints within the rank tolerance).
    ///
    /// With working rows present the new direction is moved to the front of `Z`
    /// without destroying their triangle: a reflection of `Z_F` gathers the `Z_F` part
    /// of `Zᵀa` into its first entry, then Givens rotations of rows `(j, j+1)`,
    /// `j = r_W − 1, …, 0`, gather it into entry 0; the triangle becomes upper
    /// Hessenberg, and dropping its first row (which now belongs to `Q₁`) leaves it
    /// upper triangular again. A pivot whose diagonal fell to `≤ tol_rank · ‖a_j‖` is
    /// demoted to a dependent row ([`demote`](Self::demote)).
    pub fn try_add(&mut self, a: &[f64], anorm: f64, tol: f64, id: usize) -> bool {
        let n = self.n;
        let rc = self.c_rank;
        if rc >= n {
            return false;
        }
        self.qt_into_work(a);
        self.add_from_work(anorm, tol, id)
    }

    /// [`try_add`](Self::try_add) for the unit row `e_i` (a hard bound): `Qᵀ e_i` is row
    /// `i` of `Q`, no product.
    pub fn try_add_unit(&mut self, i: usize, tol: f64, id: usize) -> bool {
        let n = self.n;
        if self.c_rank >= n {
            return false;
        }
        self.grow(i + 1);
        let qs = self.active_dim;
        for j in 0..qs {
            self.work[j] = self.q[j * n + i];
        }
        self.work[qs..n].iter_mut().for_each(|t| *t = 0.0);
        self.add_from_work(1.0, tol, id)
    }

    /// [`try_add`](Self::try_add) for the working row in column `c` of `P` (plain
    /// mode, see [`w_plain`](Self::w_plain)): `P[:, c]` already is `Qᵀ a`, no product.
    pub fn try_add_working(&mut self, c: usize, tol: f64) -> bool {
        let n = self.n;
        debug_assert!(self.w_plain_mode && c < self.w_rows);
        if self.c_rank >= n {
            return false;
        }
        self.work.copy_from_slice(&self.w_proj[c * n..(c + 1) * n]);
        let (anorm, id) = (self.w_norms[c], self.w_ids[c]);
        // the row leaves P (plain mode keeps no order): later reflections skip it
        self.swap_cols(c, self.w_rows - 1);
        self.w_rows -= 1;
        self.add_from_work(anorm, tol, id)
    }

    /// The working rows stop being a triangle (`r_W = 0`) but `P = Qᵀ A_Wᵀ` is kept
    /// current by every later update, so that the rows can enter `C` one by one with
    /// [`try_add_working`](Self::try_add_working) (freeze of a rank-deficient level).
    pub fn w_plain(&mut self) {
        debug_assert!(self.w_current);
        self.w_pivots = 0;
        self.w_plain_mode = true;
    }

    /// Second half of [`try_add`](Self::try_add), `work = Qᵀ a`.
    fn add_from_work(&mut self, anorm: f64, tol: f64, id: usize) -> bool {
        let n = self.n;
        let rc = self.c_rank;
        let tn = norm(&self.work[rc..n]);
        if !(tn > tol * anorm) || !tn.is_finite() {
            return false;
        }
        let wr = if self.w_rows > 0 && self.w_current { self.w_pivots } else { 0 };
        if self.w_rows > 0 && !self.w_current {
            // stale working rows: nothing to keep
            self.w_rows = 0;
            self.w_pivots = 0;
        }
        let f = rc + wr;
        if f < n {
            let fnorm = norm(&self.work[f..n]);
            if fnorm > 0.0 {
                self.reflect_tail(f, fnorm);
            }
        }
        // highest row (relative to c_rank) that may be nonzero in work
        let top = if f < n { wr } else { wr - 1 };
        for j in (0..top).rev() {
            let (x, y) = (self.work[rc + j], self.work[rc + j + 1]);
            if y == 0.0 {
                continue;
            }
            let h = fast_hypot(x, y);
            self.rot_pair(rc + j, x / h, y / h, j, true);
            self.work[rc + j + 1] = 0.0;
        }
        let diag = self.work[rc];
        let rcol = &mut self.r[rc * n..(rc + 1) * n];
        rcol[..rc].copy_from_slice(&self.work[..rc]);
        rcol[rc] = diag;
        for t in rcol[rc + 1..].iter_mut() {
            *t = 0.0;
        }
        self.rows.push(id);
        self.c_rank += 1;
        if self.w_rows > 0 && !self.w_plain_mode {
            // pivots whose diagonal fell to the tolerance became dependent on C
            let rc = self.c_rank;
            let mut c = 0;
            while c < self.w_pivots {
                let d = if rc + c < n { self.w_proj[c * n + rc + c] } else { 0.0 };
                if !(d.abs() > self.tol_rank * self.w_norms[c]) || !d.is_finite() {
                    self.demote(c);
                } else {
                    c += 1;
                }
            }
            if self.w_current {
                self.w_updates += 1;
            }
        }
        true
    }

    /// Pivot `c` becomes a dependent working row (its diagonal is at the rank
    /// tolerance): its column moves behind the pivots and the triangle, upper Hessenberg
    /// from `c` on, is restored by Givens rotations of `Z_W` rows `(j, j+1)`. Its free
    /// component stays `≤ |R_W[c, c]|` (only its diagonal entry is rotated out of `Z_W`).
    fn demote(&mut self, c: usize) {
        let n = self.n;
        let rc = self.c_rank;
        let m = self.w_rows;
        self.wtmp[..n].copy_from_slice(&self.w_proj[c * n..(c + 1) * n]);
        let (id, an) = (self.w_ids[c], self.w_norms[c]);
        self.w_proj.copy_within((c + 1) * n..m * n, c * n);
        self.w_ids.copy_within(c + 1..m, c);
        self.w_norms.copy_within(c + 1..m, c);
        self.w_proj[(m - 1) * n..m * n].copy_from_slice(&self.wtmp[..n]);
        self.w_ids[m - 1] = id;
        self.w_norms[m - 1] = an;
        self.w_pivots -= 1;
        // (with no free direction left, the Hessenberg has no row below the last pivot)
        self.retriangulate(c, self.w_pivots.min((n - rc).saturating_sub(1)));
    }

    /// The pivot working rows enter `C` at once: `Z_W` already spans their part of
    /// `Z`, so `Q` is unchanged and the new columns of `R` are `P`'s
    /// (`[Q₁ᵀ a; R_W[:, j]]`), in pivot order. The dependent working rows (if any) are
    /// forgotten (their `Z_F` component is within the rank tolerance).
    pub fn absorb_working(&mut self) {
        let n = self.n;
        let rc = self.c_rank;
        let m = self.w_pivots;
        debug_assert!(self.w_current && !self.w_plain_mode);
        for j in 0..m {
            let rcol = &mut self.r[(rc + j) * n..(rc + j + 1) * n];
            rcol[..rc + j + 1].copy_from_slice(&self.w_proj[j * n..j * n + rc + j + 1]);
            for t in rcol[rc + j + 1..].iter_mut() {
                *t = 0.0;
            }
            self.rows.push(self.w_ids[j]);
        }
        self.c_rank += m;
        self.w_clear();
    }

    /// Recomputes the working rows' decomposition from scratch: `P = Qᵀ A_Wᵀ` for the
    /// `m = idx.len()` rows `rows[idx[c]·n ..][..n]` (e.g. a row-major level; ids and
    /// norms already in `w_ids`, `w_norms`), a column-pivoted Householder QR of `Zᵀ A_Wᵀ` (`cod`, relative rank
    /// threshold `tol_rank`), then `Z ← Z H₀⋯H_{k−1}` with its reflectors (compact WY with
    /// faer matmuls for `n ≥ 48`) and `P` permuted to pivot order.
    pub fn w_rebuild(&mut self, rows: &[f64], idx: &[usize], cod: &mut LevelCod) {
        let n = self.n;
        let m = idx.len();
        let rc = self.c_rank;
        let nz = n - rc;
        self.w_rows = m;
        self.w_pivots = 0;
        self.w_current = true;
        self.w_rebuilds += 1;
        self.w_updates_at_rebuild = self.w_updates;
        if m == 0 {
            return;
        }
        // only the active block of Q (grown to the rows' support) is multiplied; the
        // rows of P from active_dim on are zero
        let sup = idx.iter().map(|&i| kernels::support(&rows[i * n..(i + 1) * n])).max().unwrap_or(0);
        self.grow(sup);
        let qs = self.active_dim;
        kernels::gemm_tn(&self.q, n, qs, rows, n, idx, qs, &mut self.w_proj, n);
        for c in 0..m {
            self.w_proj[c * n + qs..(c + 1) * n].iter_mut().for_each(|t| *t = 0.0);
        }
        if nz == 0 {
            return;
        }
        // the level's QR only needs the Z rows [c_rank, active_dim) of P (the others are zero)
        let nz = qs.saturating_sub(rc);
        if nz == 0 {
            return;
        }
        for c in 0..m {
            cod.mt[c * nz..(c + 1) * nz].copy_from_slice(&self.w_proj[c * n + rc..c * n + qs]);
            cod.rnorm[c] = self.w_norms[c];
        }
        cod.factor(nz, m, self.tol_rank);
        let k = cod.rank;
        self.apply_reflectors(cod, k);
        self.permute_to_pivot_order(cod, m, k, nz);
        self.w_pivots = k;
    }

    /// After the rebuild's QR (`m` working rows, rank `k`, `Z` part of `nz` rows): `P` in
    /// pivot order, its `Z` rows from the factored columns (reflectors below the diagonal of
    /// the pivot columns are zeros of `R`), ids and norms permuted along.
    fn permute_to_pivot_order(&mut self, cod: &LevelCod, m: usize, k: usize, nz: usize) {
        let (n, rc, qs) = (self.n, self.c_rank, self.active_dim);
        // (only the Q₁ rows [0, c_rank) of P are permuted through the scratch)
        for c in 0..m {
            self.wtmp[c * n..c * n + rc].copy_from_slice(&self.w_proj[c * n..c * n + rc]);
        }
        for j in 0..m {
            let src = cod.perm[j];
            let dst = &mut self.w_proj[j * n..(j + 1) * n];
            dst[..rc].copy_from_slice(&self.wtmp[src * n..src * n + rc]);
            if j < k {
                dst[rc..rc + j + 1].copy_from_slice(&cod.mt[j * nz..j * nz + j + 1]);
                dst[rc + j + 1..].iter_mut().for_each(|t| *t = 0.0);
            } else {
                dst[rc..qs].copy_from_slice(&cod.mt[j * nz..(j + 1) * nz]);
                dst[qs..].iter_mut().for_each(|t| *t = 0.0);
            }
        }
        // ids and norms follow the permutation
        self.widtmp[..m].copy_from_slice(&self.w_ids[..m]);
        self.wntmp[..m].copy_from_slice(&self.w_norms[..m]);
        for j in 0..m {
            let src = cod.perm[j];
            self.w_ids[j] = self.widtmp[src];
            self.w_norms[j] = self.wntmp[src];
        }
    }

    /// `Z ← Z H₀⋯H_{k−1}` with the first `k` reflectors of `cod` (factored for the
    /// current `Z`'s active block: columns `[c_rank, active_dim)`, rows `[0, active_dim)`).
    fn apply_reflectors(&mut self, cod: &LevelCod, m: usize) {
        let n = self.n;
        let rc = self.c_rank;
        let qs = self.active_dim;
        let nz = qs - rc;
        if m >= 3 && qs >= WY_MIN_N {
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
            let zlen = (nz - 1) * n + qs;
            let z = MatRef::from_column_major_slice_with_stride(&self.q[rc * n..rc * n + zlen], qs, nz, n);
            let ym = MatRef::from_column_major_slice(&self.ybuf[..nz * m], nz, m);
            let w = MatMut::from_column_major_slice_mut(&mut self.wbuf[..qs * m], qs, m);
            matmul(w, Accum::Replace, z, ym, 1.0, Par::Seq);
            let w2 = MatMut::from_column_major_slice_mut(&mut self.wbuf2[..qs * m], qs, m);
            let tm = MatRef::from_column_major_slice(&self.tbuf[..m * m], m, m);
            matmul(w2, Accum::Replace, MatRef::from_column_major_slice(&self.wbuf[..qs * m], qs, m), tm, 1.0, Par::Seq);
            let z = MatMut::from_column_major_slice_with_stride_mut(&mut self.q[rc * n..rc * n + zlen], qs, nz, n);
            matmul(z, Accum::Add, MatRef::from_column_major_slice(&self.wbuf2[..qs * m], qs, m), ym.transpose(), -1.0, Par::Seq);
        } else {
            for j in 0..m {
                // reflector j acts on Z columns j..nz
                let len = nz - j;
                let tau = cod.tau[j];
                let v = &mut self.work2[..len];
                v[0] = 1.0;
                v[1..].copy_from_slice(&cod.mt[j * nz + j + 1..(j + 1) * nz]);
                let zt = &mut self.q[(rc + j) * n..];
                kernels::gemv_n(zt, n, v, &mut self.work3[..qs]);
                for t in v.iter_mut() {
                    *t *= tau;
                }
                kernels::rank1(zt, n, v, &self.work3[..qs]);
            }
        }
    }

    /// Row `a` (norm `anorm`, id `id`) enters the working set: `P[:, w_rows] = Qᵀ a`; if its
    /// `Z_F` component exceeds `tol_rank · anorm` it becomes a pivot (one reflection of
    /// `Z_F`, the new triangle column is `[Z_Wᵀ a; β]`), otherwise it is dependent.
    pub fn w_add(&mut self, a: &[f64], anorm: f64, id: usize) {
        debug_assert!(self.w_current);
        let n = self.n;
        let rc = self.c_rank;
        let m = self.w_rows;
        self.qt_into_work(a);
        let f = rc + self.w_pivots;
        let fnorm = if f < n { norm(&self.work[f..n]) } else { 0.0 };
        let pivot = fnorm > self.tol_rank * anorm && fnorm.is_finite();
        if pivot {
            self.reflect_tail(f, fnorm);
        }
        self.w_proj[m * n..(m + 1) * n].copy_from_slice(&self.work[..n]);
        self.w_ids[m] = id;
        self.w_norms[m] = anorm;
        self.w_rows += 1;
        if pivot {
            self.swap_cols(self.w_pivots, m);
            self.w_pivots += 1;
        }
        self.w_updates += 1;
    }

    fn swap_cols(&mut self, a: usize, b: usize) {
        if a == b {
            return;
        }
        let n = self.n;
        let (lo, hi) = (a.min(b), a.max(b));
        let (x, y) = self.w_proj.split_at_mut(hi * n);
        x[lo * n..(lo + 1) * n].swap_with_slice(&mut y[..n]);
        self.w_ids.swap(a, b);
        self.w_norms.swap(a, b);
    }

    /// Column of `P` holding row `id`.
    pub fn w_col(&self, id: usize) -> Option<usize> {
        self.w_ids[..self.w_rows].iter().position(|&v| v == id)
    }

    /// Working row in column `c` leaves `W`. A dependent row is simply dropped; a pivot's
    /// column is deleted from the triangle, which leaves it upper Hessenberg from `c`
    /// on, and Givens rotations of `Z_W` rows `(j, j+1)`, `j = c, …, r_W − 2`, restore
    /// it (the last `Z_W` column joins `Z_F`). Dependent rows that gained a component
    /// in `Z_F` are then promoted.
    pub fn w_remove(&mut self, c: usize) {
        debug_assert!(self.w_current && c < self.w_rows);
        let n = self.n;
        let m = self.w_rows;
        if c >= self.w_pivots {
            if c != m - 1 {
                self.swap_cols(c, m - 1);
            }
            self.w_rows -= 1;
            self.w_updates += 1;
            return;
        }
        // shift columns c+1..m left by one
        self.w_proj.copy_within((c + 1) * n..m * n, c * n);
        self.w_ids.copy_within(c + 1..m, c);
        self.w_norms.copy_within(c + 1..m, c);
        self.w_rows -= 1;
        self.w_pivots -= 1;
        self.retriangulate(c, self.w_pivots);
        self.promote();
        self.w_updates += 1;
    }

    /// Dependent working rows whose `Z_F` component exceeds `tol_rank · ‖a‖` become pivots.
    fn promote(&mut self) {
        let n = self.n;
        loop {
            let f = self.c_rank + self.w_pivots;
            if f >= n || self.w_pivots >= self.w_rows {
                return;
            }
            let mut best = None;
            let mut best_v = self.tol_rank;
            for c in self.w_pivots..self.w_rows {
                let v = norm(&self.w_proj[c * n + f..(c + 1) * n]) / self.w_norms[c];
                if v > best_v {
                    best_v = v;
                    best = Some(c);
                }
            }
            let Some(c) = best else { return };
            let fnorm = best_v * self.w_norms[c];
            self.work[f..n].copy_from_slice(&self.w_proj[c * n + f..(c + 1) * n]);
            self.reflect_tail(f, fnorm);
            self.w_proj[c * n + f..(c + 1) * n].copy_from_slice(&self.work[f..n]);
            self.swap_cols(self.w_pivots, c);
            self.w_pivots += 1;
        }
    }

    /// Removes the constraint in column `pos` (Givens re-triangularization of `R`,
    /// applied to `Q₁` and to `P`); the released direction enters `Z` in front of `Z_W`
    /// and the working rows' triangle, now upper Hessenberg, is re-triangularized by
    /// Givens rotations of `Z` rows `(j, j+1)`, `j = 0, …, r_W − 1`.
    pub fn remove(&mut self, pos: usize) {
        let n = self.n;
        let rc = self.c_rank;
        debug_assert!(pos < rc);
        if self.w_rows > 0 && !self.w_current {
            self.w_rows = 0;
            self.w_pivots = 0;
        }
        for j in pos..rc - 1 {
            let (dst, src) = self.r.split_at_mut((j + 1) * n);
            dst[j * n..j * n + j + 2].copy_from_slice(&src[..j + 2]);
        }
        for j in pos..rc - 1 {
            let a = self.r[j * n + j];
            let b = self.r[j * n + j + 1];
            let h = fast_hypot(a, b);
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
            self.rot_pair(j, c, s, 0, false);
        }
        self.rows.remove(pos);
        self.c_rank -= 1;
        if self.w_rows > 0 {
            self.retriangulate(0, self.w_pivots);
            if !self.w_plain_mode {
                self.promote();
                self.w_updates += 1;
            }
        }
    }

    /// After a failed [`try_add`](Self::try_add) of a dependent row `a` (`work` = `Qᵀa`):
    /// its coefficients in the rows of `C`, `μ = R⁻¹ (Q₁ᵀ a)`.
    pub fn coefficients_of_last(&self, mu: &mut [f64]) {
        let rc = self.c_rank;
        mu[..rc].copy_from_slice(&self.work[..rc]);
        self.back_substitute(mu);
    }

    /// `μ ← R⁻¹ μ` (column-oriented: each step is an axpy over a contiguous column of `R`).
    fn back_substitute(&self, mu: &mut [f64]) {
        let n = self.n;
        let rc = self.c_rank;
        for j in (0..rc).rev() {
            let d = self.r[j * n + j];
            let v = if d != 0.0 { mu[j] / d } else { 0.0 };
            mu[j] = v;
            if v != 0.0 && j > 0 {
                kernels::axpy(-v, &self.r[j * n..j * n + j], &mut mu[..j]);
            }
        }
    }

    /// Solves `Cᵀ μ = g` in the least-squares sense (`μ = R⁻¹ Q₁ᵀ g`).
    pub fn multipliers(&self, g: &[f64], mu: &mut [f64]) {
        let n = self.n;
        let rc = self.c_rank;
        // the columns of Q₁ are zero from active_dim on
        kernels::gemv_t(&self.q, n, rc, &g[..self.active_dim], mu);
        self.back_substitute(mu);
    }

    /// Multipliers of `C` for the gradient `g = A_Wᵀ s` of the working rows (`s` in
    /// column order of `P`) without forming `g`: `Q₁ᵀ g = P₁ s` (`c_rank × m` instead of
    /// `n × m` for `g` and `n × c_rank` for `Q₁ᵀ g`), then `μ = R⁻¹ Q₁ᵀ g`.
    pub fn multipliers_from_working(&self, s: &[f64], mu: &mut [f64]) {
        let n = self.n;
        let rc = self.c_rank;
        mu[..rc].iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.w_rows {
            if s[c] != 0.0 {
                kernels::axpy(s[c], &self.w_proj[c * n..c * n + rc], &mut mu[..rc]);
            }
        }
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
    /// scratch of [`reflect_cols`]
    idx: Vec<usize>,
    wv: Vec<f64>,
}

impl LevelCod {
    pub fn new(n: usize, mmax: usize) -> Self {
        let mut s = Self {
            mt: Vec::new(),
            tau: Vec::new(),
            perm: Vec::new(),
            rnorm: Vec::new(),
            cn: Vec::new(),
            cn0: Vec::new(),
            rank: 0,
            nz: 0,
            m: 0,
            t: Vec::new(),
            trhs: Vec::new(),
            idx: Vec::new(),
            wv: Vec::new(),
        };
        s.refit(n, mmax);
        s
    }

    /// Re-initializes as [`new`](Self::new) would, reusing the allocations ([`fit`]).
    pub fn refit(&mut self, n: usize, mmax: usize) {
        let mm = mmax.max(1);
        let mn = (mmax + n).max(1);
        fit(&mut self.mt, n * mm, 0.0);
        fit(&mut self.tau, n.min(mmax).max(1), 0.0);
        fit(&mut self.perm, mm, 0);
        fit(&mut self.rnorm, mm, 0.0);
        fit(&mut self.cn, mm, 0.0);
        fit(&mut self.cn0, mm, 0.0);
        self.rank = 0;
        self.nz = 0;
        self.m = 0;
        fit(&mut self.t, mn * n.max(1), 0.0);
        fit(&mut self.trhs, mn, 0.0);
        fit(&mut self.idx, mn, 0);
        self.idx.iter_mut().enumerate().for_each(|(i, v)| *v = i);
        fit(&mut self.wv, mn, 0.0);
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
        let mut rank = 0;
        for j in 0..nz.min(m) {
            let (best, bestv) = self.pivot(j, m);
            if !(bestv > tol) {
                break;
            }
            if best != j {
                self.swap_columns(j, best);
            }
            let col = &mut self.mt[j * nz..j * nz + nz];
            let Some(tau) = make_reflector(&mut col[j..]) else { break };
            self.tau[j] = tau;
            let (head, tail) = self.mt.split_at_mut((j + 1) * nz);
            let vcol = &head[j * nz..];
            // the reflector on all remaining columns at once (four per pass)
            reflect_cols(&vcol[j + 1..nz], tau, tail, nz, j, m - j - 1, &self.idx, &mut self.wv);
            self.downdate_norms(j, m);
            rank += 1;
        }
        self.rank = rank;
    }

    /// Relative pivoting: the column of `[j, m)` with the largest remaining norm relative to
    /// its row norm, and that ratio.
    fn pivot(&self, j: usize, m: usize) -> (usize, f64) {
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
        (best, bestv)
    }

    /// Columns `j` and `best` trade places (with their permutation entries and norms).
    fn swap_columns(&mut self, j: usize, best: usize) {
        let nz = self.nz;
        for i in 0..nz {
            self.mt.swap(j * nz + i, best * nz + i);
        }
        self.perm.swap(j, best);
        self.rnorm.swap(j, best);
        self.cn.swap(j, best);
        self.cn0.swap(j, best);
    }

    /// Remaining norms of the columns after `j` once reflector `j` is applied: downdated
    /// (LAPACK xLAQP2 style), recomputed when cancellation makes the downdate inaccurate.
    fn downdate_norms(&mut self, j: usize, m: usize) {
        let nz = self.nz;
        for l in j + 1..m {
            let c = &self.mt[l * nz..(l + 1) * nz];
            let old = self.cn[l];
            let t = if old > 0.0 { c[j].abs() / old } else { 0.0 };
            let f = (1.0 - t * t).max(0.0);
            let o0 = self.cn0[l];
            if old == 0.0 || f * (old / o0) * (old / o0) <= 1e-4 {
                let v = norm(&c[j + 1..nz]);
                self.cn[l] = v;
                self.cn0[l] = v;
            } else {
                self.cn[l] = old * f.sqrt();
            }
        }
    }

    /// `u ← V u` (`V = H_0 ⋯ H_{r−1}`), `u` of length `nz`.
    #[cfg(test)]
    pub fn apply_v(&self, u: &mut [f64]) {
        let nz = self.nz;
        for j in (0..self.rank).rev() {
            self.apply_h(j, u, nz);
        }
    }
    /// `u ← Vᵀ u`.
    #[cfg(test)]
    pub fn apply_vt(&self, u: &mut [f64]) {
        let nz = self.nz;
        for j in 0..self.rank {
            self.apply_h(j, u, nz);
        }
    }
    #[cfg(test)]
    #[inline]
    fn apply_h(&self, j: usize, u: &mut [f64], nz: usize) {
        let v = &self.mt[j * nz..(j + 1) * nz];
        let s = self.tau[j] * (u[j] + kernels::dot(&v[j + 1..nz], &u[j + 1..nz]));
        u[j] -= s;
        kernels::axpy(-s, &v[j + 1..nz], &mut u[j + 1..nz]);
    }

    /// Solves `min ‖Tᵀ... ‖` on this factorization (`mt`, pivot order `perm`): given
    /// the residual `s` of the working rows (original order, length m) and optionally
    /// the damping pair `(d, e1)` (`e1 = (Vᵀe)[:r]`), writes `y` (length `rank`).
    #[cfg(test)]
    pub fn solve_y(&mut self, s: &[f64], damping: f64, e1: &[f64], y: &mut [f64]) {
        let (m, r, nz) = (self.m, self.rank, self.nz);
        let mt = std::mem::take(&mut self.mt);
        let perm = std::mem::take(&mut self.perm);
        self.solve_tri(&mt, nz, m, r, Some(&perm), s, damping, e1, y);
        self.mt = mt;
        self.perm = perm;
    }

    /// The same on the working rows' triangle read in place from `P` (`a = &P[c_rank..]`,
    /// leading dimension `n`; `m` rows, the first `r` pivots), no permutation.
    pub fn solve_working(&mut self, a: &[f64], ld: usize, m: usize, r: usize, s: &[f64], damping: f64, e1: &[f64], y: &mut [f64]) {
        self.solve_tri(a, ld, m, r, None, s, damping, e1, y);
    }

    /// `min ‖T y − s‖² (+ d²‖y − e1‖²)` with `T[i, j] = mt[i·ld + j]` (`j ≤ min(i, r−1)`;
    /// rows `i < r` lower triangular): forward substitution when `r = m` and `d = 0`,
    /// else a Householder QR of the stacked `[T; d I]`.
    #[inline(never)]
    fn solve_tri(&mut self, mt: &[f64], nz: usize, m: usize, r: usize, perm: Option<&[usize]>, s: &[f64], damping: f64, e1: &[f64], y: &mut [f64]) {
        if r == 0 {
            return;
        }
        let sp = |i: usize| match perm {
            Some(p) => s[p[i]],
            None => s[i],
        };
        // T[i, j] = R[j, i] = mt[i*nz + j]  (j <= min(i, r-1)), rows in pivoted order.
        if r == m && damping == 0.0 {
            for i in 0..r {
                let mut acc = sp(i);
                let ci = &mt[i * nz..];
                for j in 0..i {
                    acc -= ci[j] * y[j];
                }
                y[i] = acc / ci[i];
            }
            return;
        }
        let mm = if damping > 0.0 { m + r } else { m };
        self.stack_damped(mt, nz, m, r, mm, damping);
        let rhs = &mut self.trhs[..mm];
        for i in 0..m {
            rhs[i] = sp(i);
        }
        for i in m..mm {
            rhs[i] = damping * e1[i - m];
        }
        self.triangularize_stacked(m, r, mm, damping > 0.0);
        let (t, rhs) = (&self.t[..mm * r], &self.trhs[..mm]);
        for j in (0..r).rev() {
            let mut acc = rhs[j];
            for l in j + 1..r {
                acc -= t[l * mm + j] * y[l];
            }
            let d = t[j * mm + j];
            y[j] = if d != 0.0 { acc / d } else { 0.0 };
        }
    }

    /// `t ← [T; d I]` (`mm × r`, column-major; the `d I` block only when damped, `mm = m + r`).
    fn stack_damped(&mut self, mt: &[f64], nz: usize, m: usize, r: usize, mm: usize, damping: f64) {
        let t = &mut self.t[..mm * r];
        for j in 0..r {
            let tc = &mut t[j * mm..(j + 1) * mm];
            for i in 0..m {
                tc[i] = if j <= i { mt[i * nz + j] } else { 0.0 };
            }
            for i in m..mm {
                tc[i] = if i - m == j { damping } else { 0.0 };
            }
        }
    }

    /// Householder QR of `t` (`mm × r`), applied to `trhs`. Structure of `[T; d I]`: before
    /// step `j`, column `j` is nonzero only in rows `[j, m)` (`T` lower trapezoidal) and
    /// `[m, m + j]` (fill of the earlier reflections in the damping block, plus its own `d` at
    /// `m + j`), so reflector `j` spans rows `[j, hi)` with `hi = m + j + 1` (`m` when
    /// undamped) and leaves rows `[hi, mm)` of every column untouched.
    fn triangularize_stacked(&mut self, m: usize, r: usize, mm: usize, damped: bool) {
        let (t, rhs) = (&mut self.t[..mm * r], &mut self.trhs[..mm]);
        for j in 0..r {
            let hi = if damped { m + j + 1 } else { m };
            let (head, tail) = t.split_at_mut((j + 1) * mm);
            let col = &mut head[j * mm..];
            let Some(tau) = make_reflector(&mut col[j..hi]) else { continue };
            let v = &col[j + 1..hi];
            reflect_cols(v, tau, tail, mm, j, r - j - 1, &self.idx, &mut self.wv);
            let sacc = tau * (rhs[j] + kernels::dot(v, &rhs[j + 1..hi]));
            rhs[j] -= sacc;
            kernels::axpy(-sacc, v, &mut rhs[j + 1..hi]);
        }
    }
}

/// `β`, `τ` and the scale `1/(x₀ − β)` of the reflector `H = I − τ v vᵀ`,
/// `v = [1; x[1:]/(x₀ − β)]`, `τ = (β − x₀)/β`, that maps `x` (first entry `x₀`, norm `xn`)
/// to `β e₀`.
#[inline]
fn householder(x0: f64, xn: f64) -> (f64, f64, f64) {
    let beta = if x0 >= 0.0 { -xn } else { xn };
    let tau = (beta - x0) / beta;
    let inv = 1.0 / (x0 - beta);
    (beta, tau, inv)
}

/// Replaces `x` by the reflector that maps it to `β e₀`, stored LAPACK style (`β` in `x[0]`,
/// `v[1:]` below it), and returns `τ`; `None` (nothing changed) when `x = 0`.
#[inline]
fn make_reflector(x: &mut [f64]) -> Option<f64> {
    let xn = norm(x);
    if xn == 0.0 {
        return None;
    }
    let (beta, tau, inv) = householder(x[0], xn);
    for v in x[1..].iter_mut() {
        *v *= inv;
    }
    x[0] = beta;
    Some(tau)
}

/// Applies the Householder reflector `I − τ u uᵀ`, `u = [1; v]` on rows
/// `[r0, r0 + 1 + v.len())`, to the `k` columns of `cols` (column `l` at `l·ld`):
/// `uᵀc` of four columns per pass (`gemm_tn`), then one rank-1 update (`rank1`).
/// `idx` must hold `0, 1, …` (at least `k` entries), `w` is scratch (≥ `k`).
fn reflect_cols(v: &[f64], tau: f64, cols: &mut [f64], ld: usize, r0: usize, k: usize, idx: &[usize], w: &mut [f64]) {
    if k == 0 {
        return;
    }
    let len = v.len();
    if len > 0 {
        kernels::gemm_tn(v, len, 1, &cols[r0 + 1..], ld, &idx[..k], len, &mut w[..k], 1);
    } else {
        w[..k].iter_mut().for_each(|t| *t = 0.0);
    }
    for l in 0..k {
        let s = tau * (cols[l * ld + r0] + w[l]);
        cols[l * ld + r0] -= s;
        w[l] = s;
    }
    if len > 0 {
        kernels::rank1(&mut cols[r0 + 1..], ld, &w[..k], v);
    }
}

/// `√(a² + b²)`; falls back to `hypot` where the squares could over- or underflow.
#[inline]
pub(crate) fn fast_hypot(a: f64, b: f64) -> f64 {
    let h = (a * a + b * b).sqrt();
    if h.is_finite() && h > 1e-150 {
        h
    } else {
        a.hypot(b)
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

#[cfg(test)]
mod tests {
    //! Oracle for the updated level decomposition: after every update, the maintained
    //! `Q`, `R`, `P = Qᵀ A_Wᵀ`, rank and least-squares step are compared with a fresh
    //! recomputation from the current rows (column-pivoted QR of `Zᵀ A_Wᵀ` computed
    //! from scratch, the previous per-iteration method).
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn gauss(rng: &mut ChaCha8Rng) -> f64 {
        // Box–Muller
        let u: f64 = rng.random::<f64>().max(1e-300);
        let v: f64 = rng.random();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    thread_local! {
        /// When set, random rows are zero beyond a random support (column block
        /// structure: exercises the active dimension `active_dim`).
        static SPARSE_COLS: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }

    fn rand_row(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
        let s = 10f64.powf(rng.random_range(-1.0..1.0));
        let mut a: Vec<f64> = (0..n).map(|_| s * gauss(rng)).collect();
        if SPARSE_COLS.with(|c| c.get()) && rng.random_bool(0.8) {
            let sup = rng.random_range(1..=n);
            a[sup..].iter_mut().for_each(|v| *v = 0.0);
        }
        a
    }

    /// A row that is an exact combination of the given rows (or a random row when none).
    fn combo(rng: &mut ChaCha8Rng, n: usize, rows: &[&Vec<f64>]) -> Vec<f64> {
        if rows.is_empty() {
            return rand_row(rng, n);
        }
        let mut a = vec![0.0; n];
        for r in rows {
            if rng.random_bool(0.6) {
                let c = gauss(rng);
                for i in 0..n {
                    a[i] += c * r[i];
                }
            }
        }
        if a.iter().all(|v| *v == 0.0) {
            a.copy_from_slice(rows[0]);
        }
        a
    }

    struct Stats {
        updates: usize,
        fallbacks: usize,
        checks: usize,
        max_step_err: f64,
        max_p_err: f64,
        max_q_err: f64,
    }

    /// Least-squares step `Δx` for the residual `s` (and damping `d`, target `v`) from a
    /// fresh column-pivoted QR of `Zᵀ A_Wᵀ` (the per-iteration recompute).
    fn fresh_step(cqr: &ConstraintQr, rows: &[Vec<f64>], s: &[f64], d: f64, v: &[f64]) -> (Vec<f64>, usize) {
        let n = cqr.n;
        let nz = cqr.nz();
        let m = rows.len();
        let mut cod = LevelCod::new(n, m.max(1));
        let z = cqr.z();
        for (c, a) in rows.iter().enumerate() {
            for j in 0..nz {
                cod.mt[c * nz + j] = dot_s(&z[j * n..(j + 1) * n], a);
            }
            cod.rnorm[c] = norm(a);
        }
        cod.factor(nz, m, cqr.tol_rank);
        let r = cod.rank;
        let mut e = vec![0.0; nz];
        for j in 0..nz {
            e[j] = dot_s(&z[j * n..(j + 1) * n], v);
        }
        cod.apply_vt(&mut e);
        let mut y = vec![0.0; r.max(1)];
        cod.solve_y(s, d, &e[..r], &mut y[..r]);
        let mut u = vec![0.0; nz];
        u[..r].copy_from_slice(&y[..r]);
        if d > 0.0 {
            u[r..].copy_from_slice(&e[r..]);
        }
        cod.apply_v(&mut u);
        let mut dx = vec![0.0; n];
        for j in 0..nz {
            for i in 0..n {
                dx[i] += z[j * n + i] * u[j];
            }
        }
        (dx, r)
    }

    fn dot_s(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    /// Step from the maintained decomposition (what `level_step` does).
    fn updated_step(cqr: &ConstraintQr, s_by_id: &dyn Fn(usize) -> f64, d: f64, v: &[f64]) -> Vec<f64> {
        let n = cqr.n;
        let nz = cqr.nz();
        let (m, r) = (cqr.w_rows, cqr.w_pivots);
        let mut cod = LevelCod::new(n, m.max(1));
        let s: Vec<f64> = (0..m).map(|c| s_by_id(cqr.w_ids[c])).collect();
        let z = cqr.z();
        let e: Vec<f64> = (0..nz).map(|j| dot_s(&z[j * n..(j + 1) * n], v)).collect();
        let mut y = vec![0.0; r.max(1)];
        cod.solve_working(&cqr.w_proj[cqr.c_rank..], n, m, r, &s, d, &e[..r], &mut y[..r]);
        let mut u = vec![0.0; nz];
        u[..r].copy_from_slice(&y[..r]);
        if d > 0.0 {
            u[r..].copy_from_slice(&e[r..]);
        }
        let mut dx = vec![0.0; n];
        for j in 0..nz {
            for i in 0..n {
                dx[i] += z[j * n + i] * u[j];
            }
        }
        dx
    }

    fn check(cqr: &ConstraintQr, crow: &[Vec<f64>], wrows: &[(usize, Vec<f64>)], rng: &mut ChaCha8Rng, st: &mut Stats) {
        let n = cqr.n;
        let rc = cqr.c_rank;
        // Q orthonormal
        for a in 0..n {
            for b in 0..n {
                let v = dot_s(cqr.qcol(a), cqr.qcol(b)) - if a == b { 1.0 } else { 0.0 };
                st.max_q_err = st.max_q_err.max(v.abs());
            }
        }
        // Q = diag(Q₁₁, I) beyond the active dimension, P zero there
        let qs = cqr.active_dim;
        for j in 0..n {
            for i in 0..n {
                if i >= qs || j >= qs {
                    assert_eq!(cqr.q[j * n + i], if i == j { 1.0 } else { 0.0 }, "Q outside its active block (qs = {qs})");
                }
            }
        }
        for c in 0..cqr.w_rows {
            assert!(cqr.w_proj[c * n + qs..(c + 1) * n].iter().all(|v| *v == 0.0), "P nonzero beyond qs");
        }
        // Cᵀ = Q₁ R
        assert_eq!(crow.len(), rc);
        for (j, a) in crow.iter().enumerate() {
            for i in 0..n {
                let mut v = 0.0;
                for l in 0..=j {
                    v += cqr.q[l * n + i] * cqr.r[j * n + l];
                }
                let err = (v - a[i]).abs() / norm(a);
                assert!(err < 1e-11, "C = Q1 R off by {err:e}");
            }
        }
        // P = Qᵀ A_Wᵀ and the triangle structure
        assert_eq!(cqr.w_rows, wrows.len());
        let mut ordered = Vec::new();
        for c in 0..cqr.w_rows {
            let (id, a) = wrows.iter().find(|(id, _)| *id == cqr.w_ids[c]).expect("id");
            let an = norm(a);
            assert!((cqr.w_norms[c] - an).abs() <= 1e-14 * an);
            for j in 0..n {
                let fresh = dot_s(cqr.qcol(j), a);
                let err = (cqr.w_proj[c * n + j] - fresh).abs() / an;
                st.max_p_err = st.max_p_err.max(err);
            }
            if c < cqr.w_pivots {
                assert!(cqr.w_proj[c * n + rc + c].abs() > cqr.tol_rank * an, "pivot diagonal");
                for j in rc + c + 1..n {
                    assert_eq!(cqr.w_proj[c * n + j], 0.0, "triangle");
                }
            } else {
                let f = norm(&cqr.w_proj[c * n + rc + cqr.w_pivots..(c + 1) * n]);
                assert!(f <= cqr.tol_rank * an * (1.0 + 1e-6), "dependent row with a free component {:e}", f / an);
            }
            ordered.push((*id, a.clone()));
        }
        // the least-squares step (plain and damped) against a fresh recompute
        let resid: Vec<f64> = ordered.iter().map(|_| gauss(rng)).collect();
        let rows: Vec<Vec<f64>> = ordered.iter().map(|(_, a)| a.clone()).collect();
        let ids: Vec<usize> = ordered.iter().map(|(id, _)| *id).collect();
        let s_by_id = |id: usize| resid[ids.iter().position(|v| *v == id).unwrap()];
        let v: Vec<f64> = (0..n).map(|_| gauss(rng)).collect();
        for d in [0.0, 0.3] {
            let (fresh, rank) = fresh_step(cqr, &rows, &resid, d, &v);
            assert_eq!(rank, cqr.w_pivots, "rank of the updated decomposition differs from a fresh one");
            let upd = updated_step(cqr, &s_by_id, d, &v);
            let scale = norm(&fresh).max(1e-300);
            let err = fresh.iter().zip(&upd).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
            st.max_step_err = st.max_step_err.max(err);
        }
        st.checks += 1;
    }

    /// The triangle / damped least-squares solve against the normal equations
    /// `(TᵀT + d²I) y = Tᵀ s + d² e` (well conditioned random cases).
    #[test]
    fn damped_triangle_solve_matches_normal_equations() {
        let mut worst: f64 = 0.0;
        for seed in 0..400u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let r = rng.random_range(1..=8);
            let m = r + rng.random_range(0..=5);
            let ld = r + rng.random_range(0..3);
            let d = if rng.random_bool(0.2) { 0.0 } else { 10f64.powf(rng.random_range(-2.0..0.5)) };
            // T[i, j] = mt[i·ld + j], lower trapezoidal with a dominant diagonal
            let mut mt = vec![0.0; m * ld];
            for i in 0..m {
                for j in 0..r.min(i + 1) {
                    mt[i * ld + j] = gauss(&mut rng) + if i == j { 3.0 } else { 0.0 };
                }
            }
            let s: Vec<f64> = (0..m).map(|_| gauss(&mut rng)).collect();
            let e: Vec<f64> = (0..r).map(|_| gauss(&mut rng)).collect();
            let mut cod = LevelCod::new(ld.max(m), m);
            let mut y = vec![0.0; r];
            cod.solve_working(&mt, ld, m, r, &s, d, &e, &mut y);
            // normal equations, Gaussian elimination
            let mut a = vec![vec![0.0; r + 1]; r];
            for p in 0..r {
                for q in 0..r {
                    a[p][q] = (0..m).map(|i| mt[i * ld + p] * mt[i * ld + q]).sum::<f64>() + if p == q { d * d } else { 0.0 };
                }
                a[p][r] = (0..m).map(|i| mt[i * ld + p] * s[i]).sum::<f64>() + d * d * e[p];
            }
            for p in 0..r {
                for q in p + 1..r {
                    let f = a[q][p] / a[p][p];
                    for c in p..=r {
                        a[q][c] -= f * a[p][c];
                    }
                }
            }
            let mut z = vec![0.0; r];
            for p in (0..r).rev() {
                z[p] = (a[p][r] - (p + 1..r).map(|c| a[p][c] * z[c]).sum::<f64>()) / a[p][p];
            }
            let scale = norm(&z).max(1.0);
            for p in 0..r {
                worst = worst.max((y[p] - z[p]).abs() / scale);
            }
        }
        assert!(worst < 1e-12, "triangle solve off by {worst:e}");
    }

    /// Random sequences of working-set and constraint changes: the updated level
    /// decomposition equals a fresh recompute to a tight tolerance, with the same rank
    /// (rank tolerance `tol_rank = 1e-9` relative; dependent rows are exact combinations, so
    /// the rank is unambiguous), and the update (not the fallback) is the normal path.
    #[test]
    fn updated_level_decomposition_matches_recompute() {
        let mut st = Stats { updates: 0, fallbacks: 0, checks: 0, max_step_err: 0.0, max_p_err: 0.0, max_q_err: 0.0 };
        let mut ops = 0usize;
        // seeds from 300 on: rows zero beyond a random support (active dimension)
        for seed in 0..450u64 {
            SPARSE_COLS.with(|c| c.set(seed >= 300));
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let n = rng.random_range(3..=16);
            let mmax = rng.random_range(1..=n.min(9) + 2);
            let mut cqr = ConstraintQr::new(n, mmax);
            let mut cod = LevelCod::new(n, mmax);
            let mut crow: Vec<Vec<f64>> = Vec::new();
            let mut wrows: Vec<(usize, Vec<f64>)> = Vec::new();
            let mut next_id = 0usize;
            // initial constraints
            for _ in 0..rng.random_range(0..n / 2 + 1) {
                let a = rand_row(&mut rng, n);
                if cqr.try_add(&a, norm(&a), 1e-9, next_id) {
                    crow.push(a);
                }
                next_id += 1;
            }
            // initial working set, built from scratch
            let m0 = rng.random_range(0..=mmax);
            for k in 0..m0 {
                let a = if k > 0 && rng.random_bool(0.25) {
                    let refs: Vec<&Vec<f64>> = wrows.iter().map(|(_, a)| a).chain(crow.iter()).collect();
                    combo(&mut rng, n, &refs)
                } else {
                    rand_row(&mut rng, n)
                };
                wrows.push((next_id, a));
                next_id += 1;
            }
            let rebuild = |cqr: &mut ConstraintQr, cod: &mut LevelCod, wrows: &[(usize, Vec<f64>)]| {
                let mut buf = vec![0.0; n * wrows.len().max(1)];
                for (c, (id, a)) in wrows.iter().enumerate() {
                    buf[c * n..(c + 1) * n].copy_from_slice(a);
                    cqr.w_ids[c] = *id;
                    cqr.w_norms[c] = norm(a);
                }
                let idx: Vec<usize> = (0..wrows.len()).collect();
                cqr.w_rebuild(&buf, &idx, cod);
            };
            rebuild(&mut cqr, &mut cod, &wrows);
            check(&cqr, &crow, &wrows, &mut rng, &mut st);
            for _ in 0..40 {
                let before = cqr.w_updates;
                match rng.random_range(0..4) {
                    0 if wrows.len() < mmax => {
                        // a row enters W: random, or dependent on W and C
                        let a = if rng.random_bool(0.3) {
                            let refs: Vec<&Vec<f64>> = wrows.iter().map(|(_, a)| a).chain(crow.iter()).collect();
                            combo(&mut rng, n, &refs)
                        } else {
                            rand_row(&mut rng, n)
                        };
                        cqr.w_add(&a, norm(&a), next_id);
                        wrows.push((next_id, a));
                        next_id += 1;
                    }
                    1 if !wrows.is_empty() => {
                        let k = rng.random_range(0..wrows.len());
                        let id = wrows.remove(k).0;
                        let c = cqr.w_col(id).unwrap();
                        cqr.w_remove(c);
                    }
                    2 => {
                        // a row enters C: random, or a combination of working rows (which
                        // makes a pivot dependent on C: the fallback)
                        let a = if rng.random_bool(0.2) && !wrows.is_empty() {
                            let refs: Vec<&Vec<f64>> = wrows.iter().map(|(_, a)| a).collect();
                            combo(&mut rng, n, &refs)
                        } else {
                            rand_row(&mut rng, n)
                        };
                        if cqr.try_add(&a, norm(&a), 1e-9, next_id) {
                            crow.push(a);
                        }
                        next_id += 1;
                    }
                    3 if !crow.is_empty() => {
                        let pos = rng.random_range(0..crow.len());
                        cqr.remove(pos);
                        crow.remove(pos);
                    }
                    _ => continue,
                }
                ops += 1;
                if cqr.w_updates > before {
                    st.updates += 1;
                }
                if !cqr.w_current {
                    st.fallbacks += 1;
                    rebuild(&mut cqr, &mut cod, &wrows);
                }
                check(&cqr, &crow, &wrows, &mut rng, &mut st);
            }
        }
        eprintln!(
            "ops {ops}, updates {}, fallback rebuilds {}, checks {}, max |ΔP|/‖a‖ {:.1e}, max |QᵀQ − I| {:.1e}, max step error {:.1e}",
            st.updates, st.fallbacks, st.checks, st.max_p_err, st.max_q_err, st.max_step_err
        );
        assert!(st.max_q_err < 1e-13, "Q lost orthogonality: {:e}", st.max_q_err);
        assert!(st.max_p_err < 1e-13, "P = QᵀA_Wᵀ drifted: {:e}", st.max_p_err);
        assert!(st.max_step_err < 1e-10, "step differs from a fresh recompute: {:e}", st.max_step_err);
        assert!(st.fallbacks * 20 < ops, "the fallback is not the exception: {} of {ops}", st.fallbacks);
        assert!(st.updates * 2 > ops, "few updates: {} of {ops}", st.updates);
    }
}
