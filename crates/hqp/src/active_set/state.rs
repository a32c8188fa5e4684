//! The solver's workspace, grouped by role: where the rows sit ([`Layout`]), the state of every
//! row ([`Rows`]), the warm-start memory ([`WarmStart`]), the two decompositions
//! ([`Factorization`]), the step direction ([`Step`]), the anti-cycling memory
//! ([`AntiCycling`]), the per-stage constants ([`Stage`]) and the buffers of the linear algebra
//! ([`Scratch`]). Every buffer is refitted in place when the shape changes (`fit`): a controller
//! changes shape on the ticks where its contact set changes, and those ticks must not pay for
//! fresh memory.
use super::BoundSide;
use crate::hcod::{fit, ConstraintQr, LevelCod};
use crate::hierarchy::Hierarchy;
use crate::kernels::{self, norm};
use std::ops::Range;

/// What a row is to the current stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum RowStatus {
    /// Row of a level not reached yet.
    Pending,
    /// `-inf ≤ a x ≤ inf`.
    Free,
    /// Hard inequality (or current-level row) not in any working set.
    Inactive,
    /// In the current level's least-squares working set `W`.
    Working(BoundSide),
    /// Hard inequality active in `C`.
    Hard(BoundSide),
    /// Frozen equality in `C`.
    FrozenInC,
    /// Frozen equality linearly dependent on `C` (kept by the ratio test).
    FrozenDependent,
}

/// Where the rows of a hierarchy's shape sit among the solver's rows: the hard bounds first
/// (`[0, bound_rows)`, row `i` is the unit row `e_i`), then level `k` at
/// `[level_start[k], level_start[k + 1])`.
#[derive(Debug, Clone, Default)]
pub(super) struct Layout {
    pub n: usize,
    pub rows_per_level: Vec<usize>,
    pub has_bounds: bool,
    pub bound_rows: usize,
    pub level_start: Vec<usize>,
    pub total_rows: usize,
}

impl Layout {
    pub fn refit(&mut self, h: &Hierarchy) {
        self.n = h.n;
        self.rows_per_level.clear();
        self.rows_per_level.extend(h.levels.iter().map(|l| l.m));
        self.has_bounds = h.bounds.is_some();
        self.bound_rows = if self.has_bounds { h.n } else { 0 };
        self.level_start.clear();
        let mut o = self.bound_rows;
        for l in &h.levels {
            self.level_start.push(o);
            o += l.m;
        }
        self.level_start.push(o);
        self.total_rows = o;
    }

    /// The rows of level `k`.
    #[inline]
    pub fn level(&self, k: usize) -> Range<usize> {
        self.level_start[k]..self.level_start[k + 1]
    }

    /// The level of row `gr` and its index there (`None` for a hard bound).
    #[inline]
    pub fn locate(&self, gr: usize) -> Option<(usize, usize)> {
        if gr < self.bound_rows {
            return None;
        }
        // levels are few: linear scan
        let mut k = 0;
        while self.level_start[k + 1] <= gr {
            k += 1;
        }
        Some((k, gr - self.level_start[k]))
    }
}

/// The state of every row, indexed as [`Layout`].
///
/// `value[i]` is `a_i·x`, kept lazily: rows of `C` and of levels above the stage are moved
/// along with `x` (`value += α·rate`), an inactive row far inside its bounds is not touched by a
/// step (lazy ratio test). Its `value` is then exact as of the path length `exact_at[i]` (the
/// path is `Σ α‖Δx‖` of the solve so far), so `|a_i x − value[i]| ≤ ‖a_i‖ (path − exact_at[i])`;
/// `INFINITY` marks a row whose rate this step computed.
#[derive(Debug, Clone, Default)]
pub(super) struct Rows {
    pub status: Vec<RowStatus>,
    /// The side a frozen row held when its level was frozen (reported in the active set).
    pub frozen_side: Vec<Option<BoundSide>>,
    pub value: Vec<f64>,
    pub exact_at: Vec<f64>,
    pub path: f64,
    /// `a_i·Δx` of the current step.
    pub rate: Vec<f64>,
    /// `‖a_i‖` (1 for a bound).
    pub norm: Vec<f64>,
    /// One past the last nonzero of `a_i`: dots with the row stop there.
    pub support: Vec<usize>,
}

impl Rows {
    pub fn refit(&mut self, total: usize) {
        fit(&mut self.status, total, RowStatus::Pending);
        fit(&mut self.frozen_side, total, None);
        fit(&mut self.value, total, 0.0);
        fit(&mut self.rate, total, 0.0);
        fit(&mut self.norm, total, 0.0);
        fit(&mut self.support, total, 0);
        fit(&mut self.exact_at, total, 0.0);
    }

    /// Norms and supports of every row of `h`.
    pub fn measure(&mut self, h: &Hierarchy, layout: &Layout) {
        self.norm[..layout.bound_rows].iter_mut().for_each(|v| *v = 1.0);
        for (k, l) in h.levels.iter().enumerate() {
            let o = layout.level_start[k];
            for i in 0..l.m {
                let a = l.row(i);
                self.norm[o + i] = norm(a);
                self.support[o + i] = kernels::support(a);
            }
        }
    }

