//! Dedicated solver: lexicographic primal active set over one shared, updated
//! orthogonal decomposition ([`crate::hcod`]).
//!
//! Level `k` (digest eq. 3.35, order 3.36) is solved as the convex problem
//! `min Σ_{i∈k} dist(a_i x, [lo_i, hi_i])²` (= `min ‖w_k‖²`) with every higher level
//! held at its optimal slack: rows of higher levels with nonzero slack and equality
//! rows are *frozen* equalities (`a_i x = a_i x*`, i.e. `lo ≤ a_i x + w_i* ≤ hi` with the
//! relaxed bound attained), rows with zero slack stay hard inequalities. The level's
//! working set `W_k` (rows with a side) enters the least-squares objective; inactive
//! rows are kept inside their bounds by the ratio test. Steps are taken in
//! `Z = null(C)`; a blocking row of a higher level is added to `C` (Householder update),
//! a wrong-sign multiplier removes it (Givens downdate), a working row on the wrong
//! side at the sub-problem optimum is switched/dropped (this strictly decreases the
//! level objective). After the last level, the remaining freedom is resolved by
//! `min ‖x − x_ref‖²_W` subject to the same hard constraints.
use crate::compare::{dot, row_slack};
use crate::kernels::norm;
use crate::error::HqpError;
use crate::hcod::{cholesky_solve, fit, ConstraintQr, LevelCod};
use crate::kernels;
use crate::hierarchy::Hierarchy;

/// Which bound of a row is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BoundSide {
    /// `a x = lo` (or `a x + w = lo` with `w > 0`).
    Lower,
    /// `a x = hi` (or violated above).
    Upper,
    /// Equality row (`lo = hi`), or a row frozen at a relaxed bound.
    Equal,
}

/// One active row of a level (or of the hard bounds).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ActiveRow {
    /// Row index within its level (variable index for bounds).
    pub row: usize,
    /// Which bound.
    pub bound: BoundSide,
}

/// Per-level active rows, usable as a warm start.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ActiveSet {
    /// Active rows of each level.
    pub levels: Vec<Vec<ActiveRow>>,
    /// Active hard bounds.
    pub bounds: Vec<ActiveRow>,
}

/// Termination status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Every level (and the regularization) reached its optimum.
    Optimal,
    /// The iteration cap was hit; `x` is feasible for the hard bounds and the levels
    /// solved so far, the remaining ones are approximate.
    IterationLimit,
    /// (Cascade only) Clarabel reported reduced accuracy at some stage.
    Inaccurate,
}

/// Result of a solve. Allocated once per shape and overwritten in place.
#[derive(Debug, Clone, Default)]
pub struct Solution {
    /// Primal solution.
    pub x: Vec<f64>,
    /// Slack of each level implied by `x`: `w_k = clip(A_k x, lo_k, hi_k) − A_k x`.
    pub slacks: Vec<Vec<f64>>,
    /// `‖w_k‖₂`.
    pub slack_norms: Vec<f64>,
    /// Active rows per level at the solution.
    pub active: Vec<Vec<ActiveRow>>,
    /// Active hard bounds at the solution.
    pub active_bounds: Vec<ActiveRow>,
    /// Lagrange multipliers of the hard constraints at the final (regularization)
    /// stage, per level row (0 for rows that are not in the working set): the KKT
    /// condition `∇½‖x − x_ref‖²_W = Σ μ_i a_i` holds. Each level's own multipliers for
    /// its least-squares problem are its slacks (`λ_k = w_k`).
    pub multipliers: Vec<Vec<f64>>,
    /// Multipliers of the hard bounds at the final stage.
    pub bound_multipliers: Vec<f64>,
    /// Total active-set iterations (one step each).
    pub iterations: usize,
    /// Iterations per stage (levels, then the regularization).
    pub level_iterations: Vec<usize>,
    /// Termination status.
    pub status: Status,
}

impl Default for Status {
    fn default() -> Self {
        Status::Optimal
    }
}

impl Solution {
    /// Levels whose slack norm exceeds `tol` (infeasible levels, met in least squares).
    pub fn infeasible_levels(&self, tol: f64) -> Vec<usize> {
        self.slack_norms.iter().enumerate().filter(|(_, n)| **n > tol).map(|(k, _)| k).collect()
    }
    /// The active set (for warm starting another solver).
    pub fn active_set(&self) -> ActiveSet {
        ActiveSet { levels: self.active.clone(), bounds: self.active_bounds.clone() }
    }
    /// Re-initializes in place for the shape of `h` (zeros, no active rows), reusing the allocations.
    pub(crate) fn reshape(&mut self, h: &Hierarchy) {
        let p = h.levels.len();
        fit(&mut self.x, h.n, 0.0);
        self.slacks.truncate(p);
        self.multipliers.truncate(p);
        self.active.truncate(p);
        for (k, l) in h.levels.iter().enumerate() {
            if k == self.slacks.len() {
                self.slacks.push(Vec::new());
                self.multipliers.push(Vec::new());
                self.active.push(Vec::new());
            }
            fit(&mut self.slacks[k], l.m, 0.0);
            fit(&mut self.multipliers[k], l.m, 0.0);
            self.active[k].clear();
            self.active[k].reserve(l.m);
        }
        fit(&mut self.slack_norms, p, 0.0);
        self.active_bounds.clear();
        let nb = if h.bounds.is_some() { h.n } else { 0 };
        self.active_bounds.reserve(nb);
        fit(&mut self.bound_multipliers, nb, 0.0);
        self.iterations = 0;
        fit(&mut self.level_iterations, p + 1, 0);
        self.status = Status::Optimal;
    }

    pub(crate) fn shaped(h: &Hierarchy) -> Self {
        let mut s = Solution::default();
        s.reshape(h);
        s
    }
}

/// Solver options (all tolerances relative; see the README).
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Rank tolerance: a row is linearly dependent on the current constraints / pivots
    /// when its remaining component is `≤ tol_rank · ‖a_i‖`. Also the minimum relative
    /// rate `|a_i·Δx| / (‖a_i‖‖Δx‖)` for a row to block a step. Default `1e-9`.
    pub tol_rank: f64,
    /// Feasibility tolerance: a row is violated / on the wrong side when off by more than
    /// `tol_feas · (|b_i| + ‖a_i‖‖x‖)`. Default `1e-12` (≈ 4500 ε, above the rounding of
    /// `a_i·x − b_i`). With `1e-10` (the default until 2026-12) a joint-limit row with
    /// `|b| ≈ 3·10⁴` could sit 3e-6 past its bound through warm starts, and the lower levels
    /// used that room (whole-body controller, full formulation, `osid-tasks`
    /// `tests/reach_and_maps.rs`).
    pub tol_feas: f64,
    /// Multiplier tolerance: a hard constraint is released when its (row-normalized)
    /// multiplier has the wrong sign by more than `tol_mult · (gradient scale)`. The
    /// gradient scale `Σ_i ‖a_i‖ (|b_i| + ‖a_i‖ ‖x‖)` over the level's working rows bounds
    /// the rounding error of the gradient divided by ε, so the default `1e-12` (≈ 4500 ε)
    /// stays clear of noise. `1e-9` (the default until 2026-12) kept a wrong-sign
    /// multiplier on a controller hierarchy (`tests/data/hrp2c_seed91_explicit.txt`,
    /// posture slack 82.84450 instead of 82.84389).
    pub tol_mult: f64,
    /// Iteration cap; 0 = automatic `10·(n + rows) + 100`.
    pub max_iterations: usize,
    /// Use the previous solve's active set and `x` as the starting guess. Default true.
    pub warm_start: bool,
    /// What a damped level's `d²‖x − x₀‖²` pulls towards ([`DampingAnchor`]). Default
    /// [`DampingAnchor::Start`].
    pub damping_anchor: DampingAnchor,
}

