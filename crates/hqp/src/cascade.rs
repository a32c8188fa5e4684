//! Reference cascade (oracle): one Clarabel QP per level, then a final min-norm QP.
//!
//! Stage `k` solves, over `(x, w_k)`,
//! `min ‖w_k‖²  s.t.  lo_k ≤ A_k x + w_k ≤ hi_k`, hard bounds, and for every higher
//! level `j < k` each row held within a band `β` around its optimal slack ((3.35)
//! with the higher slacks fixed; holding them exactly makes the interior-point
//! method infeasible). The band is on the worsening side only, so the cascade can never
//! beat the exact optimum of a held level:
//! * violated below (`w* > 0`): `lo − w* − β ≤ a x ≤ lo − w*`;
//! * violated above (`w* < 0`): `hi − w* ≤ a x ≤ hi − w* + β`;
//! * satisfied equality row (`lo = hi`, `w* = 0`): `lo − β ≤ a x ≤ hi + β`;
//! * satisfied inequality (`lo < hi`, `w* = 0`): held exactly, `lo ≤ a x ≤ hi`.
//!
//! `β = band_rel · (‖a‖·(1 + ‖x_{k−1}‖) + |finite bounds|)`, `band_rel = 1e-9` by default.
//! `w_j*` is the slack implied by the stage-`j` solution, `clip(A_j x, lo, hi) − A_j x`.
//! The final stage minimizes `‖x − x_ref‖²_W` with every level held in its band.
use crate::active_set::{Solution, Status};
use crate::compare::{level_slack, norm, row_slack};
use crate::error::HqpError;
use crate::hierarchy::Hierarchy;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Options of the cascade.
#[derive(Debug, Clone, Copy)]
pub struct CascadeOptions {
    /// Relative band around the optimal slack of higher levels. Default `1e-9`.
    pub band_rel: f64,
    /// Clarabel tolerances (`tol_gap_abs`, `tol_gap_rel`, `tol_feas`). Default `1e-10`.
    pub tol: f64,
    /// Clarabel iteration cap. Default 200.
    pub max_iter: u32,
    /// When a stage fails, the cascade is retried with the band multiplied by 100 and
    /// the Clarabel tolerance by 10, up to this many times; the result is then reported
    /// as [`Status::Inaccurate`]. With [`robust`](Self::robust), a same-band attempt
    /// comes first (see there). Default 2.
    pub retries: u32,
    /// Weight `ε` of a proximal term `ε‖x − x_c‖²` added to the level stages (not the
    /// final one) to keep the KKT system nonsingular in the directions no row touches
    /// (relative, `ε·s_k²` with `s_k` the level's largest row norm, when
    /// [`robust`](Self::robust)). Default `1e-10`.
    pub x_prox: f64,
    /// Proximal passes per level stage when [`robust`](Self::robust) (≥ 1): each pass
    /// is re-centred at the previous pass's `x` (`x_c = 0` first), a proximal-point
    /// iteration, so the term's bias on the level's slack decays instead of staying
    /// `O(ε)`. Default 1.
    pub prox_passes: u32,
    /// Robust variant (the oracle of the long tests; about 3–4× the time on hierarchies
    /// where Clarabel struggles, so off by default): every QP row scaled to unit norm,
    /// `x_prox` relative to the level's row scale, and when a stage fails the whole
    /// cascade is first retried at the **same** band and tolerance with
    /// `ε = max(x_prox, 1e-8)` in 2 passes — still [`Status::Optimal`] if every stage
    /// is `Solved` (the band, which makes the cascade a valid oracle, is unchanged) —
    /// before the band-widened retries (also with that term). On the long test's 1,000
    /// big hierarchies this takes the share checked at the tightest band from 10 % to
    /// 37 %. Default `false`; see [`CascadeOptions::robust`].
    pub robust: bool,
}

impl CascadeOptions {
    /// The default options with [`robust`](Self::robust) set.
    pub fn robust() -> Self {
        CascadeOptions { robust: true, ..Default::default() }
    }
}

impl Default for CascadeOptions {
    fn default() -> Self {
        CascadeOptions { band_rel: 1e-9, tol: 1e-10, max_iter: 200, retries: 2, x_prox: 1e-10, prox_passes: 1, robust: false }
    }
}

struct QpBuilder {
    nv: usize,
    /// scale every row to unit norm
    scale_rows: bool,
    eq_rows: Vec<(Vec<(usize, f64)>, f64)>,
    le_rows: Vec<(Vec<(usize, f64)>, f64)>,
}

