//! Herdt's velocity-driven MPC (Appendix B, used in §4.4) as a two-level hierarchy (3.35) for
//! osid-hqp ([`osid_hqp::DualActiveSet`] on the factored objective, the default;
//! [`osid_hqp::ActiveSetSolver`] on the stacked one):
//!
//! * level 0 ([`Mpc::CONSTRAINTS`]): the ZMP in its support polygon at every sample (the
//!   single-support ZMP constraints of Appendix B, each sole's rectangle rotated by its
//!   pre-computed yaw, or the hull of both soles) and every footstep within reach of the
//!   previous one (a rotated rectangle in that foot's frame);
//! * level 1 ([`Mpc::OBJECTIVE`]): Herdt's cost
//!   `α‖J‖² + β‖Ċ − Ċ_ref‖² + γ‖Z − Z_ref‖²` as the rows `√α I`, `√β (P_vs ĉ + P_vu J)`,
//!   `√γ (P_zs ĉ + P_zu J − U_c X^{fc} − U X^f)`, per axis;
//! * the regularization `min ‖U − U_ref‖²` fixes the footsteps that no sample refers to (they
//!   land at the horizon's end or beyond) at their nominal placement.
//!
//! Variables `U = (J_x[N], J_y[N], X^f[M], Y^f[M])`; the shape is fixed (`M` = the most
//! footsteps that can land in the horizon; unused slots are unconstrained and regularized),
//! so the solver's workspace, and its warm start, persist over the whole walk.
use crate::error::WalkingError;
use crate::lip::Predictions;
use crate::objective::FactoredCost;
use crate::params::{Timing, WalkingParams};
use crate::polygon::MAX_EDGES;
use crate::schedule::{Foot, Horizon, SlotUse, Support};
use crate::types::Side;
use osid_hqp::{ActiveRow, ActiveSet, ActiveSetSolver, DualActiveSet, Hierarchy, Options, Status};
use std::ops::Range;

/// How level 1 holds Herdt's cost, and which osid-hqp solver takes the QP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObjectiveForm {
    /// The `6N` rows `√α I`, `√β (velocity)`, `√γ (ZMP)`, per axis, solved by the lexicographic
    /// active-set solver ([`ActiveSetSolver`]).
    Stacked,
    /// Their Cholesky factor: `2(N + M)` upper-triangular rows with the same minimizer
    /// ([`crate::objective`]), solved by osid-hqp's dual active-set path ([`DualActiveSet`],
    /// Goldfarb–Idnani on that factor), warm-started from the last active set; the active-set
    /// solver takes over (cold) if the dual path fails. The default.
    #[default]
    Factored,
}

/// How each period's solve starts (measured in `tests/warm_start.rs`, see the README).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WarmStart {
    /// From scratch (a fresh active set and `x = 0`).
    Cold,
    /// The solver's own warm start: the last solution and active set, unshifted.
    Unshifted,
    /// The last solution and active set shifted by one sample (and by one footstep after a
    /// landing), so that each variable and row means what it meant in the last period (the
    /// default: the fewest iterations, and the lowest maximum, measured).
    #[default]
    Shifted,
}

/// The MPC's quadratic program, its solver and its last solution.
#[derive(Debug, Clone)]
pub struct Mpc {
    n: usize,
    m: usize,
    pred: Predictions,
    /// Half-sizes of the ZMP rectangle (sole minus margin).
    half: [f64; 2],
    reach: Reach,
    sqrt_w: [f64; 3],
    h: Hierarchy,
    solver: ActiveSetSolver,
    dual: DualActiveSet,
    /// The last solve was the dual path's.
    dual_used: bool,
    mode: WarmStart,
    form: ObjectiveForm,
    factored: FactoredCost,
    x: Vec<f64>,
    x_start: Vec<f64>,
    x_ref: Vec<f64>,
    warm: ActiveSet,
    solved: bool,
    iterations: usize,
    fallbacks: usize,
}

/// Level-0 slack norm above which a warm-started solve is repeated cold.
const LEVEL0_TOL: f64 = 1e-9;

#[derive(Debug, Clone, Copy)]
struct Reach {
    forward: f64,
    backward: f64,
    min_width: f64,
    max_width: f64,
}

fn zero_row(row: &mut [f64]) {
    row.iter_mut().for_each(|v| *v = 0.0);
}

