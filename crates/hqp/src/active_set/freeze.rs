//! Freezing a level at its optimum: its working rows with a nonzero slack (and its equalities)
//! become frozen equalities of `C` (`a_i x = a_i x*`), its working inequalities with zero slack
//! become hard inequalities of `C`; rows dependent on `C` are kept by the ratio test.
use super::state::{feas_scale, RowStatus};
use super::{ActiveSetSolver, BoundSide};
use crate::compare::row_slack;
use crate::hierarchy::Hierarchy;
use crate::kernels::norm;

impl ActiveSetSolver {
    /// Freezes level `k` at its optimum (slacks become fixed).
    ///
    /// Fast path: the level's decomposition is current: its pivots enter `C` at once; `Z_W`
    /// is already their part of the basis, so `Q` is unchanged (no `Qᵀ a` per row, no
    /// reflection). Otherwise (or when the fast path could choose differently, see
    /// [`freeze_at_once`](Self::freeze_at_once)) rows are added one by one, frozen ones first.
    #[inline(never)]
    pub(super) fn freeze(&mut self, h: &Hierarchy, k: usize) {
        let start = self.layout.level_start[k];
        let working = (0..h.levels[k].m).filter(|&i| matches!(self.rows.status[start + i], RowStatus::Working(_))).count();
        let qr = &self.factors.constraints;
        debug_assert!(!qr.w_current || qr.w_rows == working);
        let current = qr.w_current && qr.w_rows == working;
        if current && working > 0 && self.freeze_at_once(h, k) {
            return;
        }
        self.freeze_one_by_one(h, k, current);
    }

    /// Whether working row `i` of level `k` (row `gr`, at side `side`) is frozen as an
    /// equality: an equality row, or a row with a nonzero slack at `x` (norm `xn`).
    fn freezes(&self, h: &Hierarchy, k: usize, i: usize, gr: usize, side: BoundSide, xn: f64) -> bool {
        let l = &h.levels[k];
        let (lo, hi) = (l.lo[i], l.hi[i]);
        let w = row_slack(self.rows.value[gr], lo, hi);
        let t = self.opts.tol_feas * feas_scale(lo, hi, self.rows.norm[gr], xn);
        side == BoundSide::Equal || w.abs() > t
    }

    /// The fast path of [`freeze`](Self::freeze): every working row, in the column order of
    /// the level's decomposition, takes its place at once (pivots in `C`). Returns false, with
    /// nothing changed, when the one-by-one path could choose differently.
    ///
    /// Rank-deficient level (dependent working rows, `Z_F` component ≤ tol·‖a‖): the pivots
    /// span the level's rows within the rank tolerance, so they enter `C` at once as well and
    /// the dependent rows are kept by the ratio test, as the one-by-one path would do — unless
    /// that path could choose differently: a frozen dependent row while an inequality pivot
    /// exists (the one-by-one path adds the frozen rows first, and frozen rows never leave
    /// `C`). A frozen dependent row that the warm-start swap could put into `C` is tried after
    /// the pivots.
    fn freeze_at_once(&mut self, h: &Hierarchy, k: usize) -> bool {
        let start = self.layout.level_start[k];
        let xn = norm(&self.sol.x);
        let (m, r) = (self.factors.constraints.w_rows, self.factors.constraints.w_pivots);
        for c in 0..m {
            let gr = self.factors.constraints.w_ids[c];
            let RowStatus::Working(side) = self.rows.status[gr] else { unreachable!() };
            self.scratch.frozen[c] = self.freezes(h, k, gr - start, gr, side, xn);
        }
        let frozen = &self.scratch.frozen;
        let frozen_dependent = (r..m).any(|c| frozen[c]);
        if !(r == m || !frozen_dependent || !(0..r).any(|c| !frozen[c])) {
            return false;
        }
        let swap = frozen_dependent && self.warm.in_use && self.factors.constraints.rows.iter().any(|&g| self.newly_hard(g));
        let (qr, s, rows) = (&mut self.factors.constraints, &mut self.scratch, &mut self.rows);
        s.row_list.clear();
        for c in 0..m {
            let gr = qr.w_ids[c];
            let RowStatus::Working(side) = rows.status[gr] else { unreachable!() };
            rows.frozen_side[gr] = Some(side);
            rows.status[gr] = match (s.frozen[c], c < r) {
                (true, true) => RowStatus::FrozenInC,
                (true, false) => RowStatus::FrozenDependent,
                (false, true) => RowStatus::Hard(side),
                (false, false) => RowStatus::Inactive,
            };
            if s.frozen[c] && c >= r && swap {
                s.row_list.push(gr);
            }
        }
        qr.absorb_working();
        // frozen dependent rows, in row order, as the one-by-one path: a row dependent on C
        // whose dependence involves an inequality of C that was not active before takes its
        // place (`swap_into_c`)
        if swap {
            self.scratch.row_list.sort_unstable();
            for j in 0..self.scratch.row_list.len() {
                let gr = self.scratch.row_list[j];
                if self.factors.add_row(h, &self.layout, self.rows.norm[gr], gr) || self.swap_into_c(h, k, gr - start) {
                    self.rows.status[gr] = RowStatus::FrozenInC;
                }
            }
        }
        true
    }