/// The point `x₀` of a damped level's term `d²‖x − x₀‖²` (`Hierarchy::set_damping`); serde,
/// [`std::str::FromStr`] and [`std::fmt::Display`]: `start`, `reference`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingAnchor {
    /// `x₀` = the iterate when the level's stage starts (SOTH's per-stage damping): the level
    /// moves as little as it can from where the levels above left `x`. That point depends on
    /// the path the solve took (a warm start reaches the higher levels' optimal set at a
    /// different point than a cold one), so a damped level's solution, and every level below
    /// it, can differ between a warm and a cold solve.
    #[default]
    Start,
    /// `x₀` = the regularization reference `x_ref` (0 when unset): the level solves
    /// `min ‖w_k‖² + d²‖x − x_ref‖²` over the optimal set of the levels above, a strictly
    /// convex problem with one solution, the same warm or cold (Tikhonov regularization of
    /// the level towards the final stage's target).
    Reference,
}

impl DampingAnchor {
    /// Each anchor with its name (serde, [`std::str::FromStr`], [`std::fmt::Display`]).
    pub const NAMES: [(DampingAnchor, &'static str); 2] = [(DampingAnchor::Start, "start"), (DampingAnchor::Reference, "reference")];
}

impl std::fmt::Display for DampingAnchor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (_, name) = DampingAnchor::NAMES.iter().find(|(a, _)| a == self).unwrap_or(&DampingAnchor::NAMES[0]);
        f.write_str(name)
    }
}

impl std::str::FromStr for DampingAnchor {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let found = DampingAnchor::NAMES.iter().find(|(_, n)| *n == s);
        found.map(|(a, _)| *a).ok_or_else(|| format!("`{s}` is not one of `start`, `reference`"))
    }
}

impl Default for Options {
    fn default() -> Self {
        Options { tol_rank: 1e-9, tol_feas: 1e-12, tol_mult: 1e-12, max_iterations: 0, warm_start: true, damping_anchor: DampingAnchor::Start }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    /// Row of a level not reached yet.
    Pending,
    /// `-inf ≤ a x ≤ inf`.
    Free,
    /// Hard inequality (or current-level row) not in any working set.
    Inactive,
    /// In the current level's least-squares working set.
    Ls(BoundSide),
    /// Hard inequality active in `C`.
    Hard(BoundSide),
    /// Frozen equality in `C`.
    FrozenC,
    /// Frozen equality linearly dependent on `C` (kept by the ratio test).
    FrozenDep,
}

const NO_SIDE: u8 = 0;

/// Tightened side check (see the full-step side check in `run`): a working row on the
/// feasible side is dropped when it exceeds `TIGHT_FRAC` times the largest working
/// residual, but never below `max(TIGHT_FLOOR_REL · t, TIGHT_FLOOR_EPS · ε · scale)`.
const TIGHT_FRAC: f64 = 1e-2;
const TIGHT_FLOOR_REL: f64 = 1e-3;
const TIGHT_FLOOR_EPS: f64 = 1e3;


fn side_code(s: BoundSide) -> u8 {
    match s {
        BoundSide::Lower => 1,
        BoundSide::Upper => 2,
        BoundSide::Equal => 3,
    }
}
fn code_side(c: u8) -> Option<BoundSide> {
    match c {
        1 => Some(BoundSide::Lower),
        2 => Some(BoundSide::Upper),
        3 => Some(BoundSide::Equal),
        _ => None,
    }
}

/// The dedicated HQP solver with its preallocated workspace and warm-start memory.
#[derive(Debug, Clone)]
pub struct ActiveSetSolver {
    opts: Options,
    n: usize,
    rows_per_level: Vec<usize>,
    has_bounds: bool,
    /// offsets into global rows: bounds rows `[0, nb)`, level k rows `[off[k], off[k+1])`
    nb: usize,
    off: Vec<usize>,
    nrows: usize,
    st: Vec<St>,
    side_frozen: Vec<u8>,
    ax: Vec<f64>,
    rate: Vec<f64>,
    anorm: Vec<f64>,
    /// support of each row (one past its last nonzero): dots with it stop there
    rsup: Vec<usize>,
    /// support of `dx` (rows of `Z` beyond the active dimension are zero)
    dxs: usize,
    /// lazy ratio test: `ax[i]` of an inactive row is exact as of the path length
    /// `axp[i]` (`Σ α‖Δx‖` of the solve so far, `path`), so `|a_i x − ax[i]| ≤
    /// ‖a_i‖ (path − axp[i])`; `INFINITY` marks a row whose rate this step computed
    axp: Vec<f64>,
    path: f64,
    target: Vec<f64>,
    prev_side: Vec<u8>,
    prev_x: Vec<f64>,
    has_prev: bool,
    cqr: ConstraintQr,
    cod: LevelCod,
    wlist: Vec<usize>,
    resid: Vec<f64>,
    /// freeze classification of the working rows (column order of `cqr.wp`).
    wfrozen: Vec<bool>,
    y: Vec<f64>,
    u: Vec<f64>,
    e: Vec<f64>,
    dx: Vec<f64>,
    g: Vec<f64>,
    mu: Vec<f64>,
    x0: Vec<f64>,
    unit: Vec<f64>,
    hbuf: Vec<f64>,
    sol: Solution,
    /// the current solve is warm-started (`prev_side` describes the previous solution)
    warm_now: bool,
    /// anti-cycling: rows of `C` the current stage may no longer drop (see `run`), and
    /// the list of those set, to clear them at the next stage
    pinned: Vec<bool>,
    pinned_list: Vec<usize>,
}

impl ActiveSetSolver {
    /// Allocates the workspace for the shape of `h` (n, rows per level, bounds).
    pub fn new(h: &Hierarchy, opts: Options) -> Self {
        let mut s = ActiveSetSolver {
            opts,
            n: 0,
            rows_per_level: Vec::new(),
            has_bounds: false,
            nb: 0,
            off: Vec::new(),
            nrows: 0,
            st: Vec::new(),
            side_frozen: Vec::new(),
            ax: Vec::new(),
            rate: Vec::new(),
            anorm: Vec::new(),
            rsup: Vec::new(),
            dxs: 0,
            axp: Vec::new(),
            path: 0.0,
            target: Vec::new(),
            prev_side: Vec::new(),
            prev_x: Vec::new(),
            has_prev: false,
            cqr: ConstraintQr::new(0, 0),
            cod: LevelCod::new(0, 0),
            wlist: Vec::new(),
            resid: Vec::new(),
            wfrozen: Vec::new(),
            y: Vec::new(),
            u: Vec::new(),
            e: Vec::new(),
            dx: Vec::new(),
            g: Vec::new(),
            mu: Vec::new(),
            x0: Vec::new(),
            unit: Vec::new(),
            hbuf: Vec::new(),
            sol: Solution::default(),
            warm_now: false,
            pinned: Vec::new(),
            pinned_list: Vec::new(),
        };
        s.reshape(h);
        s
    }