/// One ZMP row of sample `i`: `e · (P_zs ĉ + P_zu J − f)` with `f` a slot's footstep (or
/// nothing), over `n` samples and `m` slots; returns `e · P_zs ĉ`, which the caller moves to the
/// bounds.
fn zmp_row(pred: &Predictions, (n, m): (usize, usize), row: &mut [f64], i: usize, e: [f64; 2], slot: Option<usize>, state: &[[f64; 3]; 2]) -> f64 {
    zero_row(row);
    let u = &pred.zmp.u_row(i, n)[..=i];
    for axis in 0..2 {
        row[axis * n..axis * n + i + 1].iter_mut().zip(u).for_each(|(r, v)| *r = e[axis] * v);
        if let Some(j) = slot {
            row[2 * n + axis * m + j] = -e[axis];
        }
    }
    e[0] * pred.zmp.free(i, state[0]) + e[1] * pred.zmp.free(i, state[1])
}

impl Mpc {
    /// Level index of the inequalities.
    pub const CONSTRAINTS: usize = 0;
    /// Level index of the weighted least-squares objective.
    pub const OBJECTIVE: usize = 1;
    /// Rows of level 0 per sample (the most edges of a support polygon).
    pub const ZMP_ROWS_PER_SAMPLE: usize = MAX_EDGES;

    pub(crate) fn new(p: &WalkingParams, t: &Timing, form: ObjectiveForm) -> Mpc {
        let n = t.horizon;
        let m = t.max_footsteps();
        let nv = 2 * n + 2 * m;
        let objective_rows = match form {
            ObjectiveForm::Stacked => 6 * n,
            ObjectiveForm::Factored => 2 * (n + m),
        };
        let rows = [n * MAX_EDGES + 2 * m, objective_rows];
        let mut h = Hierarchy::new(nv);
        h.reshape_zeroed(nv, &rows, |k| ["constraints", "objective"][k].to_string());
        let _ = h.set_regularization(Some(&vec![0.0; nv]), None);
        let solver = ActiveSetSolver::new(&h, Options::default());
        let dual = DualActiveSet::new(&h, Options::default());
        let pred = Predictions::new(n, t.period, p.com_height / p.gravity);
        let weights = [p.weight_jerk, p.weight_velocity, p.weight_zmp];
        let warm = ActiveSet { levels: rows.iter().map(|&r| Vec::with_capacity(r)).collect(), bounds: Vec::new() };
        let mut mpc = Mpc {
            n,
            m,
            factored: FactoredCost::new(&pred, m, weights),
            pred,
            half: [p.foot_length / 2.0 - p.zmp_margin, p.foot_width / 2.0 - p.zmp_margin],
            reach: Reach { forward: p.step_max_forward, backward: p.step_max_backward, min_width: p.step_min_width, max_width: p.step_max_width },
            sqrt_w: [p.weight_jerk.sqrt(), p.weight_velocity.sqrt(), p.weight_zmp.sqrt()],
            h,
            solver,
            dual,
            dual_used: false,
            mode: WarmStart::default(),
            form,
            x: vec![0.0; nv],
            x_start: vec![0.0; nv],
            x_ref: vec![0.0; nv],
            warm,
            solved: false,
            iterations: 0,
            fallbacks: 0,
        };
        if form == ObjectiveForm::Stacked {
            mpc.write_constant_rows();
        }
        mpc
    }

