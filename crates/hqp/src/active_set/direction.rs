//! The step direction `Δx ∈ Z = null(C)` of a stage: the level's least-squares step on its
//! working set (damped or not), or the regularization's weighted step towards `x_ref`.
use super::state::{RowStatus, Stage};
use super::{ActiveSetSolver, BoundSide};
use crate::hcod::cholesky_solve;
use crate::hierarchy::Hierarchy;
use crate::kernels;

impl ActiveSetSolver {
    /// The step of `stage` into `self.step`.
    pub(super) fn step_direction(&mut self, h: &Hierarchy, stage: &Stage) {
        if stage.is_reg {
            self.reg_step(h);
        } else {
            self.level_step(h, stage.index, stage.damping);
        }
    }

    /// Step of a level stage: the minimum-norm (or damped) least-squares step `Δx = Z z` of
    /// `min ‖A_W (x + Z z) − b_W‖²`. The level's decomposition (`Zᵀ A_Wᵀ = [R_W; 0]` in the
    /// rotated basis `Z = [Z_W | Z_F]`, see [`crate::hcod`]) is kept up to date by the updates
    /// of `W` and `C`; it is rebuilt here only at the level's first step or after an update
    /// flagged a rank change it does not handle. Then `Δx = Z_W y` with `R_Wᵀ y = s`
    /// (triangular) when all working rows are pivots, else the least-squares / damped solve on
    /// `R_Wᵀ`.
    #[inline(never)]
    fn level_step(&mut self, h: &Hierarchy, k: usize, damping: f64) {
        let n = self.layout.n;
        let nz = self.factors.constraints.nz();
        if !self.factors.constraints.w_current {
            self.rebuild_working(h, k);
        }
        let l = &h.levels[k];
        let (qr, s) = (&self.factors.constraints, &mut self.scratch);
        let m = qr.w_rows;
        let r = qr.w_pivots;
        for c in 0..m {
            let gr = qr.w_ids[c];
            let i = gr - self.layout.level_start[k];
            let b = match self.rows.status[gr] {
                RowStatus::Working(BoundSide::Upper) => l.hi[i],
                _ => l.lo[i],
            };
            s.residual[c] = b - self.rows.value[gr];
        }
        self.step.clear();
        if nz == 0 || (m == 0 && damping == 0.0) {
            return;
        }
        if damping > 0.0 {
            // damping target e = Zᵀ (x0 − x) in the rotated basis
            for j in 0..n {
                s.gradient[j] = s.anchor[j] - self.sol.x[j];
            }
            kernels::gemv_t(qr.z(), n, nz, &s.gradient, &mut s.damping_target[..nz]);
        }
        let rc = qr.c_rank;
        self.factors.level.solve_working(&qr.w_proj[rc..], n, m, r, &s.residual[..m], damping, &s.damping_target[..r], &mut s.working_coords[..r]);
        s.coords[..r].copy_from_slice(&s.working_coords[..r]);
        if damping > 0.0 {
            s.coords[r..nz].copy_from_slice(&s.damping_target[r..nz]);
            self.step.set_in_z(qr, &s.coords[..nz], n);
        } else {
            // Z_W lies in the active block of Q: Δx is zero from active_dim on
            self.step.set_in_z(qr, &s.coords[..r], qr.active_dim);
        }
    }

    /// (Re)builds the level's decomposition from its working rows, read in place from the
    /// level's row-major `A`.
    fn rebuild_working(&mut self, h: &Hierarchy, k: usize) {
        let l = &h.levels[k];
        let (qr, list) = (&mut self.factors.constraints, &mut self.scratch.row_list);
        list.clear();
        for i in 0..l.m {
            let gr = self.layout.level_start[k] + i;
            if let RowStatus::Working(_) = self.rows.status[gr] {
                qr.w_ids[list.len()] = gr;
                qr.w_norms[list.len()] = self.rows.norm[gr];
                list.push(i);
            }
        }
        qr.w_rebuild(&l.a, list, &mut self.factors.level);
    }

    /// Step of the regularization stage: `min ‖S(x + Z z − x_ref)‖²`.
    #[inline(never)]
    fn reg_step(&mut self, h: &Hierarchy) {
        let n = self.layout.n;
        let qr = &self.factors.constraints;
        let nz = qr.nz();
        self.step.clear();
        if nz == 0 {
            return;
        }
        let s = &mut self.scratch;
        // e = x_ref − x (weighted)
        for j in 0..n {
            let r = h.reg.x_ref.as_ref().map(|r| r[j]).unwrap_or(0.0);
            let w = h.reg.weights.as_ref().map(|w| w[j]).unwrap_or(1.0);
            s.gradient[j] = w * (r - self.sol.x[j]);
        }
        kernels::gemv_t(qr.z(), n, nz, &s.gradient, &mut s.coords[..nz]);
        if let Some(w) = &h.reg.weights {
            // H = Zᵀ W Z
            let hb = &mut s.reduced_hessian[..nz * nz];
            for a in 0..nz {
                let za = qr.qcol(qr.c_rank + a);
                for b in a..nz {
                    let zb = qr.qcol(qr.c_rank + b);
                    let mut sum = 0.0;
                    for i in 0..n {
                        sum += za[i] * w[i] * zb[i];
                    }
                    hb[a * nz + b] = sum;
                    hb[b * nz + a] = sum;
                }
            }
            if !cholesky_solve(hb, nz, &mut s.coords[..nz]) {
                s.coords[..nz].iter_mut().for_each(|v| *v = 0.0);
            }
        }
        self.step.set_in_z(qr, &s.coords[..nz], n);
    }
}
