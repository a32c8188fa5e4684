//! The ratio test and the step: the largest `α ≤ 1` for which `x + α Δx` keeps every inactive
//! row the stage watches inside its bounds and every frozen dependent row at its value; the
//! first row to block is activated by the caller. The step is then made, and the rows' `a·x`
//! move with it.
use super::state::{Layout, RowStatus, Rows, Stage, Step};
use super::BoundSide;
use crate::hierarchy::Hierarchy;
use crate::kernels;

/// The step length and the row that limits it (none: the full step `α = 1`).
#[derive(Debug, Clone, Copy)]
pub(super) struct Blocking {
    pub alpha: f64,
    pub row: Option<(usize, BoundSide)>,
}

impl Blocking {
    /// Row `gr` (status `status`, `a·x = value`, rate `rate`) as a candidate: an inactive row
    /// blocks where it reaches a bound, a frozen dependent row blocks at once when it moves.
    /// Rates within `thr` of zero never block. Called in increasing row order with strict `<`:
    /// ties go to the smallest index.
    #[inline]
    fn offer(&mut self, gr: usize, status: RowStatus, value: f64, (lo, hi): (f64, f64), rate: f64, thr: f64) {
        let candidate = match status {
            RowStatus::FrozenDependent => (rate.abs() > thr).then_some((0.0, BoundSide::Equal)),
            RowStatus::Inactive => reach_bound(value, lo, hi, rate, thr),
            _ => None,
        };
        if let Some((a, side)) = candidate {
            if a < self.alpha {
                self.alpha = a;
                self.row = Some((gr, side));
            }
        }
    }
}

/// Step length at which an inactive row with `a·x = v` and rate `rt` reaches a bound (rates
/// within `thr` of zero never block).
#[inline]
fn reach_bound(v: f64, lo: f64, hi: f64, rt: f64, thr: f64) -> Option<(f64, BoundSide)> {
    if rt < -thr && lo.is_finite() {
        Some(((v - lo).max(0.0) / (-rt), BoundSide::Lower))
    } else if rt > thr && hi.is_finite() {
        Some(((hi - v).max(0.0) / rt, BoundSide::Upper))
    } else {
        None
    }
}

/// Rates and ratio test of the step `Δx` (norm `dxn`, relative rate threshold `tol_rank`),
/// then the step `x += α Δx`; returns `α` and the blocking row.
#[allow(clippy::too_many_arguments)]
pub(super) fn step(h: &Hierarchy, layout: &Layout, rows: &mut Rows, step: &Step, x: &mut [f64], stage: &Stage, dxn: f64, tol_rank: f64) -> Blocking {
    let mut block = Blocking { alpha: 1.0, row: None };
    if dxn > 0.0 {
        bound_rates(h, layout, rows, step, dxn, tol_rank, &mut block);
        for k in stage.watched_levels() {
            level_rates(h, layout, rows, step, x, k, dxn, tol_rank, &mut block);
        }
        let (alpha, end) = (block.alpha, stage.rows_end);
        kernels::axpy(alpha, &rows.rate[..end], &mut rows.value[..end]);
        kernels::axpy(alpha, &step.dx, x);
        rows.path += alpha * dxn;
        let path = rows.path;
        for t in rows.exact_at[layout.bound_rows..end].iter_mut() {
            if *t == f64::INFINITY {
                *t = path;
            }
        }
    }
    block
}

/// The hard bounds (unit rows): rate = `Δx_i`.
fn bound_rates(h: &Hierarchy, layout: &Layout, rows: &mut Rows, step: &Step, dxn: f64, tol_rank: f64, block: &mut Blocking) {
    let nb = layout.bound_rows;
    rows.rate[..nb].copy_from_slice(&step.dx[..nb]);
    let Some((lo, hi)) = &h.bounds else { return };
    for gr in 0..nb {
        block.offer(gr, rows.status[gr], rows.value[gr], (lo[gr], hi[gr]), rows.rate[gr], tol_rank * dxn);
    }
}

/// The rows of level `k`. Rows in `C` have zero rate (`Δx ∈ null(C)`) and free rows are never
/// tested: both are skipped. Their `value` goes stale by rounding only; it is recomputed when a
/// row leaves `C` and for all rows before the regularization stage.
#[allow(clippy::too_many_arguments)]
fn level_rates(h: &Hierarchy, layout: &Layout, rows: &mut Rows, step: &Step, x: &[f64], k: usize, dxn: f64, tol_rank: f64, block: &mut Blocking) {
    let n = layout.n;
    let l = &h.levels[k];
    let o = layout.level_start[k];
    let path = rows.path;
    for i in 0..l.m {
        let gr = o + i;
        let status = rows.status[gr];
        match status {
            RowStatus::Free | RowStatus::Pending | RowStatus::FrozenInC | RowStatus::Hard(_) => {
                rows.rate[gr] = 0.0;
                continue;
            }
            RowStatus::Inactive => {
                // lazy ratio test: |a·(x + t Δx) − value| ≤ ‖a‖ (drift + ‖Δx‖) for t ≤ 1; an
                // inactive row that far inside both bounds cannot block this step: no rate, its
                // `value` goes stale (bounded by `exact_at`)
                let reach = rows.norm[gr] * (path - rows.exact_at[gr] + dxn) * (1.0 + 1e-8);
                let v = rows.value[gr];
                if v - l.lo[i] > reach && l.hi[i] - v > reach {
                    rows.rate[gr] = 0.0;
                    continue;
                }
                if rows.exact_at[gr] < path {
                    let s = rows.support[gr];
                    rows.value[gr] = kernels::dot(&l.a[i * n..i * n + s], &x[..s]);
                }
            }
            _ => {}
        }
        rows.exact_at[gr] = f64::INFINITY;
        let s = rows.support[gr].min(step.support);
        let rate = kernels::dot(&l.a[i * n..i * n + s], &step.dx[..s]);
        rows.rate[gr] = rate;
        block.offer(gr, status, rows.value[gr], (l.lo[i], l.hi[i]), rate, tol_rank * rows.norm[gr] * dxn);
    }
}
