//! Dedicated dense path for a two-level hierarchy (3.35) whose level 1 is a strictly convex
//! least-squares objective given by its triangular factor: the dual active-set method of
//! Goldfarb and Idnani (Math. Programming 27, 1983) on that factor.
//!
//! The problem, for a hierarchy of two levels and no hard bounds:
//! level 0 `lo ≤ A₀ x ≤ hi` (inequalities, equalities or free rows), level 1 `A₁ x = b₁` whose
//! rows, in order, are upper triangular after a permutation of the columns (row `i` is zero on
//! the diagonal columns of the rows before it), or free (a zero row with infinite bounds). A
//! free row stands for one column that no level-1 row touches; that column takes the
//! regularization's term `w_c (x_c − x_ref,c)²` (the final stage of (3.36)) in its place. So
//! the objective `½‖R x − y‖²` has a square, nonsingular triangular factor `R`, and the solve is
//! the strictly convex QP `min ½‖R x − y‖²` subject to level 0. When level 0 is feasible this is
//! the lexicographic solution (3.36) whenever the regularized columns' rows of level 0 do not
//! bind the others (else it is the QP in which the regularization weighs with level 1).
//!
//! The method keeps `J = R⁻¹ Q` (`x`-space columns) and the upper triangular `R_A` with
//! `Jᵀ N_A = [R_A; 0]` for the active normals `N_A`: the iterate `x` minimizes the objective
//! with the active rows held as equalities and their multipliers `u ≥ 0` (dual feasible); the
//! most violated row enters (its multiplier grows from zero along the dual step while `x` moves
//! along the primal step), an active row whose multiplier reaches zero on the way leaves. The
//! first iterate is the unconstrained minimizer `R⁻¹ y`. A warm start adds the previous active
//! rows as equalities, then drops the wrong-signed multipliers one by one (each drop moves `x`
//! to the minimizer without that row), so that the method starts dual feasible, usually at or
//! next to the optimum.
//!
//! Phases, one module each: `factor` (the objective's factor, its inverse and the
//! unconstrained minimizer), `basis` (the updates of `J` and `R_A` as a row enters or leaves),
//! this file (the warm start, the iteration, the solution).
mod basis;
mod factor;

use crate::active_set::{ActiveRow, ActiveSet, BoundSide, Options, Solution, Status};
use crate::compare::row_slack;
use crate::error::HqpError;
use crate::hcod::fit;
use crate::hierarchy::Hierarchy;
use crate::kernels::{self, norm};

/// An active row of level 0: its index and the bound it holds.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Act {
    row: usize,
    side: BoundSide,
}

/// The dual active-set solver with its workspace (allocated once per shape).
#[derive(Debug, Clone)]
pub struct DualActiveSet {
    opts: Options,
    n: usize,
    m0: usize,
    m1: usize,
    obj: factor::Objective,
    basis: basis::Basis,
    /// Whether each level-0 row is active.
    is_active: Vec<bool>,
    x: Vec<f64>,
    /// The entering row's normal, its `Jᵀ n`, the primal step `z` and the dual step `r`.
    np: Vec<f64>,
    d: Vec<f64>,
    z: Vec<f64>,
    r: Vec<f64>,
    /// The warm start: the previous solution's active rows.
    warm: Vec<Act>,
    warm_available: bool,
    iterations: usize,
    sol: Solution,
}

/// What the step towards an entering row ended with.
enum Entry {
    /// The row is active.
    Added,
    /// An active row left (its multiplier reached zero); the entering row is tried again.
    Dropped,
    /// No primal or dual step exists: level 0 is infeasible.
    Infeasible,
}

impl DualActiveSet {
    /// Allocates the workspace for the shape of `h` (checked at each solve). Of the options,
    /// `tol_feas` (violation), `tol_rank` (a row dependent on the active ones),
    /// `max_iterations` and `warm_start` apply.
    pub fn new(h: &Hierarchy, opts: Options) -> Self {
        let mut s = DualActiveSet {
            opts,
            n: 0,
            m0: 0,
            m1: 0,
            obj: factor::Objective::default(),
            basis: basis::Basis::default(),
            is_active: Vec::new(),
            x: Vec::new(),
            np: Vec::new(),
            d: Vec::new(),
            z: Vec::new(),
            r: Vec::new(),
            warm: Vec::new(),
            warm_available: false,
            iterations: 0,
            sol: Solution::default(),
        };
        s.reshape(h);
        s
    }

