//! Side check after a full step: a working row on the feasible side of its bound by `r > 0`
//! pulls `x` back by `r·a`, so dropping it (or switching it to the bound it now violates)
//! strictly decreases the level objective.
//!
//! The side tolerance `t` (relative `tol_feas`) guards against round-off; but when the whole
//! residual of the level is itself of the order of `t` (a feasible level whose dependent working
//! rows are slightly inconsistent), a wrong-side row within `t` is not round-off: keeping it
//! leaves a spurious slack that the freeze then makes permanent. So the side tolerance is also
//! capped by a fraction of the largest residual (floored far above round-off), a bounded number
//! of times per level: a working row on the feasible side is dropped when it exceeds
//! `TIGHT_FRAC` times the largest working residual, but never below
//! `max(TIGHT_FLOOR_REL · t, TIGHT_FLOOR_EPS · ε · scale)`.
use super::state::{feas_scale, Layout, RowStatus, Rows, Stage};
use super::BoundSide;
use crate::hcod::ConstraintQr;
use crate::hierarchy::{Hierarchy, Level};
use crate::kernels::norm;

const TIGHT_FRAC: f64 = 1e-2;
const TIGHT_FLOOR_REL: f64 = 1e-3;
const TIGHT_FLOOR_EPS: f64 = 1e3;

/// Drops or switches the working rows of the stage's level that the full step left on the
/// wrong side; a dropped row leaves the level's decomposition (Givens update), a side switch
/// keeps the row (only its target moves). Returns whether any row changed.
pub(super) fn release_wrong_side(h: &Hierarchy, layout: &Layout, rows: &mut Rows, qr: &mut ConstraintQr, x: &[f64], stage: &mut Stage, tol_feas: f64) -> bool {
    if stage.is_reg {
        return false;
    }
    let l = &h.levels[stage.index];
    let start = layout.level_start[stage.index];
    let xn = norm(x);
    let tighten = stage.tight_drops < stage.tight_cap;
    let rmax = if tighten { largest_working_residual(l, rows, start) } else { 0.0 };
    let mut changed = false;
    let mut tight_used = false;
    for i in 0..l.m {
        let gr = start + i;
        let RowStatus::Working(side) = rows.status[gr] else { continue };
        let (lo, hi) = (l.lo[i], l.hi[i]);
        let v = rows.value[gr];
        let scale = feas_scale(lo, hi, rows.norm[gr], xn);
        let t0 = tol_feas * scale;
        let t = if tighten {
            let floor = (TIGHT_FLOOR_REL * t0).max(TIGHT_FLOOR_EPS * f64::EPSILON * scale);
            t0.min(floor.max(TIGHT_FRAC * rmax))
        } else {
            t0
        };
        let drop_lo = side == BoundSide::Lower && v > lo + t;
        let drop_hi = side == BoundSide::Upper && v < hi - t;
        if (drop_lo && v <= lo + t0) || (drop_hi && v >= hi - t0) {
            tight_used = true;
        }
        match side {
            BoundSide::Lower if v > lo + t => {
                rows.status[gr] = if v > hi + t0 { RowStatus::Working(BoundSide::Upper) } else { RowStatus::Inactive };
                changed = true;
            }
            BoundSide::Upper if v < hi - t => {
                rows.status[gr] = if v < lo - t0 { RowStatus::Working(BoundSide::Lower) } else { RowStatus::Inactive };
                changed = true;
            }
            _ => {}
        }
        if rows.status[gr] == RowStatus::Inactive && qr.w_current {
            if let Some(c) = qr.w_col(gr) {
                qr.w_remove(c);
            }
        }
    }
    if tight_used {
        stage.tight_drops += 1;
    }
    changed
}

/// Largest working residual `|a x − b|` of level `l` (rows from `start`).
fn largest_working_residual(l: &Level, rows: &Rows, start: usize) -> f64 {
    let mut rmax = 0.0f64;
    for i in 0..l.m {
        let gr = start + i;
        if let RowStatus::Working(side) = rows.status[gr] {
            let b = if side == BoundSide::Upper { l.hi[i] } else { l.lo[i] };
            rmax = rmax.max((rows.value[gr] - b).abs());
        }
    }
    rmax
}