    /// The options.
    pub fn options(&self) -> &Options {
        &self.opts
    }
    /// Changes the options (keeps the workspace).
    pub fn set_options(&mut self, opts: Options) {
        self.opts = opts;
    }

    fn reshape(&mut self, h: &Hierarchy) {
        let n = h.n;
        self.n = n;
        self.rows_per_level.clear();
        self.rows_per_level.extend(h.levels.iter().map(|l| l.m));
        self.has_bounds = h.bounds.is_some();
        self.nb = if self.has_bounds { n } else { 0 };
        self.off.clear();
        let mut o = self.nb;
        for l in &h.levels {
            self.off.push(o);
            o += l.m;
        }
        self.off.push(o);
        self.nrows = o;
        let nr = o;
        // Buffers are refitted, not reallocated (`fit`): a controller changes shape on the ticks
        // where its contact set changes, and those ticks must not pay for fresh memory.
        fit(&mut self.st, nr, St::Pending);
        fit(&mut self.side_frozen, nr, NO_SIDE);
        fit(&mut self.ax, nr, 0.0);
        fit(&mut self.rate, nr, 0.0);
        fit(&mut self.anorm, nr, 0.0);
        fit(&mut self.rsup, nr, 0);
        fit(&mut self.axp, nr, 0.0);
        fit(&mut self.target, nr, 0.0);
        fit(&mut self.prev_side, nr, NO_SIDE);
        fit(&mut self.pinned, nr, false);
        self.pinned_list.clear();
        self.pinned_list.reserve(nr);
        fit(&mut self.prev_x, n, 0.0);
        self.has_prev = false;
        let mmax = h.levels.iter().map(|l| l.m).max().unwrap_or(0);
        self.cqr.refit(n, mmax);
        self.cqr.wtol = self.opts.tol_rank;
        self.cod.refit(n, mmax);
        self.wlist.clear();
        self.wlist.reserve(mmax);
        fit(&mut self.resid, mmax.max(1), 0.0);
        fit(&mut self.wfrozen, mmax.max(1), false);
        fit(&mut self.y, n.max(1), 0.0);
        fit(&mut self.u, n.max(1), 0.0);
        fit(&mut self.e, n.max(1), 0.0);
        fit(&mut self.dx, n, 0.0);
        fit(&mut self.g, n, 0.0);
        fit(&mut self.mu, n.max(1), 0.0);
        fit(&mut self.x0, n, 0.0);
        fit(&mut self.unit, n, 0.0);
        if h.reg.weights.is_some() {
            fit(&mut self.hbuf, n * n, 0.0);
        } else {
            self.hbuf.clear();
        }
        self.sol.reshape(h);
    }

    /// Forgets the previous active set and `x` (next solve is a cold start).
    pub fn reset_warm_start(&mut self) {
        self.has_prev = false;
        self.prev_side.iter_mut().for_each(|v| *v = NO_SIDE);
    }

    /// Sets the warm-start guess explicitly (e.g. from another solver's solution).
    /// Rows out of range are ignored.
    pub fn set_warm_start(&mut self, active: &ActiveSet, x: Option<&[f64]>) {
        self.prev_side.iter_mut().for_each(|v| *v = NO_SIDE);
        for (k, rows) in active.levels.iter().enumerate() {
            if k >= self.rows_per_level.len() {
                break;
            }
            for r in rows {
                if r.row < self.rows_per_level[k] {
                    self.prev_side[self.off[k] + r.row] = side_code(r.bound);
                }
            }
        }
        if self.has_bounds {
            for r in &active.bounds {
                if r.row < self.n {
                    self.prev_side[r.row] = side_code(r.bound);
                }
            }
        }
        match x {
            Some(x) if x.len() == self.n && x.iter().all(|v| v.is_finite()) => self.prev_x.copy_from_slice(x),
            _ => {
                let xs = self.sol.x.clone();
                if xs.len() == self.n {
                    self.prev_x.copy_from_slice(&xs);
                }
            }
        }
        self.has_prev = true;
    }

    /// The last solution (also returned by [`solve`](Self::solve)).
    pub fn solution(&self) -> &Solution {
        &self.sol
    }

    #[inline]
    fn level_of(&self, gr: usize) -> Option<usize> {
        if gr < self.nb {
            return None;
        }
        // levels are few: linear scan
        let mut k = 0;
        while self.off[k + 1] <= gr {
            k += 1;
        }
        Some(k)
    }

    fn row_vec<'a>(unit: &'a mut [f64], h: &'a Hierarchy, nb: usize, off: &[usize], gr: usize) -> &'a [f64] {
        if gr < nb {
            unit.iter_mut().for_each(|v| *v = 0.0);
            unit[gr] = 1.0;
            unit
        } else {
            let mut k = 0;
            while off[k + 1] <= gr {
                k += 1;
            }
            h.levels[k].row(gr - off[k])
        }
    }

    fn add_to_c(&mut self, h: &Hierarchy, gr: usize) -> bool {
        let tol = 0.5 * self.opts.tol_rank;
        let an = self.anorm[gr];
        let nb = self.nb;
        if gr < nb {
            return self.cqr.try_add_unit(gr, tol, gr);
        }
        let a = Self::row_vec(&mut self.unit, h, nb, &self.off, gr);
        self.cqr.try_add(a, an, tol, gr)
    }

    /// Solves the hierarchy. Reallocates only if the shape (n, rows per level, bounds,
    /// presence of weights) differs from the previous call (then the warm start is lost).
    pub fn solve(&mut self, h: &Hierarchy) -> Result<&Solution, HqpError> {
        self.prepare(h)?;
        self.run(h);
        Ok(&self.sol)
    }

    /// Validates `h` and refits the workspace if its shape differs from the last call's.
    fn prepare(&mut self, h: &Hierarchy) -> Result<(), HqpError> {
        h.validate()?;
        if !h.same_shape(self.n, &self.rows_per_level, self.has_bounds) || (h.reg.weights.is_some() && self.hbuf.len() != h.n * h.n) {
            self.reshape(h);
        }
        Ok(())
    }

    /// Solves the hierarchy from the starting point `x_start` instead of the previous solution.
    ///
    /// For callers whose variables are coordinates in a basis that changes between calls (the
    /// reduced formulation's `(u, ψ)` are coordinates in kernels recomputed each tick): the
    /// previous solution, mapped into this call's coordinates, is a far better start than the
    /// previous coordinates. The previous active set (which rows sat at which bound) is kept when
    /// the shape is the same; after a change of shape only `x_start` is carried over. The solution
    /// does not depend on the start, except at levels damped towards their stage's start
    /// ([`DampingAnchor::Start`]), which then stay close to `x_start`.
    ///
    /// Same as [`solve`](Self::solve) when warm starts are off or `x_start` is not `n` finite
    /// values.
    pub fn solve_from(&mut self, h: &Hierarchy, x_start: &[f64]) -> Result<&Solution, HqpError> {
        self.prepare(h)?;
        if self.opts.warm_start && x_start.len() == self.n && x_start.iter().all(|v| v.is_finite()) {
            self.prev_x.copy_from_slice(x_start);
            self.has_prev = true;
        }
        self.run(h);
        Ok(&self.sol)
    }