impl QpBuilder {
    fn new(nv: usize, scale_rows: bool) -> Self {
        QpBuilder { nv, scale_rows, eq_rows: Vec::new(), le_rows: Vec::new() }
    }
    /// `lo ≤ coeffs·v ≤ hi` (`lo == hi` → equality; infinite sides skipped). With
    /// `scale_rows` the row is scaled to unit norm (same constraint; Clarabel's
    /// equilibration alone leaves the thin held bands of rows of very different norms
    /// badly conditioned).
    fn range(&mut self, coeffs: Vec<(usize, f64)>, lo: f64, hi: f64) {
        let nr = coeffs.iter().map(|c| c.1 * c.1).sum::<f64>().sqrt();
        let (coeffs, lo, hi) = if self.scale_rows && nr > 0.0 && nr.is_finite() {
            (coeffs.into_iter().map(|(j, v)| (j, v / nr)).collect(), lo / nr, hi / nr)
        } else {
            (coeffs, lo, hi)
        };
        if lo == hi {
            self.eq_rows.push((coeffs, lo));
            return;
        }
        if hi.is_finite() {
            self.le_rows.push((coeffs.clone(), hi));
        }
        if lo.is_finite() {
            self.le_rows.push((coeffs.into_iter().map(|(j, v)| (j, -v)).collect(), -lo));
        }
    }
    fn solve(&self, pdiag: &[f64], q: &[f64], opts: &CascadeOptions) -> (Vec<f64>, SolverStatus) {
        let nv = self.nv;
        let m = self.eq_rows.len() + self.le_rows.len();
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nv];
        let mut b = Vec::with_capacity(m);
        for (r, (c, bv)) in self.eq_rows.iter().chain(self.le_rows.iter()).enumerate() {
            for &(j, v) in c {
                if v != 0.0 {
                    cols[j].push((r, v));
                }
            }
            b.push(*bv);
        }
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for c in &cols {
            for &(r, v) in c {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, nv, colptr, rowval, nzval);
        let mut pc = vec![0usize];
        let mut pr = Vec::new();
        let mut pv = Vec::new();
        for (j, &d) in pdiag.iter().enumerate() {
            if d != 0.0 {
                pr.push(j);
                pv.push(d);
            }
            pc.push(pr.len());
        }
        let p = CscMatrix::new(nv, nv, pc, pr, pv);
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        if !self.eq_rows.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(self.eq_rows.len()));
        }
        if !self.le_rows.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(self.le_rows.len()));
        }
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(opts.tol)
            .tol_gap_rel(opts.tol)
            .tol_feas(opts.tol)
            .max_iter(opts.max_iter)
            .build()
            .unwrap();
        let mut s = match DefaultSolver::new(&p, q, &a, &b, &cones, settings) {
            Ok(s) => s,
            Err(_) => return (vec![0.0; nv], SolverStatus::NumericalError),
        };
        s.solve();
        (s.solution.x.clone(), s.solution.status)
    }
}

fn row_scale(a: &[f64], lo: f64, hi: f64, xn: f64) -> f64 {
    let mut b: f64 = 0.0;
    if lo.is_finite() {
        b = b.max(lo.abs());
    }
    if hi.is_finite() {
        b = b.max(hi.abs());
    }
    norm(a) * (1.0 + xn) + b
}

fn accept(st: SolverStatus, stage: usize, inexact: &mut bool) -> Result<(), HqpError> {
    match st {
        SolverStatus::Solved => Ok(()),
        SolverStatus::AlmostSolved => {
            *inexact = true;
            Ok(())
        }
        other => Err(HqpError::CascadeFailed { stage, status: format!("{other:?}") }),
    }
}

/// Adds hard bounds and the held rows of levels `< upto` (band around `w*`).
fn add_held(bld: &mut QpBuilder, h: &Hierarchy, upto: usize, wstar: &[Vec<f64>], xn: f64, band_rel: f64) {
    if let Some((lo, hi)) = &h.bounds {
        for j in 0..h.n {
            bld.range(vec![(j, 1.0)], lo[j], hi[j]);
        }
    }
    for k in 0..upto {
        let l = &h.levels[k];
        for i in 0..l.m {
            let (lo, hi) = (l.lo[i], l.hi[i]);
            if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                continue;
            }
            let a = l.row(i);
            let band = band_rel * row_scale(a, lo, hi, xn);
            let c: Vec<(usize, f64)> = a.iter().enumerate().map(|(j, &v)| (j, v)).collect();
            let w = wstar[k][i];
            // one-sided band on the *worsening* side: the cascade can only be worse than
            // the exact optimum at a held level, never better.
            let (l2, u2) = if w > 0.0 {
                (lo - w - band, lo - w)
            } else if w < 0.0 {
                (hi - w, hi - w + band)
            } else if lo == hi {
                (lo - band, hi + band)
            } else {
                (lo, hi)
            };
            bld.range(c, l2, u2);
        }
    }
}

