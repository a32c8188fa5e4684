//! The end of a solve: the final stage's multipliers, each level's slacks and active rows, and
//! the warm-start memory for the next solve.
use super::state::RowStatus;
use super::{ActiveRow, ActiveSetSolver, BoundSide, Status};
use crate::compare::{dot, row_slack};
use crate::hierarchy::Hierarchy;

impl ActiveSetSolver {
    #[inline(never)]
    pub(super) fn finish(&mut self, h: &Hierarchy, iters: usize, status: Status) {
        self.final_multipliers(h);
        self.level_results(h);
        self.bound_results();
        self.warm.x.copy_from_slice(&self.sol.x);
        self.warm.available = true;
        self.sol.iterations = iters;
        self.sol.status = status;
    }

    /// Multipliers of `C` at the regularization stage, per level row and bound.
    fn final_multipliers(&mut self, h: &Hierarchy) {
        self.gradient(h, h.levels.len(), 0.0);
        let mu = &mut self.scratch.multipliers;
        self.factors.constraints.multipliers(&self.scratch.gradient, mu);
        for mk in self.sol.multipliers.iter_mut() {
            mk.iter_mut().for_each(|v| *v = 0.0);
        }
        self.sol.bound_multipliers.iter_mut().for_each(|v| *v = 0.0);
        let qr = &self.factors.constraints;
        for pos in 0..qr.c_rank {
            let gr = qr.rows[pos];
            match self.layout.locate(gr) {
                None => self.sol.bound_multipliers[gr] = mu[pos],
                Some((k, i)) => self.sol.multipliers[k][i] = mu[pos],
            }
        }
    }

    /// Slacks and active rows of each level; their sides are remembered for a warm start.
    fn level_results(&mut self, h: &Hierarchy) {
        let n = self.layout.n;
        let (x, rows, warm) = (&self.sol.x, &self.rows, &mut self.warm);
        for (k, l) in h.levels.iter().enumerate() {
            let mut s2 = 0.0;
            let active = &mut self.sol.active[k];
            active.clear();
            for i in 0..l.m {
                let gr = self.layout.level_start[k] + i;
                let s = rows.support[gr];
                let v = dot(&l.a[i * n..i * n + s], &x[..s]);
                let w = row_slack(v, l.lo[i], l.hi[i]);
                self.sol.slacks[k][i] = w;
                s2 += w * w;
                let side = match rows.status[gr] {
                    RowStatus::FrozenInC | RowStatus::FrozenDependent => rows.frozen_side[gr],
                    RowStatus::Hard(side) | RowStatus::Working(side) => Some(side),
                    _ => None,
                };
                warm.side[gr] = side;
                if let Some(side) = side {
                    let side = if l.lo[i] == l.hi[i] { BoundSide::Equal } else { side };
                    active.push(ActiveRow { row: i, bound: side });
                }
            }
            self.sol.slack_norms[k] = s2.sqrt();
        }
    }

    /// Active hard bounds; their sides are remembered for a warm start.
    fn bound_results(&mut self) {
        self.sol.active_bounds.clear();
        for i in 0..self.layout.bound_rows {
            let side = match self.rows.status[i] {
                RowStatus::Hard(side) => Some(side),
                RowStatus::FrozenInC | RowStatus::FrozenDependent => Some(BoundSide::Equal),
                _ => None,
            };
            self.warm.side[i] = side;
            if let Some(side) = side {
                self.sol.active_bounds.push(ActiveRow { row: i, bound: side });
            }
        }
    }
}
