//! Shared by the tests and the bench: scripted walks and Clarabel on the MPC's QP.
#![allow(dead_code)]
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use osid_hqp::Hierarchy;
use osid_walking::{Footstep, Side, VelocityCommand, Walker, WalkingParams};

pub fn feet() -> (Footstep, Footstep) {
    (Footstep { side: Side::Left, x: 0.0, y: 0.1, yaw: 0.0 }, Footstep { side: Side::Right, x: 0.0, y: -0.1, yaw: 0.0 })
}

pub fn standing_walker() -> Walker {
    let (l, r) = feet();
    Walker::new(WalkingParams::default(), l, r, [0.0, 0.0]).unwrap()
}

pub fn cmd(vx: f64, vy: f64, wz: f64) -> VelocityCommand {
    VelocityCommand { vx, vy, wz }
}

/// The test walk: straight at 0.2 m/s, turning at 0.3 rad/s, straight again, then stop
/// (times in MPC periods of 0.1 s).
pub fn scripted_command(period: usize) -> VelocityCommand {
    match period {
        0..40 => cmd(0.2, 0.0, 0.0),
        40..80 => cmd(0.2, 0.0, 0.3),
        80..92 => cmd(0.2, 0.0, 0.0),
        _ => cmd(0.0, 0.0, 0.0),
    }
}

/// The largest violation of a level-0 row (ZMP polygon, reachability) by the walker's last
/// solution.
pub fn level0_violation(w: &Walker) -> f64 {
    let (h, x) = (w.mpc().hierarchy(), w.mpc().solution());
    let l = h.level(0);
    (0..l.rows())
        .map(|i| {
            let v: f64 = l.row(i).iter().zip(x).map(|(a, b)| a * b).sum();
            (l.lo()[i] - v).max(v - l.hi()[i]).max(0.0)
        })
        .fold(0.0, f64::max)
}

/// The MPC's QP as one problem for Clarabel: level 1's `min ½‖A₁x − b₁‖²` subject to level
/// 0's rows, plus `½‖x_F − x_ref,F‖²` on the variables no level-1 row touches (the footsteps
/// the regularization fixes). Dense `P` (row-major) and rows `A x ≤ b`, the first `eq` of them
/// equalities.
pub struct Qp {
    pub n: usize,
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub rows: Vec<Vec<f64>>,
    pub b: Vec<f64>,
    pub eq: usize,
}

pub fn qp_of(h: &Hierarchy) -> Qp {
    let n = h.n();
    let (l0, l1) = (h.level(0), h.level(1));
    let mut p = vec![0.0; n * n];
    let mut q = vec![0.0; n];
    for i in 0..l1.rows() {
        let (a, b) = (l1.row(i), l1.lo()[i]);
        if !b.is_finite() {
            continue; // a free row
        }
        for r in (0..n).filter(|&r| a[r] != 0.0) {
            q[r] -= a[r] * b;
            for c in 0..n {
                p[r * n + c] += a[r] * a[c];
            }
        }
    }
    let x_ref = h.regularization().x_ref.clone().unwrap_or(vec![0.0; n]);
    for c in (0..n).filter(|&c| (0..l1.rows()).all(|i| l1.row(i)[c] == 0.0)) {
        p[c * n + c] += 1.0;
        q[c] -= x_ref[c];
    }
    let (mut rows, mut b) = (Vec::new(), Vec::new());
    for i in (0..l0.rows()).filter(|&i| l0.lo()[i] == l0.hi()[i]) {
        rows.push(l0.row(i).to_vec());
        b.push(l0.lo()[i]);
    }
    let eq = rows.len();
    for i in 0..l0.rows() {
        let (a, lo, hi) = (l0.row(i), l0.lo()[i], l0.hi()[i]);
        if lo != hi && hi.is_finite() {
            rows.push(a.to_vec());
            b.push(hi);
        }
        if lo != hi && lo.is_finite() {
            rows.push(a.iter().map(|v| -v).collect());
            b.push(-lo);
        }
    }
    Qp { n, p, q, rows, b, eq }
}