    /// Rank-deficient level: its rows enter `C` one by one, frozen equalities first, then
    /// active inequalities. When the level's decomposition is `current`, `P = Qᵀ A_Wᵀ` is kept
    /// current by each entry (plain mode), so no row needs a new `Qᵀ a`.
    fn freeze_one_by_one(&mut self, h: &Hierarchy, k: usize, current: bool) {
        let xn = norm(&self.sol.x);
        if current {
            self.factors.constraints.w_plain();
        } else {
            self.factors.constraints.w_clear();
        }
        for pass in 0..2 {
            for i in 0..h.levels[k].m {
                let gr = self.layout.level_start[k] + i;
                let RowStatus::Working(side) = self.rows.status[gr] else { continue };
                let frozen = self.freezes(h, k, i, gr, side, xn);
                if pass == 0 && frozen {
                    self.rows.frozen_side[gr] = Some(side);
                    let added = self.factors.add_working_row(h, &self.layout, self.rows.norm[gr], gr, current);
                    let in_c = added || self.swap_into_c(h, k, i);
                    self.rows.status[gr] = if in_c { RowStatus::FrozenInC } else { RowStatus::FrozenDependent };
                } else if pass == 1 && !frozen {
                    self.rows.frozen_side[gr] = Some(side);
                    let added = self.factors.add_working_row(h, &self.layout, self.rows.norm[gr], gr, current);
                    self.rows.status[gr] = if added { RowStatus::Hard(side) } else { RowStatus::Inactive };
                }
            }
        }
        self.factors.constraints.w_clear();
    }

    /// Row `gr` is a hard inequality of `C` that was not active at the previous solution.
    fn newly_hard(&self, gr: usize) -> bool {
        matches!(self.rows.status[gr], RowStatus::Hard(_)) && self.warm.side[gr].is_none()
    }

    /// Frozen row `i` of level `k` is linearly dependent on `C` (warm starts only).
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
    /// entered `C`. Called right after `try_add` failed (`Qᵀa` is in the decomposition's
    /// work buffer when `c_rank < n`).
    fn swap_into_c(&mut self, h: &Hierarchy, k: usize, i: usize) -> bool {
        if !self.warm.in_use || self.factors.constraints.c_rank == 0 {
            return false;
        }
        let gr = self.layout.level_start[k] + i;
        let an = self.rows.norm[gr];
        if !(an > 0.0) || !self.factors.constraints.rows.iter().any(|&r| self.newly_hard(r)) {
            return false;
        }
        let Some(pos) = self.swap_candidate(h, k, i, an) else { return false };
        let qr = &mut self.factors.constraints;
        let r = qr.rows[pos];
        let RowStatus::Hard(side) = self.rows.status[r] else { unreachable!() };
        qr.remove(pos);
        if self.factors.add_row(h, &self.layout, an, gr) {
            self.rows.status[r] = RowStatus::Inactive;
            self.rows.refresh(h, &self.layout, r, &self.sol.x);
            true
        } else {
            // numerically not separable after all: restore the inequality
            let restored = self.factors.add_row(h, &self.layout, self.rows.norm[r], r);
            self.rows.status[r] = if restored { RowStatus::Hard(side) } else { RowStatus::Inactive };
            false
        }
    }

    /// The newly hard inequality of `C` with the largest coefficient `|μ_j|‖a_j‖` (above
    /// `10⁻³ ‖a‖`) in the expansion of row `i` of level `k` (norm `an`) on the rows of `C`.
    fn swap_candidate(&mut self, h: &Hierarchy, k: usize, i: usize, an: f64) -> Option<usize> {
        // coefficients of a in the rows of C: μ = R⁻¹ (Q₁ᵀ a)
        let qr = &self.factors.constraints;
        let mu = &mut self.scratch.multipliers;
        if qr.c_rank < self.layout.n {
            qr.coefficients_of_last(mu);
        } else {
            // `try_add` returns before computing `Qᵀa` when C is already full
            qr.multipliers(h.levels[k].row(i), mu);
        }
        let mut best: Option<usize> = None;
        let mut best_v = 1e-3 * an;
        for pos in 0..qr.c_rank {
            let r = qr.rows[pos];
            if self.newly_hard(r) {
                let v = self.scratch.multipliers[pos].abs() * self.rows.norm[r];
                if v > best_v {
                    best_v = v;
                    best = Some(pos);
                }
            }
        }
        best
    }
}
