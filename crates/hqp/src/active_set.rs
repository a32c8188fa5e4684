//! Dedicated solver: lexicographic primal active set over one shared, updated
//! orthogonal decomposition ([`crate::hcod`]).
//!
//! Level `k` of the hierarchy (3.35), in the lexicographic order (3.36), is solved as the
//! convex problem `min Σ_{i∈k} dist(a_i x, [lo_i, hi_i])²` (= `min ‖w_k‖²`) with every higher
//! level held at its optimal slack: rows of higher levels with nonzero slack and equality
//! rows are *frozen* equalities (`a_i x = a_i x*`, i.e. `lo ≤ a_i x + w_i* ≤ hi` with the
//! relaxed bound attained), rows with zero slack stay hard inequalities. The level's
//! working set `W_k` (rows with a side) enters the least-squares objective; inactive
//! rows are kept inside their bounds by the ratio test. Steps are taken in
//! `Z = null(C)`; a blocking row of a higher level is added to `C` (Householder update),
//! a wrong-sign multiplier removes it (Givens downdate), a working row on the wrong
//! side at the sub-problem optimum is switched/dropped (this strictly decreases the
//! level objective). After the last level, the remaining freedom is resolved by
//! `min ‖x − x_ref‖²_W` subject to the same hard constraints.
//!
//! The phases, one private module each: `stage` (starting point, beginning of a stage),
//! `direction` (the step), `ratio_test` (how far it may go, and the step itself),
//! `side_check` (working rows on the wrong side), `multipliers` (release of a wrong-signed
//! multiplier), `freeze` (a level's optimum becomes constraints of the next stages),
//! `finish` (multipliers, slacks and active sets of the solution); `state` holds the
//! workspace, grouped by role (per-row state, warm start, factorization, step, scratch).
use crate::hcod::fit;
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

    #[cfg(feature = "oracle")]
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


mod direction;
mod finish;
mod freeze;
mod multipliers;
mod ratio_test;
mod side_check;
mod stage;
mod state;

use crate::error::HqpError;
use crate::hcod::{ConstraintQr, LevelCod};
use crate::kernels::norm;
use state::{AntiCycling, Factorization, Layout, RowStatus, Rows, Scratch, Stage, Step, WarmStart};

/// The dedicated HQP solver with its preallocated workspace and warm-start memory.
#[derive(Debug, Clone)]
pub struct ActiveSetSolver {
    opts: Options,
    layout: Layout,
    rows: Rows,
    warm: WarmStart,
    factors: Factorization,
    step: Step,
    cycling: AntiCycling,
    scratch: Scratch,
    sol: Solution,
}

/// What an iteration leaves the stage to do.
enum Next {
    /// Iterate again.
    Iterate,
    /// The stage reached its optimum.
    StageOptimal,
    /// Numerical breakdown: stop the solve with the last (finite) iterate.
    Breakdown,
}