    /// Samples `N`.
    pub fn samples(&self) -> usize {
        self.n
    }
    /// Footstep slots `M`.
    pub fn max_footsteps(&self) -> usize {
        self.m
    }
    /// Number of variables `2N + 2M`.
    pub fn num_variables(&self) -> usize {
        2 * self.n + 2 * self.m
    }
    /// The jerks of axis `axis` (0 = x, 1 = y) in `U`.
    pub fn jerks(&self, axis: usize) -> Range<usize> {
        axis * self.n..(axis + 1) * self.n
    }
    /// The footstep coordinates of axis `axis` in `U`.
    pub fn footsteps(&self, axis: usize) -> Range<usize> {
        2 * self.n + axis * self.m..2 * self.n + (axis + 1) * self.m
    }
    /// Level-0 rows of sample `i` (0-based: the sample `k + 1 + i`).
    pub fn zmp_rows(&self, i: usize) -> Range<usize> {
        i * MAX_EDGES..(i + 1) * MAX_EDGES
    }
    /// Level-0 rows of footstep slot `j` (forward, lateral).
    pub fn reach_rows(&self, j: usize) -> Range<usize> {
        let b = self.n * MAX_EDGES + 2 * j;
        b..b + 2
    }
    /// The QP as a hierarchy (level 0 constraints, level 1 objective, the regularization).
    pub fn hierarchy(&self) -> &Hierarchy {
        &self.h
    }
    /// The last solution `U`.
    pub fn solution(&self) -> &[f64] {
        &self.x
    }
    /// The last solve's solution (the dual path's or the active-set solver's: active sets,
    /// multipliers, iterations).
    pub fn hqp_solution(&self) -> &osid_hqp::Solution {
        if self.dual_used { self.dual.solution() } else { self.solver.solution() }
    }
    /// Active-set iterations of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }
    /// Solves repeated cold (since construction): warm-started ones that ended with a level-0
    /// slack, and dual-path solves that failed (then the active-set solver's).
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }
    /// How level 1 holds the cost.
    pub fn objective_form(&self) -> ObjectiveForm {
        self.form
    }
    /// How the solves start (default [`WarmStart::Shifted`]).
    pub fn warm_start(&self) -> WarmStart {
        self.mode
    }
    pub(crate) fn set_warm_start(&mut self, mode: WarmStart) {
        self.mode = mode;
    }
    /// The MPC's prediction matrices.
    pub fn predictions(&self) -> &Predictions {
        &self.pred
    }

    /// The rows that never change: `√α I` on the jerks and `√β P_vu` (level 1).
    fn write_constant_rows(&mut self) {
        let (n, [wj, wv, _]) = (self.n, self.sqrt_w);
        let mut l = self.h.level_mut(Self::OBJECTIVE).expect("level 1 exists");
        for i in 0..2 * n {
            l.row_mut(i)[i] = wj;
        }
        for axis in 0..2 {
            for i in 0..n {
                let u = self.pred.vel.u_row(i, n);
                let row = l.row_mut(2 * n + axis * n + i);
                row[axis * n..axis * n + i + 1].iter_mut().zip(&u[..=i]).for_each(|(r, v)| *r = wv * v);
            }
        }
    }

    /// Writes the QP for `hz` and solves it (warm-started per [`WarmStart`]).
    pub(crate) fn solve(&mut self, hz: &Horizon) -> Result<(), WalkingError> {
        self.write_zmp_constraints(hz)?;
        self.write_reach_constraints(hz)?;
        self.write_objective(hz)?;
        self.write_regularization(hz)?;
        if self.solved && self.mode == WarmStart::Shifted {
            self.shift_warm_start(hz);
        }
        let warm = self.solved && self.mode != WarmStart::Cold;
        let mut iterations = self.solve_once(warm)?;
        if warm && self.hqp_solution().slack_norms[Self::CONSTRAINTS] > LEVEL0_TOL {
            // level 0 is always feasible (every sample's ZMP is set by the jerk before it and
            // every polygon and reach box is non-empty), so a slack means the warm start went
            // wrong: solve again from scratch (seen only on a diverging walk, with level-1
            // residuals of 1e5 and more; never in the tests' walks)
            self.fallbacks += 1;
            iterations += self.solve_once(false)?;
        }
        let sol = if self.dual_used { self.dual.solution() } else { self.solver.solution() };
        if sol.status != Status::Optimal {
            return Err(WalkingError::Solver(format!("{:?} after {} iterations", sol.status, sol.iterations)));
        }
        self.x.copy_from_slice(&sol.x);
        self.iterations = iterations;
        self.solved = true;
        Ok(())
    }

    /// One solve, warm-started per [`WarmStart`] or cold; its iterations.
    fn solve_once(&mut self, warm: bool) -> Result<usize, WalkingError> {
        if self.form == ObjectiveForm::Factored {
            match self.solve_dual(warm) {
                Some(iterations) => return Ok(iterations),
                None => {
                    self.fallbacks += 1;
                    return self.solve_active_set(false);
                }
            }
        }
        self.solve_active_set(warm)
    }

    /// The dual path's solve ([`ObjectiveForm::Factored`]); `None` if it failed (level 0
    /// infeasible, or not optimal).
    fn solve_dual(&mut self, warm: bool) -> Option<usize> {
        match (warm, self.mode) {
            (true, WarmStart::Shifted) => self.dual.set_warm_start(&self.warm),
            (true, _) => {}
            (false, _) => self.dual.reset_warm_start(),
        }
        self.dual_used = true;
        let sol = self.dual.solve(&self.h).ok()?;
        (sol.status == Status::Optimal).then_some(sol.iterations)
    }

    /// The active-set solver's solve.
    fn solve_active_set(&mut self, warm: bool) -> Result<usize, WalkingError> {
        self.dual_used = false;
        let sol = match (warm, self.mode) {
            (true, WarmStart::Shifted) => {
                self.solver.set_warm_start(&self.warm, Some(&self.x_start));
                self.solver.solve(&self.h)?
            }
            (true, _) => self.solver.solve(&self.h)?,
            (false, _) => {
                self.solver.reset_warm_start();
                self.solver.solve(&self.h)?
            }
        };
        Ok(sol.iterations)
    }

    /// Level 0, the ZMP rows of every sample: a rotated rectangle as two two-sided rows, a hull
    /// as one-sided rows; the remaining rows of the sample are free (zero, unbounded).
    fn write_zmp_constraints(&mut self, hz: &Horizon) -> Result<(), WalkingError> {
        let (nm, half, pred) = ((self.n, self.m), self.half, &self.pred);
        let mut l = self.h.level_mut(Self::CONSTRAINTS)?;
        for i in 0..self.n {
            let base = i * MAX_EDGES;
            let mut used = 0;
            match hz.support[i] {
                Support::Foot { foot, yaw } => {
                    let (s, c) = yaw.sin_cos();
                    let (slot, center) = match foot {
                        Foot::Fixed(at) => (None, at),
                        Foot::Slot(j) => (Some(j), [0.0; 2]),
                    };
                    for (r, (e, half)) in [([c, s], half[0]), ([-s, c], half[1])].into_iter().enumerate() {
                        let free = zmp_row(pred, nm, l.row_mut(base + r), i, e, slot, &hz.state);
                        let mid = e[0] * center[0] + e[1] * center[1] - free;
                        let (lo, hi) = l.bounds_mut();
                        (lo[base + r], hi[base + r]) = (mid - half, mid + half);
                    }
                    used = 2;
                }
                Support::Hull { poly, .. } => {
                    for (r, edge) in hz.hulls[poly].edges().iter().enumerate() {
                        let free = zmp_row(pred, nm, l.row_mut(base + r), i, [edge[0], edge[1]], None, &hz.state);
                        let (lo, hi) = l.bounds_mut();
                        (lo[base + r], hi[base + r]) = (f64::NEG_INFINITY, edge[2] - free);
                        used += 1;
                    }
                }
            }
            for r in used..MAX_EDGES {
                zero_row(l.row_mut(base + r));
                let (lo, hi) = l.bounds_mut();
                (lo[base + r], hi[base + r]) = (f64::NEG_INFINITY, f64::INFINITY);
            }
        }
        Ok(())
    }

    /// Level 0, reachability of each slot from the previous footstep, in that foot's frame:
    /// forward in `[−step_max_backward, step_max_forward]`, lateral in
    /// `±[step_min_width, step_max_width]` on the slot's side (no leg crossing).
    fn write_reach_constraints(&mut self, hz: &Horizon) -> Result<(), WalkingError> {
        let (n, m, reach) = (self.n, self.m, self.reach);
        let mut l = self.h.level_mut(Self::CONSTRAINTS)?;
        for j in 0..m {
            let base = n * MAX_EDGES + 2 * j;
            let (fx, fy) = (2 * n + j, 2 * n + m + j);
            for r in 0..2 {
                zero_row(l.row_mut(base + r));
            }
            let bounds: [(f64, f64); 2] = match hz.slots[j] {
                SlotUse::Free => [(f64::NEG_INFINITY, f64::INFINITY); 2],
                SlotUse::Pinned => {
                    l.row_mut(base)[fx] = 1.0;
                    l.row_mut(base + 1)[fy] = 1.0;
                    let g = hz.slot_guess[j];
                    [(g[0], g[0]), (g[1], g[1])]
                }
                SlotUse::Reach { prev, prev_yaw, side } => {
                    let (s, c) = prev_yaw.sin_cos();
                    let lateral = match side {
                        Side::Left => (reach.min_width, reach.max_width),
                        Side::Right => (-reach.max_width, -reach.min_width),
                    };
                    let mut offset = [0.0; 2];
                    for (r, e) in [[c, s], [-s, c]].into_iter().enumerate() {
                        let row = l.row_mut(base + r);
                        (row[fx], row[fy]) = (e[0], e[1]);
                        match prev {
                            Foot::Slot(p) => (row[2 * n + p], row[2 * n + m + p]) = (-e[0], -e[1]),
                            Foot::Fixed(at) => offset[r] = e[0] * at[0] + e[1] * at[1],
                        }
                    }
                    [(offset[0] - reach.backward, offset[0] + reach.forward), (offset[1] + lateral.0, offset[1] + lateral.1)]
                }
            };
            let (lo, hi) = l.bounds_mut();
            for r in 0..2 {
                (lo[base + r], hi[base + r]) = bounds[r];
            }
        }
        Ok(())
    }

    /// Level 1 in the chosen [`ObjectiveForm`].
    fn write_objective(&mut self, hz: &Horizon) -> Result<(), WalkingError> {
        match self.form {
            ObjectiveForm::Stacked => self.write_stacked_objective(hz),
            ObjectiveForm::Factored => {
                let mut l = self.h.level_mut(Self::OBJECTIVE)?;
                self.factored.write(&mut l, hz, &self.pred);
                Ok(())
            }
        }
    }

    /// Level 1 stacked: the targets of the velocity rows and the ZMP rows (with their footstep
    /// columns, `U_c X^{fc} + U X^f` of Appendix B).
    fn write_stacked_objective(&mut self, hz: &Horizon) -> Result<(), WalkingError> {
        let (n, m, [_, wv, wz]) = (self.n, self.m, self.sqrt_w);
        let wz = wz * hz.zmp_gain;
        let mut l = self.h.level_mut(Self::OBJECTIVE)?;
        for axis in 0..2 {
            for i in 0..n {
                let r = 2 * n + axis * n + i;
                let target = wv * (hz.vref[i][axis] - self.pred.vel.free(i, hz.state[axis]));
                let (lo, hi) = l.bounds_mut();
                (lo[r], hi[r]) = (target, target);
                let r = 4 * n + axis * n + i;
                let row = l.row_mut(r);
                let u = &self.pred.zmp.u_row(i, n)[..=i];
                row[axis * n..axis * n + i + 1].iter_mut().zip(u).for_each(|(x, v)| *x = wz * v);
                row[2 * n + axis * m..2 * n + (axis + 1) * m].iter_mut().for_each(|v| *v = 0.0);
                let zref = match hz.support[i] {
                    Support::Foot { foot: Foot::Slot(j), .. } => {
                        row[2 * n + axis * m + j] = -wz;
                        0.0
                    }
                    Support::Foot { foot: Foot::Fixed(at), .. } => at[axis],
                    Support::Hull { zref, .. } => zref[axis],
                };
                let target = wz * (zref - self.pred.zmp.free(i, hz.state[axis]));
                let (lo, hi) = l.bounds_mut();
                (lo[r], hi[r]) = (target, target);
            }
        }
        Ok(())
    }

    /// The regularization target: zero jerks, the slots' nominal placements.
    fn write_regularization(&mut self, hz: &Horizon) -> Result<(), WalkingError> {
        let (n, m) = (self.n, self.m);
        for j in 0..m {
            self.x_ref[2 * n + j] = hz.slot_guess[j][0];
            self.x_ref[2 * n + m + j] = hz.slot_guess[j][1];
        }
        self.h.set_regularization(Some(&self.x_ref), None)?;
        Ok(())
    }

    /// The last solution and active set moved one sample earlier (the last jerk repeated), and
    /// one footstep earlier after a landing (the last slot at its guess).
    fn shift_warm_start(&mut self, hz: &Horizon) {
        let (n, m) = (self.n, self.m);
        for axis in 0..2 {
            let (x, xs) = (&self.x[axis * n..(axis + 1) * n], &mut self.x_start[axis * n..(axis + 1) * n]);
            xs[..n - 1].copy_from_slice(&x[1..]);
            xs[n - 1] = x[n - 1];
            let base = 2 * n + axis * m;
            let shift = usize::from(hz.shift_slots);
            for j in 0..m {
                self.x_start[base + j] = if j + shift < m { self.x[base + j + shift] } else { hz.slot_guess[j][axis] };
            }
        }
        let active = if self.dual_used { &self.dual.solution().active } else { &self.solver.solution().active };
        let zmp_rows = n * MAX_EDGES;
        let slot_shift = if hz.shift_slots { 2 } else { 0 };
        let w0 = &mut self.warm.levels[0];
        w0.clear();
        for r in &active[0] {
            let row = if r.row < zmp_rows { r.row.checked_sub(MAX_EDGES) } else { r.row.checked_sub(slot_shift).filter(|&x| x >= zmp_rows) };
            if let Some(row) = row {
                w0.push(ActiveRow { row, bound: r.bound });
            }
        }
        self.warm.levels[1].clear();
        self.warm.levels[1].extend_from_slice(&active[1]);
    }
}