    fn reshape(&mut self, h: &Hierarchy) {
        let n = h.n;
        self.n = n;
        self.m0 = h.levels.first().map_or(0, |l| l.m);
        self.m1 = h.levels.get(1).map_or(0, |l| l.m);
        self.obj.refit(n);
        self.basis.refit(n);
        fit(&mut self.is_active, self.m0, false);
        for v in [&mut self.x, &mut self.np, &mut self.d, &mut self.z, &mut self.r] {
            fit(v, n, 0.0);
        }
        self.warm.clear();
        self.warm.reserve(n);
        self.warm_available = false;
        self.sol.reshape(h);
    }

    /// The options.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// The last solution (also returned by [`solve`](Self::solve)).
    pub fn solution(&self) -> &Solution {
        &self.sol
    }

    /// Forgets the previous active set (the next solve starts from the unconstrained minimizer).
    pub fn reset_warm_start(&mut self) {
        self.warm.clear();
        self.warm_available = false;
    }

    /// Sets the warm start's active rows of level 0 (e.g. the last solution's, shifted by the
    /// caller); rows out of range, free or at an infinite bound are ignored at the solve.
    pub fn set_warm_start(&mut self, active: &ActiveSet) {
        self.warm.clear();
        if let Some(rows) = active.levels.first() {
            let take = rows.iter().filter(|r| r.row < self.m0).take(self.n);
            self.warm.extend(take.map(|r| Act { row: r.row, side: r.bound }));
        }
        self.warm_available = true;
    }

    /// Solves `h`: the QP of the module doc. Errors: `h` is not of the supported shape
    /// ([`HqpError::Unsupported`]) or level 0 is infeasible ([`HqpError::Infeasible`]).
    pub fn solve(&mut self, h: &Hierarchy) -> Result<&Solution, HqpError> {
        h.validate()?;
        if h.levels.len() != 2 || h.bounds.is_some() {
            return Err(HqpError::Unsupported { what: "the dual solver takes two levels and no hard bounds" });
        }
        if !h.same_shape(self.n, &[self.m0, self.m1], false) {
            self.reshape(h);
        }
        self.obj.factor(h)?;
        self.obj.minimizer(&mut self.x);
        self.basis.reset(self.obj.inverse());
        self.is_active.iter_mut().for_each(|a| *a = false);
        self.iterations = 0;
        self.add_equalities(h);
        if self.opts.warm_start && self.warm_available {
            self.add_warm(h);
        }
        let status = self.iterate(h)?;
        self.finish(h, status);
        Ok(&self.sol)
    }

    /// Row `i` of level 0 is not zero.
    fn nonzero(h: &Hierarchy, i: usize) -> bool {
        h.levels[0].row(i).iter().any(|&v| v != 0.0)
    }

    /// `n_p` of row `act` (`a` at a lower bound or an equality, `−a` at an upper bound) and its
    /// right-hand side `b_p`; `n_pᵀ x ≥ b_p` is the row's constraint.
    fn normal(&mut self, h: &Hierarchy, act: Act) -> f64 {
        let l = &h.levels[0];
        let a = l.row(act.row);
        match act.side {
            BoundSide::Upper => {
                self.np.iter_mut().zip(a).for_each(|(p, v)| *p = -v);
                -l.hi[act.row]
            }
            _ => {
                self.np.copy_from_slice(a);
                l.lo[act.row]
            }
        }
    }

    /// Level 0's equality rows enter first (never to leave); a row dependent on those before
    /// it is left to the iteration (as two inequalities).
    fn add_equalities(&mut self, h: &Hierarchy) {
        for i in 0..self.m0 {
            let l = &h.levels[0];
            if l.lo[i] == l.hi[i] && Self::nonzero(h, i) {
                self.force(h, Act { row: i, side: BoundSide::Equal });
            }
        }
    }

    /// The warm start's rows enter as equalities; then the wrong-signed multipliers leave.
    fn add_warm(&mut self, h: &Hierarchy) {
        for w in 0..self.warm.len() {
            let act = self.warm[w];
            let l = &h.levels[0];
            let (lo, hi) = (l.lo[act.row], l.hi[act.row]);
            let finite = match act.side {
                BoundSide::Lower => lo.is_finite() && lo != hi,
                BoundSide::Upper => hi.is_finite() && lo != hi,
                BoundSide::Equal => false,
            };
            if finite && !self.is_active[act.row] && Self::nonzero(h, act.row) {
                self.force(h, act);
            }
        }
        while let Some(k) = self.most_negative_multiplier() {
            self.drop_moving(h, k);
        }
    }