/// Solves the hierarchy by the Clarabel cascade. `status` is `Inaccurate` when some
/// stage returned `AlmostSolved`; any other non-`Solved` stage is an error.
/// `iterations` is the total number of interior-point iterations is not tracked (0);
/// `active` lists rows whose implied slack is nonzero or which sit at a bound
/// (within `1e-7` relative).
pub fn solve(h: &Hierarchy, opts: &CascadeOptions) -> Result<Solution, HqpError> {
    h.validate()?;
    if !opts.robust {
        let mut o = *opts;
        let mut last = None;
        for attempt in 0..=opts.retries {
            match solve_once(h, &o) {
                Ok(mut s) => {
                    if attempt > 0 {
                        s.status = Status::Inaccurate;
                    }
                    return Ok(s);
                }
                Err(e) => last = Some(e),
            }
            o.band_rel *= 100.0;
            o.tol = (o.tol * 10.0).min(1e-6);
        }
        return Err(last.unwrap());
    }
    let mut last = match solve_once(h, opts) {
        Ok(s) => return Ok(s),
        Err(e) => e,
    };
    if opts.retries > 0 {
        // same band and tolerance (still a valid oracle), stronger proximal regularization
        // (a 1e-6 term, even with 4 passes, left slacks off by ~1e-5 relative at levels
        // with a flat objective, beyond the tests' slack check: not used)
        let o = CascadeOptions { x_prox: opts.x_prox.max(1e-8), prox_passes: opts.prox_passes.max(2), ..*opts };
        match solve_once(h, &o) {
            Ok(s) => return Ok(s),
            Err(e) => last = e,
        }
    }
    let mut o = CascadeOptions { x_prox: opts.x_prox.max(1e-8), prox_passes: opts.prox_passes.max(2), ..*opts };
    for _ in 0..opts.retries {
        o.band_rel *= 100.0;
        o.tol = (o.tol * 10.0).min(1e-6);
        match solve_once(h, &o) {
            Ok(mut s) => {
                s.status = Status::Inaccurate;
                return Ok(s);
            }
            Err(e) => last = e,
        }
    }
    Err(last)
}

/// One level stage: `passes` proximal passes with weight `eps` (the first must be
/// accepted; a failing re-centred pass keeps the previous one). Returns whether the
/// result is only `AlmostSolved`.
fn solve_stage(bld: &QpBuilder, n: usize, m: usize, eps: f64, passes: u32, k: usize, x: &mut [f64], opts: &CascadeOptions) -> Result<bool, HqpError> {
    let nv = n + m;
    let mut pd = vec![2.0 * eps; nv];
    for i in 0..m {
        pd[n + i] = 2.0;
    }
    let mut q = vec![0.0; nv];
    let mut stage_inexact = false;
    for pass in 0..passes.max(1) {
        let (sol, st) = bld.solve(&pd, &q, opts);
        if pass == 0 {
            accept(st, k, &mut stage_inexact)?;
        } else if st != SolverStatus::Solved {
            break;
        } else {
            stage_inexact = false;
        }
        x.copy_from_slice(&sol[..n]);
        for j in 0..n {
            q[j] = -2.0 * eps * x[j];
        }
    }
    Ok(stage_inexact)
}

fn solve_once(h: &Hierarchy, opts: &CascadeOptions) -> Result<Solution, HqpError> {
    let n = h.n;
    let p = h.levels.len();
    let mut wstar: Vec<Vec<f64>> = Vec::with_capacity(p);
    let mut x = vec![0.0; n];
    let mut inexact = false;
    for k in 0..p {
        let l = &h.levels[k];
        let nv = n + l.m;
        let mut bld = QpBuilder::new(nv, opts.robust);
        let xn = norm(&x);
        add_held(&mut bld, h, k, &wstar, xn, opts.band_rel);
        for i in 0..l.m {
            let mut c: Vec<(usize, f64)> = l.row(i).iter().enumerate().map(|(j, &v)| (j, v)).collect();
            c.push((n + i, 1.0));
            bld.range(c, l.lo[i], l.hi[i]);
        }
        // proximal term on x (relative to the level's row scale), re-centred each pass:
        // without it the KKT system is singular in the directions no row touches and
        // Clarabel reports NumericalError / InsufficientProgress on large n
        let amax = (0..l.m).map(|i| norm(l.row(i))).fold(0.0, f64::max);
        let scale2 = if opts.robust && amax > 0.0 && amax.is_finite() { amax * amax } else { 1.0 };
        let passes = if opts.robust { opts.prox_passes } else { 1 };
        let stage_inexact = solve_stage(&bld, n, l.m, opts.x_prox * scale2, passes, k, &mut x, opts)?;
        inexact |= stage_inexact;
        let mut w = vec![0.0; l.m];
        level_slack(h, k, &x, &mut w);
        wstar.push(w);
    }
    // final regularization
    let mut bld = QpBuilder::new(n, opts.robust);
    add_held(&mut bld, h, p, &wstar, norm(&x), opts.band_rel);
    let mut pd = vec![2.0; n];
    let mut q = vec![0.0; n];
    for j in 0..n {
        let w = h.reg.weights.as_ref().map(|w| w[j]).unwrap_or(1.0);
        let r = h.reg.x_ref.as_ref().map(|r| r[j]).unwrap_or(0.0);
        pd[j] = 2.0 * w;
        q[j] = -2.0 * w * r;
    }
    let (sol, st) = bld.solve(&pd, &q, opts);
    accept(st, p, &mut inexact)?;
    x.copy_from_slice(&sol[..n]);
    Ok(solution_from_x(h, x, if inexact { Status::Inaccurate } else { Status::Optimal }))
}