    fn run(&mut self, h: &Hierarchy) {
        let n = self.n;
        let p = h.levels.len();
        let nb = self.nb;
        let warm = self.opts.warm_start && self.has_prev;
        self.warm_now = warm;
        let max_iter = if self.opts.max_iterations > 0 { self.opts.max_iterations } else { 10 * (n + self.nrows) + 100 };
        let tol_feas = self.opts.tol_feas;
        // row norms
        for i in 0..nb {
            self.anorm[i] = 1.0;
        }
        for k in 0..p {
            let l = &h.levels[k];
            for i in 0..l.m {
                let a = l.row(i);
                self.anorm[self.off[k] + i] = norm(a);
                self.rsup[self.off[k] + i] = kernels::support(a);
            }
        }
        // starting point
        let mut x = std::mem::take(&mut self.sol.x);
        if warm {
            x.copy_from_slice(&self.prev_x);
        } else if let Some(r) = &h.reg.x_ref {
            x.copy_from_slice(r);
        } else {
            x.iter_mut().for_each(|v| *v = 0.0);
        }
        self.cqr.reset();
        self.cqr.wtol = self.opts.tol_rank;
        for s in self.st.iter_mut() {
            *s = St::Pending;
        }
        if let Some((lo, hi)) = &h.bounds {
            for i in 0..n {
                let mut add = None;
                if x[i] <= lo[i] {
                    x[i] = lo[i];
                    add = Some(BoundSide::Lower);
                } else if x[i] >= hi[i] {
                    x[i] = hi[i];
                    add = Some(BoundSide::Upper);
                }
                if warm && add.is_none() {
                    match code_side(self.prev_side[i]) {
                        Some(BoundSide::Lower) if lo[i].is_finite() => {
                            x[i] = lo[i];
                            add = Some(BoundSide::Lower)
                        }
                        Some(BoundSide::Upper) if hi[i].is_finite() => {
                            x[i] = hi[i];
                            add = Some(BoundSide::Upper)
                        }
                        _ => {}
                    }
                }
                if lo[i] == f64::NEG_INFINITY && hi[i] == f64::INFINITY {
                    self.st[i] = St::Free;
                    continue;
                }
                if lo[i] == hi[i] {
                    add = Some(BoundSide::Equal);
                }
                self.st[i] = St::Inactive;
                if let Some(sd) = add {
                    if self.add_to_c(h, i) {
                        self.st[i] = if sd == BoundSide::Equal { St::FrozenC } else { St::Hard(sd) };
                    } else if sd == BoundSide::Equal {
                        self.target[i] = lo[i];
                        self.st[i] = St::FrozenDep;
                    }
                }
                self.ax[i] = x[i];
                if sd_is_eq(lo[i], hi[i]) {
                    self.target[i] = lo[i];
                }
            }
        }
        self.sol.x = x;
        let mut iters = 0usize;
        let mut status = Status::Optimal;
        for li in self.sol.level_iterations.iter_mut() {
            *li = 0;
        }
        let mut degenerate = 0usize;
        self.path = 0.0;
        'stages: for stage in 0..=p {
            let is_reg = stage == p;
            // Anti-cycling guard. A row of C dropped on its multiplier that blocks the very
            // next step at zero length is pinned (not dropped again in this stage): in exact
            // arithmetic the step after dropping a row with a negative multiplier moves to the
            // row's feasible side, so a zero-length block by that same row means its multiplier
            // is round-off (a tiny negative value on a nearly dependent C). Without the pin
            // the drop / re-add pair repeats until Bland's rule or the iteration cap (seen on
            // the ladder's damped posture level: 2,992 iterations in one stage).
            for &gr in &self.pinned_list {
                self.pinned[gr] = false;
            }
            self.pinned_list.clear();
            let mut just_dropped: Option<usize> = None;
            // the level's working-row decomposition is built at its first step
            self.cqr.w_clear();
            // refresh a·x of hard rows (drift control) and initialize the level's rows
            let hi_row = if is_reg { self.nrows } else { self.off[stage + 1] };
            {
                // rows of higher levels are kept up to date by `ax += α·rate`; all rows
                // are recomputed once more before the regularization stage
                let kbeg = if is_reg { 0 } else { stage };
                let kend = if is_reg { p } else { stage + 1 };
                for k in kbeg..kend {
                    let l = &h.levels[k];
                    let o = self.off[k];
                    for i in 0..l.m {
                        let s = self.rsup[o + i];
                        self.ax[o + i] = kernels::dot(&l.a[i * n..i * n + s], &self.sol.x[..s]);
                        self.axp[o + i] = self.path;
                    }
                }
            }
            for gr in 0..nb {
                self.ax[gr] = self.sol.x[gr];
            }
            if !is_reg {
                let l = &h.levels[stage];
                let xn = norm(&self.sol.x);
                for i in 0..l.m {
                    let gr = self.off[stage] + i;
                    let (lo, hi) = (l.lo[i], l.hi[i]);
                    let v = self.ax[gr];
                    let tol = tol_feas * (finite_abs(lo).max(finite_abs(hi)) + self.anorm[gr] * xn);
                    self.st[gr] = if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                        St::Free
                    } else if lo == hi {
                        St::Ls(BoundSide::Equal)
                    } else if v < lo - tol {
                        St::Ls(BoundSide::Lower)
                    } else if v > hi + tol {
                        St::Ls(BoundSide::Upper)
                    } else if warm {
                        match code_side(self.prev_side[gr]) {
                            Some(BoundSide::Lower) if lo.is_finite() => St::Ls(BoundSide::Lower),
                            Some(BoundSide::Upper) if hi.is_finite() => St::Ls(BoundSide::Upper),
                            _ => St::Inactive,
                        }
                    } else {
                        St::Inactive
                    };
                }
            }
            match (self.opts.damping_anchor, &h.reg.x_ref) {
                (DampingAnchor::Start, _) => self.x0.copy_from_slice(&self.sol.x),
                (DampingAnchor::Reference, Some(r)) => self.x0.copy_from_slice(r),
                (DampingAnchor::Reference, None) => self.x0.iter_mut().for_each(|v| *v = 0.0),
            }
            let damping = if is_reg { 0.0 } else { h.levels[stage].damping };
            let mut tight_drops = 0usize;
            let tight_cap = if is_reg { 0 } else { h.levels[stage].m + 4 };
            loop {
                if iters >= max_iter {
                    status = Status::IterationLimit;
                    break 'stages;
                }
                iters += 1;
                self.sol.level_iterations[stage] += 1;
                // ---- step
                if is_reg {
                    self.reg_step(h);
                } else {
                    self.level_step(h, stage, damping);
                }
                let dxn = norm(&self.dx);
                if !dxn.is_finite() {
                    // numerical breakdown of the step (e.g. a near-singular factor): stop
                    // before `x` is touched, so the returned `x` stays finite (it is the
                    // last iterate, feasible for the levels solved so far).
                    status = Status::IterationLimit;
                    break 'stages;
                }
                // ---- rates and ratio test
                let mut alpha = 1.0f64;
                let mut block: Option<(usize, BoundSide)> = None;
                let bland = degenerate > 2 * n + 10;
                let tdir = self.opts.tol_rank;
                if dxn > 0.0 {
                    // hard bounds (unit rows): rate = Δx_i
                    self.rate[..nb].copy_from_slice(&self.dx[..nb]);
                    for gr in 0..nb {
                        let rt = self.rate[gr];
                        let thr = tdir * dxn;
                        let cand = match self.st[gr] {
                            St::FrozenDep => {
                                if rt.abs() > thr { Some((0.0, BoundSide::Equal)) } else { None }
                            }
                            St::Inactive => {
                                let (lo, hi) = h.bounds.as_ref().unwrap();
                                Self::ratio(self.ax[gr], lo[gr], hi[gr], rt, thr)
                            }
                            _ => None,
                        };
                        if let Some((a, sd)) = cand {
                            // strict `<` in increasing row order: ties go to the smallest index
                            if a < alpha {
                                alpha = a;
                                block = Some((gr, sd));
                            }
                        }
                    }
                    let kend = if is_reg { p } else { stage + 1 };
                    let path = self.path;
                    for k in 0..kend {
                        let l = &h.levels[k];
                        let o = self.off[k];
                        for i in 0..l.m {
                            // rows in C have zero rate (Δx ∈ null(C)) and free rows
                            // are never tested: both are skipped. Their `ax` goes
                            // stale by rounding only; it is recomputed when a row
                            // leaves C and for all rows before the regularization
                            // stage.
                            let gr = o + i;
                            let st = self.st[gr];
                            match st {
                                St::Free | St::Pending | St::FrozenC | St::Hard(_) => {
                                    self.rate[gr] = 0.0;
                                    continue;
                                }
                                St::Inactive => {
                                    // lazy ratio test: |a·(x + t Δx) − ax| ≤ ‖a‖ (drift +
                                    // ‖Δx‖) for t ≤ 1; an inactive row that far inside both
                                    // bounds cannot block this step: no rate, its `ax` goes
                                    // stale (bounded by `axp`)
                                    let reach = self.anorm[gr] * (path - self.axp[gr] + dxn) * (1.0 + 1e-8);
                                    let v = self.ax[gr];
                                    if v - l.lo[i] > reach && l.hi[i] - v > reach {
                                        self.rate[gr] = 0.0;
                                        continue;
                                    }
                                    if self.axp[gr] < path {
                                        let s = self.rsup[gr];
                                        self.ax[gr] = kernels::dot(&l.a[i * n..i * n + s], &self.sol.x[..s]);
                                    }
                                }
                                _ => {}
                            }
                            self.axp[gr] = f64::INFINITY;
                            let s = self.rsup[gr].min(self.dxs);
                            let rt = kernels::dot(&l.a[i * n..i * n + s], &self.dx[..s]);
                            self.rate[gr] = rt;
                            let thr = tdir * self.anorm[gr] * dxn;
                            let cand = match st {
                                St::FrozenDep => {
                                    if rt.abs() > thr { Some((0.0, BoundSide::Equal)) } else { None }
                                }
                                St::Inactive => Self::ratio(self.ax[gr], l.lo[i], l.hi[i], rt, thr),
                                _ => None,
                            };
                            if let Some((a, sd)) = cand {
                                // strict `<` in increasing row order: ties go to the smallest index
                                if a < alpha {
                                    alpha = a;
                                    block = Some((gr, sd));
                                }
                            }
                        }
                    }
                    kernels::axpy(alpha, &self.rate[..hi_row], &mut self.ax[..hi_row]);
                    kernels::axpy(alpha, &self.dx, &mut self.sol.x);
                    self.path += alpha * dxn;
                    let path = self.path;
                    for t in self.axp[nb..hi_row].iter_mut() {
                        if *t == f64::INFINITY {
                            *t = path;
                        }
                    }
                }
                if !self.sol.x.iter().all(|v| v.is_finite()) {
                    // numerical breakdown (cannot happen with validated finite data unless
                    // overflow); stop cleanly.
                    status = Status::IterationLimit;
                    break 'stages;
                }
                let dropped = just_dropped.take();
                if let Some((gr, sd)) = block {
                    if alpha == 0.0 {
                        degenerate += 1;
                        if dropped == Some(gr) && !self.pinned[gr] {
                            self.pinned[gr] = true;
                            self.pinned_list.push(gr);
                        }
                    } else {
                        degenerate = 0;
                    }
                    let own = !is_reg && gr >= self.off[stage] && gr < self.off[stage + 1];
                    if own {
                        self.st[gr] = St::Ls(sd);
                        if self.cqr.wvalid {
                            // update of the level's decomposition: one reflection of Z_F
                            self.cqr.w_add(h.levels[stage].row(gr - self.off[stage]), self.anorm[gr], gr);
                        }
                    } else if self.add_to_c(h, gr) {
                        self.st[gr] = if self.st[gr] == St::FrozenDep { St::FrozenC } else { St::Hard(sd) };
                    }
                    continue;
                }
                // ---- full step: side check of the working rows
                let mut changed = false;
                if !is_reg {
                    let l = &h.levels[stage];
                    let xn = norm(&self.sol.x);
                    // Largest working residual |a x − b|. A working row on the feasible side
                    // by r > 0 pulls x back by r·a: dropping it strictly decreases the level
                    // objective. The side tolerance `t` (relative `tol_feas`) guards against
                    // round-off; but when the whole residual of the level is itself of the
                    // order of `t` (a feasible level whose dependent working rows are
                    // slightly inconsistent), a wrong-side row within `t` is not round-off:
                    // keeping it leaves a spurious slack that the freeze then makes permanent.
                    // So the side tolerance is also capped by a fraction of the largest
                    // residual (floored far above round-off), a bounded number of times
                    // per level.
                    let mut rmax = 0.0f64;
                    if tight_drops < tight_cap {
                        for i in 0..l.m {
                            let gr = self.off[stage] + i;
                            if let St::Ls(sd) = self.st[gr] {
                                let b = if sd == BoundSide::Upper { l.hi[i] } else { l.lo[i] };
                                rmax = rmax.max((self.ax[gr] - b).abs());
                            }
                        }
                    }
                    let mut tight_used = false;
                    for i in 0..l.m {
                        let gr = self.off[stage] + i;
                        if let St::Ls(sd) = self.st[gr] {
                            let (lo, hi) = (l.lo[i], l.hi[i]);
                            let v = self.ax[gr];
                            let t0 = tol_feas * (finite_abs(lo).max(finite_abs(hi)) + self.anorm[gr] * xn);
                            let t = if tight_drops < tight_cap {
                                let floor = (TIGHT_FLOOR_REL * t0).max(TIGHT_FLOOR_EPS * f64::EPSILON * (finite_abs(lo).max(finite_abs(hi)) + self.anorm[gr] * xn));
                                t0.min(floor.max(TIGHT_FRAC * rmax))
                            } else {
                                t0
                            };
                            let drop_lo = sd == BoundSide::Lower && v > lo + t;
                            let drop_hi = sd == BoundSide::Upper && v < hi - t;
                            if (drop_lo && v <= lo + t0) || (drop_hi && v >= hi - t0) {
                                tight_used = true;
                            }
                            match sd {
                                BoundSide::Lower if v > lo + t => {
                                    self.st[gr] = if v > hi + t0 { St::Ls(BoundSide::Upper) } else { St::Inactive };
                                    changed = true;
                                }
                                BoundSide::Upper if v < hi - t => {
                                    self.st[gr] = if v < lo - t0 { St::Ls(BoundSide::Lower) } else { St::Inactive };
                                    changed = true;
                                }
                                _ => {}
                            }
                            // a dropped row leaves the level's decomposition (Givens
                            // update); a side switch keeps the row (only its target moves)
                            if self.st[gr] == St::Inactive && self.cqr.wvalid {
                                if let Some(c) = self.cqr.w_col(gr) {
                                    self.cqr.w_remove(c);
                                }
                            }
                        }
                    }
                    if tight_used {
                        tight_drops += 1;
                    }
                }
                if changed {
                    degenerate = 0;
                    continue;
                }
                // ---- multipliers of the hard inequalities
                if self.cqr.rows.iter().any(|&gr| matches!(self.st[gr], St::Hard(_))) {
                    let gscale = if !is_reg && damping == 0.0 && self.cqr.wvalid && !self.cqr.wplain {
                        self.working_multipliers(h, stage)
                    } else {
                        let s = self.gradient(h, stage, damping);
                        self.cqr.multipliers(&self.g, &mut self.mu);
                        s
                    };
                    let thr = self.opts.tol_mult * gscale;
                    let mut worst: Option<usize> = None;
                    let mut worst_v = -thr;
                    for pos in 0..self.cqr.rc {
                        let gr = self.cqr.rows[pos];
                        let sgn = match self.st[gr] {
                            St::Hard(_) if self.pinned[gr] => continue,
                            St::Hard(BoundSide::Lower) => 1.0,
                            St::Hard(BoundSide::Upper) => -1.0,
                            _ => continue,
                        };
                        let v = sgn * self.mu[pos] * self.anorm[gr];
                        if bland {
                            if v < -thr {
                                worst = Some(pos);
                                break;
                            }
                        } else if v < worst_v {
                            worst_v = v;
                            worst = Some(pos);
                        }
                    }
                    if let Some(pos) = worst {
                        let gr = self.cqr.rows[pos];
                        self.cqr.remove(pos);
                        self.st[gr] = St::Inactive;
                        just_dropped = Some(gr);
                        if gr >= nb {
                            let k = self.level_of(gr).unwrap();
                            let s = self.rsup[gr];
                            self.ax[gr] = kernels::dot(&h.levels[k].row(gr - self.off[k])[..s], &self.sol.x[..s]);
                        }
                        continue;
                    }
                }
                break;
            }
            if !is_reg {
                self.freeze(h, stage);
            }
        }
        // final multipliers (regularization stage gradient)
        self.finish(h, iters, status);
    }

    /// Step length at which an inactive row with `a·x = v` and rate `rt` reaches a
    /// bound (rates within `thr` of zero never block).
    #[inline]
    fn ratio(v: f64, lo: f64, hi: f64, rt: f64, thr: f64) -> Option<(f64, BoundSide)> {
        if rt < -thr && lo.is_finite() {
            Some(((v - lo).max(0.0) / (-rt), BoundSide::Lower))
        } else if rt > thr && hi.is_finite() {
            Some(((hi - v).max(0.0) / rt, BoundSide::Upper))
        } else {
            None
        }
    }

    /// Multipliers of `C` for an undamped level stage into `self.mu`, from the working
    /// rows' `P = Qᵀ A_Wᵀ` (the gradient is `Σ (a_i x − b_i) a_i` over `W`); returns the
    /// gradient scale of [`gradient`](Self::gradient).
    fn working_multipliers(&mut self, h: &Hierarchy, stage: usize) -> f64 {
        let l = &h.levels[stage];
        let xn = norm(&self.sol.x);
        let mut scale = 0.0;
        for c in 0..self.cqr.wm {
            let gr = self.cqr.wid[c];
            let i = gr - self.off[stage];
            let b = match self.st[gr] {
                St::Ls(BoundSide::Upper) => l.hi[i],
                _ => l.lo[i],
            };
            self.resid[c] = self.ax[gr] - b;
            scale += self.anorm[gr] * (b.abs() + self.anorm[gr] * xn);
        }
        self.cqr.multipliers_from_working(&self.resid, &mut self.mu);
        scale
    }

    /// Gradient of the stage objective at x into `self.g`; returns its scale.
    fn gradient(&mut self, h: &Hierarchy, stage: usize, damping: f64) -> f64 {
        let n = self.n;
        let p = h.levels.len();
        self.g.iter_mut().for_each(|v| *v = 0.0);
        let mut scale = 0.0;
        if stage == p {
            let xn = norm(&self.sol.x);
            let rn = h.reg.x_ref.as_ref().map(|r| norm(r)).unwrap_or(0.0);
            let mut wmax: f64 = 1.0;
            for j in 0..n {
                let w = h.reg.weights.as_ref().map(|w| w[j]).unwrap_or(1.0);
                wmax = wmax.max(w);
                let r = h.reg.x_ref.as_ref().map(|r| r[j]).unwrap_or(0.0);
                self.g[j] = w * (self.sol.x[j] - r);
            }
            scale = wmax * (xn + rn);
        } else {
            let l = &h.levels[stage];
            let xn = norm(&self.sol.x);
            for i in 0..l.m {
                let gr = self.off[stage] + i;
                if let St::Ls(sd) = self.st[gr] {
                    let b = match sd {
                        BoundSide::Upper => l.hi[i],
                        _ => l.lo[i],
                    };
                    let r = self.ax[gr] - b;
                    kernels::axpy(r, l.row(i), &mut self.g);
                    scale += self.anorm[gr] * (b.abs() + self.anorm[gr] * xn);
                }
            }
            if damping > 0.0 {
                let d2 = damping * damping;
                for j in 0..n {
                    self.g[j] += d2 * (self.sol.x[j] - self.x0[j]);
                }
                scale += d2 * (xn + norm(&self.x0));
            }
        }
        scale
    }

    /// Step of a level stage into `self.dx`: the minimum-norm (or damped) least-squares
    /// step `Δx = Z z` of `min ‖A_W (x + Z z) − b_W‖²`. The level's decomposition
    /// (`Zᵀ A_Wᵀ = [R_W; 0]` in the rotated basis `Z = [Z_W | Z_F]`, see
    /// [`crate::hcod`]) is kept up to date by the updates of `W` and `C`; it is
    /// rebuilt here only at the level's first step or after an update flagged a rank
    /// change it does not handle. Then `Δx = Z_W y` with `R_Wᵀ y = s` (triangular) when
    /// all working rows are pivots, else the least-squares / damped solve on `R_Wᵀ`.
    #[inline(never)]
    fn level_step(&mut self, h: &Hierarchy, stage: usize, damping: f64) {
        let n = self.n;
        let nz = self.cqr.nz();
        let l = &h.levels[stage];
        if !self.cqr.wvalid {
            // (re)build from the working rows, read in place from the level's row-major A
            self.wlist.clear();
            for i in 0..l.m {
                let gr = self.off[stage] + i;
                if let St::Ls(_) = self.st[gr] {
                    self.cqr.wid[self.wlist.len()] = gr;
                    self.cqr.wnorm[self.wlist.len()] = self.anorm[gr];
                    self.wlist.push(i);
                }
            }
            self.cqr.w_rebuild(&l.a, &self.wlist, &mut self.cod);
        }
        let m = self.cqr.wm;
        let r = self.cqr.wr;
        for c in 0..m {
            let gr = self.cqr.wid[c];
            let i = gr - self.off[stage];
            let b = match self.st[gr] {
                St::Ls(BoundSide::Upper) => l.hi[i],
                _ => l.lo[i],
            };
            self.resid[c] = b - self.ax[gr];
        }
        self.dx.iter_mut().for_each(|v| *v = 0.0);
        self.dxs = 0;
        if nz == 0 || (m == 0 && damping == 0.0) {
            return;
        }
        if damping > 0.0 {
            // damping target e = Zᵀ (x0 − x) in the rotated basis
            for j in 0..n {
                self.g[j] = self.x0[j] - self.sol.x[j];
            }
            kernels::gemv_t(self.cqr.z(), n, nz, &self.g, &mut self.e[..nz]);
        }
        let rc = self.cqr.rc;
        self.cod.solve_working(&self.cqr.wp[rc..], n, m, r, &self.resid[..m], damping, &self.e[..r], &mut self.y[..r]);
        self.u[..r].copy_from_slice(&self.y[..r]);
        if damping > 0.0 {
            self.u[r..nz].copy_from_slice(&self.e[r..nz]);
            self.z_times_u(nz, n);
        } else {
            // Z_W lies in the active block of Q: Δx is zero from qs on
            self.z_times_u(r, self.cqr.qs);
        }
    }

    /// `Δx = Z[:, :k] u` on the rows `[0, rows)` (the others zero), `dxs = rows`.
    fn z_times_u(&mut self, k: usize, rows: usize) {
        let n = self.n;
        kernels::gemv_n(self.cqr.z(), n, &self.u[..k], &mut self.dx[..rows]);
        self.dxs = rows;
    }

    /// Step of the regularization stage: `min ‖S(x + Z z − x_ref)‖²`.
    #[inline(never)]
    fn reg_step(&mut self, h: &Hierarchy) {
        let n = self.n;
        let nz = self.cqr.nz();
        self.dx.iter_mut().for_each(|v| *v = 0.0);
        self.dxs = 0;
        if nz == 0 {
            return;
        }
        // e = x_ref − x (weighted)
        for j in 0..n {
            let r = h.reg.x_ref.as_ref().map(|r| r[j]).unwrap_or(0.0);
            let w = h.reg.weights.as_ref().map(|w| w[j]).unwrap_or(1.0);
            self.g[j] = w * (r - self.sol.x[j]);
        }
        kernels::gemv_t(self.cqr.z(), n, nz, &self.g, &mut self.u[..nz]);
        if let Some(w) = &h.reg.weights {
            // H = Zᵀ W Z
            let hb = &mut self.hbuf[..nz * nz];
            for a in 0..nz {
                let za = self.cqr.qcol(self.cqr.rc + a);
                for b in a..nz {
                    let zb = self.cqr.qcol(self.cqr.rc + b);
                    let mut s = 0.0;
                    for i in 0..n {
                        s += za[i] * w[i] * zb[i];
                    }
                    hb[a * nz + b] = s;
                    hb[b * nz + a] = s;
                }
            }
            if !cholesky_solve(hb, nz, &mut self.u[..nz]) {
                self.u[..nz].iter_mut().for_each(|v| *v = 0.0);
            }
        }
        self.z_times_u(nz, n);
    }

    /// Freezes level `stage` at its optimum (slacks become fixed).
    #[inline(never)]
    fn freeze(&mut self, h: &Hierarchy, stage: usize) {
        let l = &h.levels[stage];
        let tol_feas = self.opts.tol_feas;
        let xn = norm(&self.sol.x);
        // Fast path: the level's decomposition has full rank (every working row is a
        // pivot): its rows enter C at once; `Z_W` is already their part of the basis,
        // so `Q` is unchanged (no `Qᵀ a` per row, no reflection).
        // With dependent rows (rank < m) rows are added one by one, frozen ones first.
        let nls = (0..l.m).filter(|&i| matches!(self.st[self.off[stage] + i], St::Ls(_))).count();
        debug_assert!(!self.cqr.wvalid || self.cqr.wm == nls);
        if self.cqr.wvalid && self.cqr.wm == nls && nls > 0 {
            let m = nls;
            let r = self.cqr.wr;
            for c in 0..m {
                let gr = self.cqr.wid[c];
                let i = gr - self.off[stage];
                let sd = match self.st[gr] {
                    St::Ls(sd) => sd,
                    _ => unreachable!(),
                };
                let (lo, hi) = (l.lo[i], l.hi[i]);
                let w = row_slack(self.ax[gr], lo, hi);
                let t = tol_feas * (finite_abs(lo).max(finite_abs(hi)) + self.anorm[gr] * xn);
                self.wfrozen[c] = sd == BoundSide::Equal || w.abs() > t;
            }
            // Rank-deficient level (dependent working rows, `Z_F` component ≤ tol·‖a‖):
            // the pivots span the level's rows within the rank tolerance, so they enter
            // `C` at once as well and the dependent rows are kept by the ratio test, as
            // the one-by-one path below would do — unless that path could choose
            // differently: a frozen dependent row while an inequality pivot exists (the
            // one-by-one path adds the frozen rows first, and frozen rows never leave
            // `C`). A frozen dependent row that the warm-start swap could put into `C`
            // is tried after the pivots (below).
            let frozen_dep = (r..m).any(|c| self.wfrozen[c]);
            let fast = r == m || !frozen_dep || !(0..r).any(|c| !self.wfrozen[c]);
            if fast {
                let swap = frozen_dep && self.warm_now && self.cqr.rows.iter().any(|&g| matches!(self.st[g], St::Hard(_)) && self.prev_side[g] == NO_SIDE);
                self.wlist.clear();
                for c in 0..m {
                    let gr = self.cqr.wid[c];
                    let sd = match self.st[gr] {
                        St::Ls(sd) => sd,
                        _ => unreachable!(),
                    };
                    self.side_frozen[gr] = side_code(sd);
                    if self.wfrozen[c] {
                        self.target[gr] = self.ax[gr];
                        self.st[gr] = if c < r { St::FrozenC } else { St::FrozenDep };
                        if c >= r && swap {
                            self.wlist.push(gr);
                        }
                    } else {
                        self.st[gr] = if c < r { St::Hard(sd) } else { St::Inactive };
                    }
                }
                self.cqr.absorb_working();
                // frozen dependent rows, in row order, as the one-by-one path: a row
                // dependent on C whose dependence involves an inequality of C that was
                // not active before takes its place (`swap_into_c`)
                if swap {
                    self.wlist.sort_unstable();
                    for j in 0..self.wlist.len() {
                        let gr = self.wlist[j];
                        if self.add_to_c(h, gr) || self.swap_into_c(h, stage, gr - self.off[stage]) {
                            self.st[gr] = St::FrozenC;
                        }
                    }
                }
                return;
            }
        }
        // rank-deficient level: its rows enter C one by one; `P = Qᵀ A_Wᵀ` is kept
        // current by each entry (plain mode), so no row needs a new `Qᵀ a`
        let reuse = self.cqr.wvalid && self.cqr.wm == nls;
        if reuse {
            self.cqr.w_plain();
        } else {
            self.cqr.w_clear();
        }
        // frozen equalities first, then active inequalities
        for pass in 0..2 {
            for i in 0..l.m {
                let gr = self.off[stage] + i;
                let sd = match self.st[gr] {
                    St::Ls(sd) => sd,
                    _ => continue,
                };
                let (lo, hi) = (l.lo[i], l.hi[i]);
                let v = self.ax[gr];
                let w = row_slack(v, lo, hi);
                let t = tol_feas * (finite_abs(lo).max(finite_abs(hi)) + self.anorm[gr] * xn);
                let frozen = sd == BoundSide::Equal || w.abs() > t;
                if pass == 0 && frozen {
                    self.side_frozen[gr] = side_code(sd);
                    self.target[gr] = v;
                    let added = self.add_working_to_c(h, gr, reuse);
                    self.st[gr] = if added || self.swap_into_c(h, stage, i) { St::FrozenC } else { St::FrozenDep };
                } else if pass == 1 && !frozen {
                    self.side_frozen[gr] = side_code(sd);
                    self.st[gr] = if self.add_working_to_c(h, gr, reuse) { St::Hard(sd) } else { St::Inactive };
                }
            }
        }
        self.cqr.w_clear();
    }

    /// A working row of the level being frozen enters `C`: from its column of `P`
    /// when `reuse` (plain mode), else with a fresh `Qᵀ a`.
    fn add_working_to_c(&mut self, h: &Hierarchy, gr: usize, reuse: bool) -> bool {
        if reuse {
            if let Some(c) = self.cqr.w_col(gr) {
                return self.cqr.try_add_working(c, 0.5 * self.opts.tol_rank);
            }
        }
        self.add_to_c(h, gr)
    }

    /// Frozen row `i` of level `stage` is linearly dependent on `C` (warm starts only).
    /// If its dependence involves a hard *inequality* of `C` (a zero-slack row or bound
    /// at its bound) that was **not** active in the previous solution, that inequality
    /// is replaced by the frozen row. `span(C)` — hence `Z` and every later step — is
    /// unchanged; the inequality stays at its bound as a consequence of `C` (zero rate,
    /// still watched by the ratio test), and the frozen equality, which never leaves
    /// `C`, carries the direction instead. Without the swap the regularization stage
    /// releases the inequality (wrong-sign multiplier), the frozen row blocks at once
    /// (`α = 0`) and enters `C`: two degenerate iterations per such row, re-created by
    /// every warm start because a lower level re-activates the inequality (it sits
    /// exactly at its bound). Cold solves are unchanged. Returns whether the row
    /// entered `C`. Called right after `try_add` failed (`cqr.work` holds `Qᵀa` when `rc < n`).
    fn swap_into_c(&mut self, h: &Hierarchy, stage: usize, i: usize) -> bool {
        if !self.warm_now || self.cqr.rc == 0 {
            return false;
        }
        let gr = self.off[stage] + i;
        let an = self.anorm[gr];
        let cand = |st: St, prev: u8| matches!(st, St::Hard(_)) && prev == NO_SIDE;
        if !(an > 0.0) || !self.cqr.rows.iter().any(|&r| cand(self.st[r], self.prev_side[r])) {
            return false;
        }
        // coefficients of a in the rows of C: μ = R⁻¹ (Q₁ᵀ a)
        if self.cqr.rc < self.n {
            self.cqr.coefficients_of_last(&mut self.mu);
        } else {
            // `try_add` returns before computing `Qᵀa` when C is already full
            self.cqr.multipliers(h.levels[stage].row(i), &mut self.mu);
        }
        let mut best: Option<usize> = None;
        let mut best_v = 1e-3 * an;
        for pos in 0..self.cqr.rc {
            let r = self.cqr.rows[pos];
            if cand(self.st[r], self.prev_side[r]) {
                let v = self.mu[pos].abs() * self.anorm[r];
                if v > best_v {
                    best_v = v;
                    best = Some(pos);
                }
            }
        }
        let Some(pos) = best else { return false };
        let r = self.cqr.rows[pos];
        let sd = match self.st[r] {
            St::Hard(sd) => sd,
            _ => unreachable!(),
        };
        self.cqr.remove(pos);
        if self.add_to_c(h, gr) {
            self.st[r] = St::Inactive;
            self.ax[r] = if r < self.nb {
                self.sol.x[r]
            } else {
                let k = self.level_of(r).unwrap();
                let s = self.rsup[r];
                kernels::dot(&h.levels[k].row(r - self.off[k])[..s], &self.sol.x[..s])
            };
            true
        } else {
            // numerically not separable after all: restore the inequality
            self.st[r] = if self.add_to_c(h, r) { St::Hard(sd) } else { St::Inactive };
            false
        }
    }

    #[inline(never)]
    fn finish(&mut self, h: &Hierarchy, iters: usize, status: Status) {
        let p = h.levels.len();
        let nb = self.nb;
        // multipliers of the final stage
        self.gradient(h, p, 0.0);
        self.cqr.multipliers(&self.g, &mut self.mu);
        for mk in self.sol.multipliers.iter_mut() {
            mk.iter_mut().for_each(|v| *v = 0.0);
        }
        self.sol.bound_multipliers.iter_mut().for_each(|v| *v = 0.0);
        for pos in 0..self.cqr.rc {
            let gr = self.cqr.rows[pos];
            if gr < nb {
                self.sol.bound_multipliers[gr] = self.mu[pos];
            } else {
                let k = self.level_of(gr).unwrap();
                self.sol.multipliers[k][gr - self.off[k]] = self.mu[pos];
            }
        }
        // slacks, active sets, warm-start memory
        let x = &self.sol.x;
        for k in 0..p {
            let l = &h.levels[k];
            let mut s2 = 0.0;
            self.sol.active[k].clear();
            for i in 0..l.m {
                let gr = self.off[k] + i;
                let s = self.rsup[gr];
                let v = dot(&l.a[i * self.n..i * self.n + s], &x[..s]);
                let w = row_slack(v, l.lo[i], l.hi[i]);
                self.sol.slacks[k][i] = w;
                s2 += w * w;
                let side = match self.st[gr] {
                    St::FrozenC | St::FrozenDep => code_side(self.side_frozen[gr]),
                    St::Hard(sd) | St::Ls(sd) => Some(sd),
                    _ => None,
                };
                self.prev_side[gr] = side.map(side_code).unwrap_or(NO_SIDE);
                if let Some(sd) = side {
                    let sd = if l.lo[i] == l.hi[i] { BoundSide::Equal } else { sd };
                    self.sol.active[k].push(ActiveRow { row: i, bound: sd });
                }
            }
            self.sol.slack_norms[k] = s2.sqrt();
        }
        self.sol.active_bounds.clear();
        for i in 0..nb {
            let side = match self.st[i] {
                St::Hard(sd) => Some(sd),
                St::FrozenC | St::FrozenDep => Some(BoundSide::Equal),
                _ => None,
            };
            self.prev_side[i] = side.map(side_code).unwrap_or(NO_SIDE);
            if let Some(sd) = side {
                self.sol.active_bounds.push(ActiveRow { row: i, bound: sd });
            }
        }
        self.prev_x.copy_from_slice(&self.sol.x);
        self.has_prev = true;
        self.sol.iterations = iters;
        self.sol.status = status;
    }
}

#[inline]
fn finite_abs(v: f64) -> f64 {
    if v.is_finite() { v.abs() } else { 0.0 }
}

#[inline]
fn sd_is_eq(lo: f64, hi: f64) -> bool {
    lo == hi
}