    /// Row `act` enters as an equality: the full step onto it, whatever its sign (skipped when
    /// it depends on the active rows).
    fn force(&mut self, h: &Hierarchy, act: Act) {
        let b = self.normal(h, act);
        self.directions();
        let zn = kernels::dot(&self.z, &self.np);
        if !self.independent(zn) {
            return;
        }
        let t = (b - kernels::dot(&self.np, &self.x)) / zn;
        self.take_step(t, true);
        self.enter(act, t);
    }

    /// The position of the most negative inequality multiplier, if any.
    fn most_negative_multiplier(&self) -> Option<usize> {
        let (acts, u) = (self.basis.active(), self.basis.multipliers());
        let mut best = None;
        let mut worst = 0.0;
        for (k, a) in acts.iter().enumerate() {
            if a.side != BoundSide::Equal && u[k] < worst {
                worst = u[k];
                best = Some(k);
            }
        }
        best
    }

    /// Active row `k` leaves with its multiplier `u_k ≠ 0`: `x` moves to the minimizer without
    /// it (`x −= u_k z`, `u += u_k r` with the steps of its normal after the removal).
    fn drop_moving(&mut self, h: &Hierarchy, k: usize) {
        let act = self.basis.active()[k];
        let uk = self.basis.multipliers()[k];
        self.leave(k);
        self.normal(h, act);
        self.directions();
        kernels::axpy(-uk, &self.z, &mut self.x);
        self.basis.add_to_multipliers(uk, &self.r);
    }

    /// `d = Jᵀ n_p`, the primal step `z = J₂ d₂` and the dual step `r = R_A⁻¹ d₁`.
    fn directions(&mut self) {
        self.basis.directions(&self.np, &mut self.d, &mut self.z, &mut self.r);
    }

    /// `n_pᵀ z = ‖d₂‖²` is the entering row's own part: zero (relative to `‖n_p‖²`, in the
    /// objective's metric) when it depends on the active rows.
    fn independent(&self, zn: f64) -> bool {
        let dn = kernels::dot(&self.d, &self.d);
        zn > self.opts.tol_rank * self.opts.tol_rank * dn && zn > 0.0
    }

    /// `x += t z` (when `primal`), `u −= t r`.
    fn take_step(&mut self, t: f64, primal: bool) {
        if primal {
            kernels::axpy(t, &self.z, &mut self.x);
        }
        self.basis.add_to_multipliers(-t, &self.r);
    }

    fn enter(&mut self, act: Act, u: f64) {
        self.basis.add(&mut self.d, act, u);
        self.is_active[act.row] = true;
        self.iterations += 1;
    }

    fn leave(&mut self, k: usize) {
        let row = self.basis.active()[k].row;
        self.basis.remove(k);
        self.is_active[row] = false;
        self.iterations += 1;
    }

    /// The iteration: while a row is violated, the most violated one enters.
    fn iterate(&mut self, h: &Hierarchy) -> Result<Status, HqpError> {
        let cap = match self.opts.max_iterations {
            0 => 10 * (self.n + self.m0) + 100,
            m => m,
        };
        while let Some(act) = self.most_violated(h) {
            let mut u = 0.0;
            loop {
                if self.iterations >= cap {
                    return Ok(Status::IterationLimit);
                }
                match self.step_towards(h, act, &mut u) {
                    Entry::Added => break,
                    Entry::Dropped => {}
                    Entry::Infeasible => return Err(HqpError::Infeasible { level: 0, row: act.row }),
                }
            }
        }
        Ok(Status::Optimal)
    }