    /// `a_i·x` of row `i` of level `k` (stored at row `gr`), over the row's support.
    #[inline]
    pub fn dot_row(&self, h: &Hierarchy, k: usize, i: usize, gr: usize, x: &[f64]) -> f64 {
        let s = self.support[gr];
        kernels::dot(&h.levels[k].row(i)[..s], &x[..s])
    }

    /// Recomputes `value` of row `gr` from `x` (a level row; a bound's value is `x` itself).
    pub fn refresh(&mut self, h: &Hierarchy, layout: &Layout, gr: usize, x: &[f64]) {
        self.value[gr] = match layout.locate(gr) {
            None => x[gr],
            Some((k, i)) => self.dot_row(h, k, i, gr, x),
        };
    }
}

/// The previous solution's active sides and `x`, the starting guess of a warm start.
#[derive(Debug, Clone, Default)]
pub(super) struct WarmStart {
    pub side: Vec<Option<BoundSide>>,
    pub x: Vec<f64>,
    /// `side` and `x` describe a previous solution (or were set).
    pub available: bool,
    /// The current solve is warm-started.
    pub in_use: bool,
}

impl WarmStart {
    pub fn refit(&mut self, n: usize, total: usize) {
        fit(&mut self.side, total, None);
        fit(&mut self.x, n, 0.0);
        self.available = false;
    }

    /// The previous side of row `gr`, if that bound is finite.
    #[inline]
    pub fn side_if_finite(&self, gr: usize, lo: f64, hi: f64) -> Option<BoundSide> {
        match self.side[gr] {
            Some(BoundSide::Lower) if lo.is_finite() => Some(BoundSide::Lower),
            Some(BoundSide::Upper) if hi.is_finite() => Some(BoundSide::Upper),
            _ => None,
        }
    }
}

/// `C`'s decomposition (rows of higher levels and bounds held as equalities) and the current
/// level's working-row decomposition, see [`crate::hcod`].
#[derive(Debug, Clone)]
pub(super) struct Factorization {
    pub constraints: ConstraintQr,
    pub level: LevelCod,
}

impl Factorization {
    /// Row `gr` enters `C` unless it depends on `C` within half the rank tolerance
    /// (`ConstraintQr::tol_rank`, the solve's `Options::tol_rank`); returns whether it entered.
    pub fn add_row(&mut self, h: &Hierarchy, layout: &Layout, row_norm: f64, gr: usize) -> bool {
        let tol = 0.5 * self.constraints.tol_rank;
        match layout.locate(gr) {
            None => self.constraints.try_add_unit(gr, tol, gr),
            Some((k, i)) => self.constraints.try_add(h.levels[k].row(i), row_norm, tol, gr),
        }
    }

    /// Row `gr`, a working row of the level being frozen, enters `C`: from its column of `P`
    /// when `reuse` (plain mode), else with a fresh `Qᵀ a`.
    pub fn add_working_row(&mut self, h: &Hierarchy, layout: &Layout, row_norm: f64, gr: usize, reuse: bool) -> bool {
        if reuse {
            if let Some(c) = self.constraints.w_col(gr) {
                return self.constraints.try_add_working(c, 0.5 * self.constraints.tol_rank);
            }
        }
        self.add_row(h, layout, row_norm, gr)
    }
}

/// The step direction `Δx` and its support (entries from `support` on are zero).
#[derive(Debug, Clone, Default)]
pub(super) struct Step {
    pub dx: Vec<f64>,
    pub support: usize,
}

impl Step {
    pub fn clear(&mut self) {
        self.dx.iter_mut().for_each(|v| *v = 0.0);
        self.support = 0;
    }

    /// `Δx = Z[:, :k] u` (`k = coords.len()`) on the rows `[0, rows)`, the others zero.
    pub fn set_in_z(&mut self, qr: &ConstraintQr, coords: &[f64], rows: usize) {
        kernels::gemv_n(qr.z(), qr.n, coords, &mut self.dx[..rows]);
        self.support = rows;
    }
}

/// Anti-cycling memory. A row of `C` dropped on its multiplier that blocks the very next step
/// at zero length is pinned (not dropped again in this stage): in exact arithmetic the step
/// after dropping a row with a negative multiplier moves to the row's feasible side, so a
/// zero-length block by that same row means its multiplier is round-off (a tiny negative value
/// on a nearly dependent `C`). Without the pin the drop / re-add pair repeats until Bland's rule
/// or the iteration cap (seen on the ladder's damped posture level: 2,992 iterations in one
/// stage). After more than `2n + 10` zero-length steps in a row the multiplier test takes the
/// first wrong-signed row (Bland's rule) instead of the most wrong-signed one.
#[derive(Debug, Clone, Default)]
pub(super) struct AntiCycling {
    pub pinned: Vec<bool>,
    pinned_list: Vec<usize>,
    /// The row of `C` the previous iteration dropped.
    pub just_dropped: Option<usize>,
    /// Zero-length steps in a row (over stages).
    pub degenerate: usize,
}