/// Clarabel's setup and solve of `qp` (tolerance `tol`, static regularization at 1e-14): its
/// primal and dual solutions, `None` unless `Solved`.
pub fn clarabel_solve(qp: &Qp, tol: f64) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = qp.n;
    let pm = CscMatrix::from(&(0..n).map(|r| (0..n).map(|c| if c >= r { qp.p[r * n + c] } else { 0.0 }).collect::<Vec<_>>()).collect::<Vec<_>>());
    let am = CscMatrix::from(&qp.rows);
    let cones = [SupportedConeT::ZeroConeT(qp.eq), SupportedConeT::NonnegativeConeT(qp.rows.len() - qp.eq)];
    let settings = DefaultSettingsBuilder::default().verbose(false).tol_gap_abs(tol).tol_gap_rel(tol).tol_feas(tol).max_iter(200).static_regularization_constant(1e-14).static_regularization_proportional(f64::EPSILON * f64::EPSILON).build().ok()?;
    let mut s = DefaultSolver::new(&pm, &qp.q, &am, &qp.b, &cones, settings).ok()?;
    s.solve();
    (s.solution.status == SolverStatus::Solved).then(|| (s.solution.x.clone(), s.solution.z.clone()))
}

/// Clarabel on the MPC's QP ([`qp_of`]), its solution polished to a KKT-certified optimum.
pub fn clarabel_qp(h: &Hierarchy, tol: f64) -> Option<ClarabelQp> {
    let qp = qp_of(h);
    let (x0, z) = clarabel_solve(&qp, tol)?;
    let (n, all, bb, eq) = (qp.n, &qp.rows, &qp.b, qp.eq);
    let mut active: Vec<usize> = (0..all.len()).filter(|&i| i < eq || z[i] > 1e-7).collect();
    // polish: solve the KKT system of the active set; add violated rows, drop wrong-signed
    // multipliers, until the KKT conditions hold (a certificate of the exact optimum)
    for _ in 0..20 {
        let (x, lambda) = polish(n, &qp.p, &qp.q, all, bb, &active);
        let worst = (0..all.len()).filter(|i| !active.contains(i)).map(|i| (i, dot(&all[i], &x) - bb[i])).fold((0, 1e-10), |a, b| if b.1 > a.1 { b } else { a });
        let wrong = active.iter().zip(&lambda).filter(|(i, _)| **i >= eq).map(|(i, l)| (*i, *l)).fold((0, -1e-10), |a, b| if b.1 < a.1 { b } else { a });
        if worst.1 > 1e-10 {
            active.push(worst.0);
        } else if wrong.1 < -1e-10 {
            active.retain(|&i| i != wrong.0);
        } else {
            return Some(ClarabelQp { x: x0, polished: x });
        }
    }
    None
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Clarabel's solution, and the same polished: starting from Clarabel's active set (its
/// equalities and the inequalities with a multiplier > 1e-7), the KKT system solved directly and
/// the set corrected until primal (1e-10) and dual feasibility hold — interior-point solutions
/// are accurate to about `√(gap / λ_min)` in `x`, here up to 1e-4 on the last jerks.
pub struct ClarabelQp {
    pub x: Vec<f64>,
    pub polished: Vec<f64>,
}

/// The KKT system `P x + q + A_Wᵀ λ = 0`, `A_W x = b_W`: `(x, λ)`.
fn polish(n: usize, p: &[f64], q: &[f64], rows: &[Vec<f64>], b: &[f64], active: &[usize]) -> (Vec<f64>, Vec<f64>) {
    use osid_hqp::faer::{prelude::*, Mat};
    let k = n + active.len();
    let mut kkt = Mat::<f64>::zeros(k, k);
    let mut rhs = Mat::<f64>::zeros(k, 1);
    for r in 0..n {
        for c in 0..n {
            kkt[(r, c)] = p[r * n + c];
        }
        rhs[(r, 0)] = -q[r];
    }
    for (a, &i) in active.iter().enumerate() {
        for c in 0..n {
            kkt[(n + a, c)] = rows[i][c];
            kkt[(c, n + a)] = rows[i][c];
        }
        rhs[(n + a, 0)] = b[i];
    }
    let sol = kkt.col_piv_qr().solve_lstsq(&rhs);
    let res = &kkt * &sol - &rhs;
    let rn = (0..k).map(|i| res[(i, 0)].abs()).fold(0.0, f64::max);
    assert!(rn < 1e-9, "KKT residual {rn:.3e} with {} active rows", active.len());
    ((0..n).map(|i| sol[(i, 0)]).collect(), (n..k).map(|i| sol[(i, 0)]).collect())
}
