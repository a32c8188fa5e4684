//! The starting point of a solve and the beginning of a stage: which rows start active, and
//! the stage's working set, exact row values and damping anchor.
use super::state::{feas_scale, RowStatus, Stage};
use super::{ActiveSetSolver, BoundSide, DampingAnchor};
use crate::hierarchy::Hierarchy;
use crate::kernels::{self, norm};

impl ActiveSetSolver {
    /// The starting point: the previous solution (warm start), else `x_ref`, else 0, moved
    /// into the hard bounds; bounds it touches (and, warm, the bounds active before) enter `C`.
    pub(super) fn start_point(&mut self, h: &Hierarchy) {
        let mut x = std::mem::take(&mut self.sol.x);
        if self.warm.in_use {
            x.copy_from_slice(&self.warm.x);
        } else if let Some(r) = &h.reg.x_ref {
            x.copy_from_slice(r);
        } else {
            x.iter_mut().for_each(|v| *v = 0.0);
        }
        self.factors.constraints.reset();
        self.factors.constraints.tol_rank = self.opts.tol_rank;
        self.rows.status.iter_mut().for_each(|s| *s = RowStatus::Pending);
        if let Some((lo, hi)) = &h.bounds {
            for i in 0..self.layout.n {
                self.start_bound(h, &mut x, i, lo[i], hi[i]);
            }
        }
        self.sol.x = x;
    }

    /// Bound `i` at the starting point: `x_i` is clipped into `[lo, hi]`; a bound it touches,
    /// that was active in the warm start, or an equality enters `C`.
    fn start_bound(&mut self, h: &Hierarchy, x: &mut [f64], i: usize, lo: f64, hi: f64) {
        let mut add = None;
        if x[i] <= lo {
            x[i] = lo;
            add = Some(BoundSide::Lower);
        } else if x[i] >= hi {
            x[i] = hi;
            add = Some(BoundSide::Upper);
        }
        if self.warm.in_use && add.is_none() {
            add = self.warm.side_if_finite(i, lo, hi);
            match add {
                Some(BoundSide::Lower) => x[i] = lo,
                Some(BoundSide::Upper) => x[i] = hi,
                _ => {}
            }
        }
        let rows = &mut self.rows;
        if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
            rows.status[i] = RowStatus::Free;
            return;
        }
        if lo == hi {
            add = Some(BoundSide::Equal);
        }
        rows.status[i] = RowStatus::Inactive;
        if let Some(side) = add {
            if self.factors.add_row(h, &self.layout, rows.norm[i], i) {
                rows.status[i] = if side == BoundSide::Equal { RowStatus::FrozenInC } else { RowStatus::Hard(side) };
            } else if side == BoundSide::Equal {
                rows.status[i] = RowStatus::FrozenDependent;
            }
        }
        rows.value[i] = x[i];
    }

    /// Begins a stage: no pins, an empty working-row decomposition (built at the stage's first
    /// step), exact row values, the level's rows classified, the damping anchor set.
    pub(super) fn begin_stage(&mut self, h: &Hierarchy, stage: &Stage) {
        self.cycling.begin_stage();
        self.factors.constraints.w_clear();
        self.refresh_values(h, stage);
        if !stage.is_reg {
            self.classify_level(h, stage.index);
        }
        let anchor = &mut self.scratch.anchor;
        match (self.opts.damping_anchor, &h.reg.x_ref) {
            (DampingAnchor::Start, _) => anchor.copy_from_slice(&self.sol.x),
            (DampingAnchor::Reference, Some(r)) => anchor.copy_from_slice(r),
            (DampingAnchor::Reference, None) => anchor.iter_mut().for_each(|v| *v = 0.0),
        }
    }

    /// `a·x` recomputed (drift control) for the stage's level, or for every level before the
    /// regularization stage (rows of higher levels are kept up to date by `value += α·rate`),
    /// and for the bounds.
    fn refresh_values(&mut self, h: &Hierarchy, stage: &Stage) {
        let (n, x, rows) = (self.layout.n, &self.sol.x, &mut self.rows);
        let levels = if stage.is_reg { 0..stage.index } else { stage.index..stage.index + 1 };
        for k in levels {
            let l = &h.levels[k];
            let o = self.layout.level_start[k];
            for i in 0..l.m {
                let s = rows.support[o + i];
                rows.value[o + i] = kernels::dot(&l.a[i * n..i * n + s], &x[..s]);
                rows.exact_at[o + i] = rows.path;
            }
        }
        let nb = self.layout.bound_rows;
        rows.value[..nb].copy_from_slice(&x[..nb]);
    }

    /// The rows of level `k` at the start of its stage: equalities and violated rows enter
    /// the working set, and (warm start) the rows active at the previous solution.
    fn classify_level(&mut self, h: &Hierarchy, k: usize) {
        let l = &h.levels[k];
        let xn = norm(&self.sol.x);
        let tol_feas = self.opts.tol_feas;
        let (rows, warm) = (&mut self.rows, &self.warm);
        for i in 0..l.m {
            let gr = self.layout.level_start[k] + i;
            let (lo, hi) = (l.lo[i], l.hi[i]);
            let v = rows.value[gr];
            let tol = tol_feas * feas_scale(lo, hi, rows.norm[gr], xn);
            rows.status[gr] = if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                RowStatus::Free
            } else if lo == hi {
                RowStatus::Working(BoundSide::Equal)
            } else if v < lo - tol {
                RowStatus::Working(BoundSide::Lower)
            } else if v > hi + tol {
                RowStatus::Working(BoundSide::Upper)
            } else if warm.in_use {
                warm.side_if_finite(gr, lo, hi).map_or(RowStatus::Inactive, RowStatus::Working)
            } else {
                RowStatus::Inactive
            };
        }
    }
}