    /// The inactive row of level 0 with the largest violation (relative to `‖a‖`) beyond
    /// `tol_feas · (|b| + ‖a‖‖x‖)`, at the bound it violates (a row's norm is computed only
    /// when it is violated).
    fn most_violated(&self, h: &Hierarchy) -> Option<Act> {
        let l = &h.levels[0];
        let xn = norm(&self.x);
        let mut best = None;
        let mut worst = 0.0;
        for i in 0..self.m0 {
            let (lo, hi) = (l.lo[i], l.hi[i]);
            if self.is_active[i] || free(lo, hi) {
                continue;
            }
            let v = kernels::dot(l.row(i), &self.x);
            let (excess, side, b) = if v < lo { (lo - v, BoundSide::Lower, lo) } else if v > hi { (v - hi, BoundSide::Upper, hi) } else { continue };
            let an = norm(l.row(i));
            if excess > self.opts.tol_feas * (b.abs() + an * xn) && excess > worst * an {
                worst = excess / an;
                best = Some(Act { row: i, side });
            }
        }
        best
    }

    /// One step towards the violated row `act` (its multiplier `u` so far): the primal and
    /// dual steps, the step length (full: the row is reached; partial: an active multiplier
    /// reaches zero first), the step, and the change of the active set.
    fn step_towards(&mut self, h: &Hierarchy, act: Act, u: &mut f64) -> Entry {
        let b = self.normal(h, act);
        self.directions();
        let zn = kernels::dot(&self.z, &self.np);
        let full = if self.independent(zn) { Some((b - kernels::dot(&self.np, &self.x)) / zn) } else { None };
        let partial = self.blocking_multiplier();
        match (full, partial) {
            (None, None) => Entry::Infeasible,
            (Some(t2), p) if p.is_none_or(|(t1, _)| t2 <= t1) => {
                self.take_step(t2, true);
                *u += t2;
                self.enter(act, *u);
                Entry::Added
            }
            (full, Some((t1, k))) => {
                self.take_step(t1, full.is_some());
                *u += t1;
                self.leave(k);
                Entry::Dropped
            }
            (Some(_), None) => unreachable!(),
        }
    }

    /// The partial step `t₁ = min u_j / r_j` over the active inequalities with `r_j > 0`, and
    /// the position of the row that attains it.
    fn blocking_multiplier(&self) -> Option<(f64, usize)> {
        let (acts, u) = (self.basis.active(), self.basis.multipliers());
        let mut best: Option<(f64, usize)> = None;
        for (k, a) in acts.iter().enumerate() {
            let rk = self.r[k];
            if a.side == BoundSide::Equal || rk <= 0.0 {
                continue;
            }
            let t = u[k].max(0.0) / rk;
            if best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, k));
            }
        }
        best
    }

    /// The solution: `x`, each level's slacks, level 0's active rows and multipliers (with the
    /// sign of (3.36)'s KKT condition: `∇½‖Rx − y‖² = Σ μ_i a_i`, `μ ≥ 0` at a lower bound,
    /// `≤ 0` at an upper one), level 1's rows all active; the active set for the next solve.
    fn finish(&mut self, h: &Hierarchy, status: Status) {
        let n = self.n;
        self.sol.x.copy_from_slice(&self.x);
        for (k, l) in h.levels.iter().enumerate() {
            let mut s2 = 0.0;
            for i in 0..l.m {
                let w = if free(l.lo[i], l.hi[i]) { 0.0 } else { row_slack(kernels::dot(&l.a[i * n..(i + 1) * n], &self.x), l.lo[i], l.hi[i]) };
                self.sol.slacks[k][i] = w;
                s2 += w * w;
            }
            self.sol.slack_norms[k] = s2.sqrt();
            self.sol.multipliers[k].iter_mut().for_each(|v| *v = 0.0);
            self.sol.active[k].clear();
        }
        self.warm.clear();
        let (acts, u) = (self.basis.active(), self.basis.multipliers());
        for (k, a) in acts.iter().enumerate() {
            self.sol.active[0].push(ActiveRow { row: a.row, bound: a.side });
            self.sol.multipliers[0][a.row] = if a.side == BoundSide::Upper { -u[k] } else { u[k] };
            self.warm.push(*a);
        }
        let l1 = &h.levels[1];
        let rows = (0..l1.m).filter(|&i| l1.lo[i].is_finite());
        self.sol.active[1].extend(rows.map(|row| ActiveRow { row, bound: BoundSide::Equal }));
        self.warm_available = true;
        self.sol.iterations = self.iterations;
        self.sol.level_iterations.iter_mut().for_each(|v| *v = 0);
        self.sol.level_iterations[0] = self.iterations;
        self.sol.status = status;
    }
}

/// A row with no finite bound.
fn free(lo: f64, hi: f64) -> bool {
    lo == f64::NEG_INFINITY && hi == f64::INFINITY
}
