//! Multipliers of the hard inequalities in `C` at a stage's sub-problem optimum, and the
//! release of the most wrong-signed one (Givens downdate of `C`).
use super::state::{RowStatus, Stage};
use super::{ActiveSetSolver, BoundSide};
use crate::hierarchy::Hierarchy;
use crate::kernels::{self, norm};

impl ActiveSetSolver {
    /// Releases the hard inequality of `C` whose (row-normalized) multiplier has the most
    /// wrong sign beyond `tol_mult · (gradient scale)` (the first one under Bland's rule;
    /// pinned rows are kept). Returns whether a row left `C`.
    pub(super) fn release_wrong_signed(&mut self, h: &Hierarchy, stage: &Stage) -> bool {
        let qr = &self.factors.constraints;
        if !qr.rows.iter().any(|&gr| matches!(self.rows.status[gr], RowStatus::Hard(_))) {
            return false;
        }
        let gscale = if !stage.is_reg && stage.damping == 0.0 && qr.w_current && !qr.w_plain_mode {
            self.working_multipliers(h, stage.index)
        } else {
            let s = self.gradient(h, stage.index, stage.damping);
            self.factors.constraints.multipliers(&self.scratch.gradient, &mut self.scratch.multipliers);
            s
        };
        let Some(pos) = self.most_wrong_signed(self.opts.tol_mult * gscale) else { return false };
        let gr = self.factors.constraints.rows[pos];
        self.factors.constraints.remove(pos);
        self.rows.status[gr] = RowStatus::Inactive;
        self.cycling.just_dropped = Some(gr);
        if let Some((k, i)) = self.layout.locate(gr) {
            self.rows.value[gr] = self.rows.dot_row(h, k, i, gr, &self.sol.x);
        }
        true
    }

    /// Position in `C` of the hard inequality whose multiplier is most wrong-signed (below
    /// `-thr`), or the first such under Bland's rule.
    fn most_wrong_signed(&self, thr: f64) -> Option<usize> {
        let bland = self.cycling.bland(self.layout.n);
        let qr = &self.factors.constraints;
        let mut worst: Option<usize> = None;
        let mut worst_v = -thr;
        for pos in 0..qr.c_rank {
            let gr = qr.rows[pos];
            let sgn = match self.rows.status[gr] {
                RowStatus::Hard(_) if self.cycling.pinned[gr] => continue,
                RowStatus::Hard(BoundSide::Lower) => 1.0,
                RowStatus::Hard(BoundSide::Upper) => -1.0,
                _ => continue,
            };
            let v = sgn * self.scratch.multipliers[pos] * self.rows.norm[gr];
            if bland {
                if v < -thr {
                    return Some(pos);
                }
            } else if v < worst_v {
                worst_v = v;
                worst = Some(pos);
            }
        }
        worst
    }

    /// At a level stage's would-be optimum: whether the level's decomposition was updated since
    /// it was last rebuilt and the stage objective's gradient `g` still has a component in the
    /// free directions, `‖Zᵀ g‖ > tol_rank · (gradient scale)` — the step the updated
    /// decomposition gave stopped short of the level's optimum. (Seen on the walking MPC's
    /// factored objective, 36 equality rows on 36 variables, warm-started from a feasible point
    /// with no active set: 17 rows entered `C` one by one and the stage ended at level-1 slack
    /// 0.11980 instead of 0.11963, `osid-walking` `tests/hqp_warm_start.rs`.) Computed from the
    /// level's rows and `Z`, not from the decomposition under test.
    pub(super) fn updated_step_not_stationary(&mut self, h: &Hierarchy, stage: &Stage) -> bool {
        let qr = &self.factors.constraints;
        if !qr.w_current || qr.w_updates == qr.w_updates_at_rebuild || qr.nz() == 0 {
            return false;
        }
        let scale = self.gradient(h, stage.index, stage.damping);
        let (qr, s) = (&self.factors.constraints, &mut self.scratch);
        let nz = qr.nz();
        kernels::gemv_t(qr.z(), self.layout.n, nz, &s.gradient, &mut s.projected[..nz]);
        norm(&s.projected[..nz]) > self.opts.tol_rank * scale
    }

    /// Multipliers of `C` for an undamped level stage into `scratch.multipliers`, from the
    /// working rows' `P = Qᵀ A_Wᵀ` (the gradient is `Σ (a_i x − b_i) a_i` over `W`); returns
    /// the gradient scale of [`gradient`](Self::gradient).
    fn working_multipliers(&mut self, h: &Hierarchy, k: usize) -> f64 {
        let l = &h.levels[k];
        let xn = norm(&self.sol.x);
        let (qr, s, rows) = (&self.factors.constraints, &mut self.scratch, &self.rows);
        let mut scale = 0.0;
        for c in 0..qr.w_rows {
            let gr = qr.w_ids[c];
            let i = gr - self.layout.level_start[k];
            let b = match rows.status[gr] {
                RowStatus::Working(BoundSide::Upper) => l.hi[i],
                _ => l.lo[i],
            };
            s.residual[c] = rows.value[gr] - b;
            scale += rows.norm[gr] * (b.abs() + rows.norm[gr] * xn);
        }
        qr.multipliers_from_working(&s.residual, &mut s.multipliers);
        scale
    }

    /// Gradient of the objective of stage `k` (the regularization when `k = p`) at `x` into
    /// `scratch.gradient`; returns its scale.
    pub(super) fn gradient(&mut self, h: &Hierarchy, k: usize, damping: f64) -> f64 {
        let n = self.layout.n;
        let (x, g, rows) = (&self.sol.x, &mut self.scratch.gradient, &self.rows);
        g.iter_mut().for_each(|v| *v = 0.0);
        let mut scale = 0.0;
        if k == h.levels.len() {
            let xn = norm(x);
            let rn = h.reg.x_ref.as_ref().map(|r| norm(r)).unwrap_or(0.0);
            let mut wmax: f64 = 1.0;
            for j in 0..n {
                let w = h.reg.weights.as_ref().map(|w| w[j]).unwrap_or(1.0);
                wmax = wmax.max(w);
                let r = h.reg.x_ref.as_ref().map(|r| r[j]).unwrap_or(0.0);
                g[j] = w * (x[j] - r);
            }
            scale = wmax * (xn + rn);
        } else {
            let l = &h.levels[k];
            let xn = norm(x);
            for i in 0..l.m {
                let gr = self.layout.level_start[k] + i;
                if let RowStatus::Working(side) = rows.status[gr] {
                    let b = match side {
                        BoundSide::Upper => l.hi[i],
                        _ => l.lo[i],
                    };
                    let r = rows.value[gr] - b;
                    kernels::axpy(r, l.row(i), g);
                    scale += rows.norm[gr] * (b.abs() + rows.norm[gr] * xn);
                }
            }
            if damping > 0.0 {
                let d2 = damping * damping;
                let anchor = &self.scratch.anchor;
                for j in 0..n {
                    g[j] += d2 * (x[j] - anchor[j]);
                }
                scale += d2 * (xn + norm(anchor));
            }
        }
        scale
    }
}