impl ActiveSetSolver {
    /// Allocates the workspace for the shape of `h` (n, rows per level, bounds).
    pub fn new(h: &Hierarchy, opts: Options) -> Self {
        let mut s = ActiveSetSolver {
            opts,
            layout: Layout::default(),
            rows: Rows::default(),
            warm: WarmStart::default(),
            factors: Factorization { constraints: ConstraintQr::new(0, 0), level: LevelCod::new(0, 0) },
            step: Step::default(),
            cycling: AntiCycling::default(),
            scratch: Scratch::default(),
            sol: Solution::default(),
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

    /// Refits every buffer to the shape of `h` (in place, `fit`); the warm start is lost.
    fn reshape(&mut self, h: &Hierarchy) {
        let n = h.n;
        self.layout.refit(h);
        let total = self.layout.total_rows;
        self.rows.refit(total);
        self.warm.refit(n, total);
        self.cycling.refit(total);
        let mmax = h.levels.iter().map(|l| l.m).max().unwrap_or(0);
        self.factors.constraints.refit(n, mmax);
        self.factors.constraints.tol_rank = self.opts.tol_rank;
        self.factors.level.refit(n, mmax);
        crate::hcod::fit(&mut self.step.dx, n, 0.0);
        self.scratch.refit(h, mmax);
        self.sol.reshape(h);
    }

    /// Forgets the previous active set and `x` (next solve is a cold start).
    pub fn reset_warm_start(&mut self) {
        self.warm.available = false;
        self.warm.side.iter_mut().for_each(|v| *v = None);
    }

    /// Sets the warm-start guess explicitly (e.g. from another solver's solution).
    /// Rows out of range are ignored.
    pub fn set_warm_start(&mut self, active: &ActiveSet, x: Option<&[f64]>) {
        let (layout, warm) = (&self.layout, &mut self.warm);
        warm.side.iter_mut().for_each(|v| *v = None);
        for (k, rows) in active.levels.iter().enumerate() {
            if k >= layout.rows_per_level.len() {
                break;
            }
            for r in rows {
                if r.row < layout.rows_per_level[k] {
                    warm.side[layout.level_start[k] + r.row] = Some(r.bound);
                }
            }
        }
        if layout.has_bounds {
            for r in &active.bounds {
                if r.row < layout.n {
                    warm.side[r.row] = Some(r.bound);
                }
            }
        }
        match x {
            Some(x) if x.len() == layout.n && x.iter().all(|v| v.is_finite()) => warm.x.copy_from_slice(x),
            _ => {
                if self.sol.x.len() == layout.n {
                    warm.x.copy_from_slice(&self.sol.x);
                }
            }
        }
        warm.available = true;
    }

    /// The last solution (also returned by [`solve`](Self::solve)).
    pub fn solution(&self) -> &Solution {
        &self.sol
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
        let l = &self.layout;
        let weights_refit = h.reg.weights.is_some() && self.scratch.reduced_hessian.len() != h.n * h.n;
        if !h.same_shape(l.n, &l.rows_per_level, l.has_bounds) || weights_refit {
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
        if self.opts.warm_start && x_start.len() == self.layout.n && x_start.iter().all(|v| v.is_finite()) {
            self.warm.x.copy_from_slice(x_start);
            self.warm.available = true;
        }
        self.run(h);
        Ok(&self.sol)
    }

    /// The lexicographic active-set method: from the starting point, each stage (the levels in
    /// order, then the regularization) iterates to its optimum and is frozen.
    fn run(&mut self, h: &Hierarchy) {
        let warm = self.opts.warm_start && self.warm.available;
        self.warm.in_use = warm;
        let max_iter = match self.opts.max_iterations {
            0 => 10 * (self.layout.n + self.layout.total_rows) + 100,
            m => m,
        };
        self.rows.measure(h, &self.layout);
        self.start_point(h);
        let mut iters = 0usize;
        let mut status = Status::Optimal;
        self.sol.level_iterations.iter_mut().for_each(|li| *li = 0);
        self.cycling.degenerate = 0;
        self.rows.path = 0.0;
        'stages: for index in 0..=h.levels.len() {
            let mut stage = Stage::new(h, &self.layout, index);
            self.begin_stage(h, &stage);
            loop {
                if iters >= max_iter {
                    status = Status::IterationLimit;
                    break 'stages;
                }
                iters += 1;
                self.sol.level_iterations[index] += 1;
                match self.iterate(h, &mut stage) {
                    Next::Iterate => {}
                    Next::StageOptimal => break,
                    Next::Breakdown => {
                        status = Status::IterationLimit;
                        break 'stages;
                    }
                }
            }
            if !stage.is_reg {
                self.freeze(h, index);
            }
        }
        self.finish(h, iters, status);
    }

    /// One iteration of a stage: compute the step, make it as far as the ratio test allows;
    /// a blocking row is activated, else (full step) the working rows on the wrong side are
    /// released, else the most wrong-signed multiplier of `C`; with none of these the stage is
    /// optimal.
    fn iterate(&mut self, h: &Hierarchy, stage: &mut Stage) -> Next {
        self.step_direction(h, stage);
        let dxn = norm(&self.step.dx);
        if !dxn.is_finite() {
            // numerical breakdown of the step (e.g. a near-singular factor): stop before `x`
            // is touched, so the returned `x` stays finite (it is the last iterate, feasible
            // for the levels solved so far).
            return Next::Breakdown;
        }
        let block = ratio_test::step(h, &self.layout, &mut self.rows, &self.step, &mut self.sol.x, stage, dxn, self.opts.tol_rank);
        if !self.sol.x.iter().all(|v| v.is_finite()) {
            // numerical breakdown (cannot happen with validated finite data unless overflow)
            return Next::Breakdown;
        }
        let dropped = self.cycling.just_dropped.take();
        if let Some(row) = block.row {
            self.activate(h, stage, row, block.alpha == 0.0, dropped);
            return Next::Iterate;
        }
        let (rows, qr) = (&mut self.rows, &mut self.factors.constraints);
        if side_check::release_wrong_side(h, &self.layout, rows, qr, &self.sol.x, stage, self.opts.tol_feas) {
            self.cycling.degenerate = 0;
            return Next::Iterate;
        }
        if self.release_wrong_signed(h, stage) {
            return Next::Iterate;
        }
        if !stage.is_reg && self.updated_step_not_stationary(h, stage) {
            // the updated decomposition gave a step that stops short of the level's optimum:
            // rebuild it (the next step) and go on
            self.factors.constraints.w_current = false;
            return Next::Iterate;
        }
        Next::StageOptimal
    }

    /// The blocking row `gr` becomes active at side `side`: a row of the stage's level joins
    /// its working set (one reflection of `Z_F` when the level's decomposition is current), a
    /// row of a higher level or a bound joins `C` (Householder update).
    fn activate(&mut self, h: &Hierarchy, stage: &Stage, (gr, side): (usize, BoundSide), zero_step: bool, dropped: Option<usize>) {
        self.cycling.blocked(gr, zero_step, dropped);
        let rows = &mut self.rows;
        if stage.owns(&self.layout, gr) {
            rows.status[gr] = RowStatus::Working(side);
            let qr = &mut self.factors.constraints;
            if qr.w_current {
                qr.w_add(h.levels[stage.index].row(gr - self.layout.level_start[stage.index]), rows.norm[gr], gr);
            }
        } else if self.factors.add_row(h, &self.layout, rows.norm[gr], gr) {
            rows.status[gr] = if rows.status[gr] == RowStatus::FrozenDependent { RowStatus::FrozenInC } else { RowStatus::Hard(side) };
        }
    }
}