/// Builds a [`Solution`] (slacks, norms, a tolerance-based active set) from `x`.
pub fn solution_from_x(h: &Hierarchy, x: Vec<f64>, status: Status) -> Solution {
    use crate::active_set::{ActiveRow, BoundSide};
    let mut s = Solution::shaped(h);
    let xn = norm(&x);
    for k in 0..h.levels.len() {
        let l = &h.levels[k];
        level_slack(h, k, &x, &mut s.slacks[k]);
        s.slack_norms[k] = norm(&s.slacks[k]);
        for i in 0..l.m {
            let v = crate::compare::dot(l.row(i), &x);
            let t = 1e-7 * row_scale(l.row(i), l.lo[i], l.hi[i], xn);
            let bound = if l.lo[i] == l.hi[i] {
                Some(BoundSide::Equal)
            } else if v <= l.lo[i] + t {
                Some(BoundSide::Lower)
            } else if v >= l.hi[i] - t {
                Some(BoundSide::Upper)
            } else {
                None
            };
            if let Some(bound) = bound {
                s.active[k].push(ActiveRow { row: i, bound });
            }
        }
    }
    if let Some((lo, hi)) = &h.bounds {
        for j in 0..h.n {
            let t = 1e-7 * (1.0 + xn);
            let bound = if lo[j] == hi[j] {
                Some(BoundSide::Equal)
            } else if x[j] <= lo[j] + t {
                Some(BoundSide::Lower)
            } else if x[j] >= hi[j] - t {
                Some(BoundSide::Upper)
            } else {
                None
            };
            if let Some(bound) = bound {
                s.active_bounds.push(ActiveRow { row: j, bound });
            }
        }
    }
    let _ = row_slack;
    s.x = x;
    s.status = status;
    s
}

/// A single weighted QP (the usual non-strict alternative, for benchmarks):
/// `min Σ_k ω_k ‖w_k‖² + ε‖x − x_ref‖²_W` over all levels at once, hard bounds kept.
pub fn solve_weighted(h: &Hierarchy, level_weights: &[f64], eps: f64, opts: &CascadeOptions) -> Result<Solution, HqpError> {
    h.validate()?;
    if level_weights.len() != h.levels.len() {
        return Err(HqpError::DimensionMismatch { what: "level_weights", expected: h.levels.len(), got: level_weights.len() });
    }
    let n = h.n;
    let mtot = h.total_rows();
    let nv = n + mtot;
    let mut bld = QpBuilder::new(nv, opts.robust);
    add_held(&mut bld, h, 0, &[], 0.0, 0.0);
    let mut pd = vec![0.0; nv];
    let mut q = vec![0.0; nv];
    for j in 0..n {
        let w = h.reg.weights.as_ref().map(|w| w[j]).unwrap_or(1.0);
        let r = h.reg.x_ref.as_ref().map(|r| r[j]).unwrap_or(0.0);
        pd[j] = 2.0 * eps * w;
        q[j] = -2.0 * eps * w * r;
    }
    let mut o = n;
    for (k, l) in h.levels.iter().enumerate() {
        for i in 0..l.m {
            let mut c: Vec<(usize, f64)> = l.row(i).iter().enumerate().map(|(j, &v)| (j, v)).collect();
            c.push((o + i, 1.0));
            bld.range(c, l.lo[i], l.hi[i]);
            pd[o + i] = 2.0 * level_weights[k];
        }
        o += l.m;
    }
    let (sol, st) = bld.solve(&pd, &q, opts);
    let mut inexact = false;
    accept(st, 0, &mut inexact)?;
    Ok(solution_from_x(h, sol[..n].to_vec(), if inexact { Status::Inaccurate } else { Status::Optimal }))
}