impl AntiCycling {
    pub fn refit(&mut self, total: usize) {
        fit(&mut self.pinned, total, false);
        self.pinned_list.clear();
        self.pinned_list.reserve(total);
    }

    /// A new stage: no pins, no dropped row.
    pub fn begin_stage(&mut self) {
        for &gr in &self.pinned_list {
            self.pinned[gr] = false;
        }
        self.pinned_list.clear();
        self.just_dropped = None;
    }

    /// Row `gr` blocked a step of length zero (`zero_step`) or not; `dropped` is the row the
    /// iteration before dropped.
    pub fn blocked(&mut self, gr: usize, zero_step: bool, dropped: Option<usize>) {
        if zero_step {
            self.degenerate += 1;
            if dropped == Some(gr) && !self.pinned[gr] {
                self.pinned[gr] = true;
                self.pinned_list.push(gr);
            }
        } else {
            self.degenerate = 0;
        }
    }

    /// Bland's rule is on.
    pub fn bland(&self, n: usize) -> bool {
        self.degenerate > 2 * n + 10
    }
}

/// The constants of one stage: level `index`, or the regularization (`index = p`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Stage {
    pub index: usize,
    pub is_reg: bool,
    pub damping: f64,
    /// One past the last row the stage tests and moves (its level's, or every row).
    pub rows_end: usize,
    /// Tightened side checks used so far, and their cap (see `side_check`).
    pub tight_drops: usize,
    pub tight_cap: usize,
}

impl Stage {
    pub fn new(h: &Hierarchy, layout: &Layout, index: usize) -> Self {
        let is_reg = index == h.levels.len();
        Stage {
            index,
            is_reg,
            damping: if is_reg { 0.0 } else { h.levels[index].damping },
            rows_end: if is_reg { layout.total_rows } else { layout.level_start[index + 1] },
            tight_drops: 0,
            tight_cap: if is_reg { 0 } else { h.levels[index].m + 4 },
        }
    }

    /// The levels whose rows the stage's ratio test watches.
    pub fn watched_levels(&self) -> Range<usize> {
        0..if self.is_reg { self.index } else { self.index + 1 }
    }

    /// Row `gr` belongs to the stage's own level.
    pub fn owns(&self, layout: &Layout, gr: usize) -> bool {
        !self.is_reg && layout.level(self.index).contains(&gr)
    }
}

/// Buffers of the linear algebra, sized once per shape.
#[derive(Debug, Clone, Default)]
pub(super) struct Scratch {
    /// Level rows of the working set (rebuild), or frozen dependent rows to swap into `C`.
    pub row_list: Vec<usize>,
    /// Residuals of the working rows (column order of the level decomposition).
    pub residual: Vec<f64>,
    /// Freeze classification of the working rows (same order).
    pub frozen: Vec<bool>,
    /// Coordinates of the step in `Z_W` (the level solve's output).
    pub working_coords: Vec<f64>,
    /// Coordinates of the step in `Z`.
    pub coords: Vec<f64>,
    /// Damping target `Zᵀ (x₀ − x)` in the rotated basis.
    pub damping_target: Vec<f64>,
    /// Gradient of the stage objective (also `x₀ − x` or `W (x_ref − x)`).
    pub gradient: Vec<f64>,
    /// `Zᵀ g`, the projected gradient of the stationarity check.
    pub projected: Vec<f64>,
    /// Multipliers of the rows of `C` (or a row's coefficients in them).
    pub multipliers: Vec<f64>,
    /// The damping anchor `x₀` of the stage ([`super::DampingAnchor`]).
    pub anchor: Vec<f64>,
    /// `Zᵀ W Z` of a weighted regularization (`n × n`, empty without weights).
    pub reduced_hessian: Vec<f64>,
}

impl Scratch {
    pub fn refit(&mut self, h: &Hierarchy, mmax: usize) {
        let n = h.n;
        self.row_list.clear();
        self.row_list.reserve(mmax);
        fit(&mut self.residual, mmax.max(1), 0.0);
        fit(&mut self.frozen, mmax.max(1), false);
        fit(&mut self.working_coords, n.max(1), 0.0);
        fit(&mut self.coords, n.max(1), 0.0);
        fit(&mut self.damping_target, n.max(1), 0.0);
        fit(&mut self.gradient, n, 0.0);
        fit(&mut self.projected, n.max(1), 0.0);
        fit(&mut self.multipliers, n.max(1), 0.0);
        fit(&mut self.anchor, n, 0.0);
        if h.reg.weights.is_some() {
            fit(&mut self.reduced_hessian, n * n, 0.0);
        } else {
            self.reduced_hessian.clear();
        }
    }
}

/// `|v|`, or 0 for an infinite bound.
#[inline]
pub(super) fn finite_abs(v: f64) -> f64 {
    if v.is_finite() { v.abs() } else { 0.0 }
}

/// The scale `max(|lo|, |hi|) + ‖a‖‖x‖` of a row's feasibility tolerance (finite bounds only).
#[inline]
pub(super) fn feas_scale(lo: f64, hi: f64, row_norm: f64, xn: f64) -> f64 {
    finite_abs(lo).max(finite_abs(hi)) + row_norm * xn
}
