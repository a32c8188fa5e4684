//! Contact impulses by projected Gauss–Seidel (PGS) on the contact-space Delassus operator.
//!
//! With `m` contacts, each with a frame `(n, t₁, t₂)`, unknown impulses `λ = (λₙ, λ_t₁, λ_t₂)ₖ`
//! and the post-impact contact velocities
//! ```text
//! c(λ) = J v⁺ = c₀ + W λ,     c₀ = J v_free,     W = J M⁻¹ Jᵀ = G Gᵀ,  G = J B  (M⁻¹ = B Bᵀ)
//! ```
//! the velocity-level Signorini–Coulomb problem is, for every contact `k`,
//! ```text
//! 0 ≤ λₙ ⟂ cₙ + r λₙ − bₙ ≥ 0                        (Signorini, restitution 0, target bₙ)
//! λ_t = argmin { ½ λ_tᵀ (W_tt + r I) λ_t + λ_tᵀ c_t : ‖λ_t‖ ≤ μ λₙ }   (Coulomb cone, max. dissipation)
//! ```
//! `r ≥ 0` is an optional compliance (regularisation, "soft contact"; 0 = rigid). PGS sweeps the
//! contacts; for contact `k` it solves the normal row exactly, then takes a projected step on
//! the tangential pair with the scalar `ρ = λ_max(W_tt + r I)` and projects radially onto the disk
//! `‖λ_t‖ ≤ μ λₙ`:
//! ```text
//! λₙ ← max(0, λₙ − (cₙ + r λₙ − bₙ) / (Wₙₙ + r))
//! λ_t ← Π_{‖·‖≤μλₙ} ( λ_t − (c_t + r λ_t) / ρ )
//! ```
//! A fixed point satisfies Signorini's condition and the maximal-dissipation principle exactly
//! (`λ_t = −μλₙ c_t/‖c_t‖` while sliding). (A full 2×2 solve before the radial projection would
//! converge faster but to a slightly wrong friction direction when `W_tt` is anisotropic: it
//! under-estimated a sliding box's deceleration by 5 % in our tests.)
//! keeping `c` up to date (`c += W[:, j] Δλⱼ`). It stops when the largest impulse change of a
//! sweep is below `tol_abs + tol_rel · max|λ|`, or after `max_iterations` sweeps.
//!
//! **Sticking polish.** PGS converges linearly, and slowly on a robot standing on two feet: the
//! floating base couples every contact to every other (W is dense), and four coplanar points
//! per sole make W singular (the split of a sole's load between its corners is not unique).
//! Most steps, though, every loaded contact sticks, and then the problem is linear. After sweeps
//! 1, 3, 7, 15, … the solver takes the contacts PGS has loaded (`λₙ > 0`) or that still approach
//! faster than their target, and if each loaded one is inside its cone it solves for the
//! correction `δ` that makes all of them stick exactly,
//! ```text
//! (W_AA + r I + ε I) δ = b_A − (c_A + r λ_A),    b = (bₙ, 0, 0) per contact,  ε = 1e-12 max diag
//! ```
//! (Cholesky; `ε` picks the near-minimum-norm `δ` along W's null space, the split between the
//! corners that stays closest to PGS's). It keeps `λ + δ` when that is a solution: every cone
//! holds, and the contact conditions are met to `tol_velocity` (m/s) on every contact, the
//! unloaded ones included. Otherwise (a corner the correction would make pull, four corner
//! targets no rigid motion meets while PGS still loads all four) the sweeps go on from where
//! they were, and the next polish starts from a closer iterate. Warm starting (the
//! caller passes last step's impulses of matched contacts) makes the first polish succeed in
//! steady contact.
use nalgebra::DMatrix;

/// PGS settings.
#[derive(Clone, Debug, PartialEq)]
pub struct PgsOptions {
    pub max_iterations: usize,
    pub tol_rel: f64,
    pub tol_abs: f64,
    /// Compliance `r` added to the diagonal of `W` (s/kg·…): 0 is a rigid contact.
    pub compliance: f64,
    /// The sticking polish's acceptance: the largest violation of the contact conditions in
    /// velocity (m/s) a polished solution may leave; 0 turns the polish off.
    pub tol_velocity: f64,
}

impl Default for PgsOptions {
    fn default() -> Self {
        PgsOptions { max_iterations: 200, tol_rel: 1e-9, tol_abs: 1e-13, compliance: 0.0, tol_velocity: 1e-9 }
    }
}

/// Scratch space of [`solve_pgs`] (sized by the first solves, then reused: no allocation per
/// step in steady contact).
#[derive(Clone, Debug, Default)]
pub struct PgsWork {
    /// The loaded contacts' rows.
    rows: Vec<usize>,
    /// `W_AA + (r + ε) I`, then its Cholesky factor (row-major, `rows.len()²`).
    a: Vec<f64>,
    /// The right-hand side, then `δ`.
    delta: Vec<f64>,
    /// `λ` and `c` before the polish (restored when it is not kept).
    lambda: Vec<f64>,
    c: Vec<f64>,
}

/// Outcome of one solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PgsResult {
    pub iterations: usize,
    /// Largest impulse change of the last sweep.
    pub last_change: f64,
    pub converged: bool,
    /// Whether the solution is the sticking polish's.
    pub polished: bool,
}

/// Solves for `lambda` (length 3m; in: warm start, out: solution). `c` (length 3m) receives the
/// final contact velocities `c₀ + W λ`. `bias[k]` is the target normal velocity `bₙ` of contact `k`
/// and `mu[k]` its friction coefficient.
#[allow(clippy::too_many_arguments)]
pub fn solve_pgs(
    w: &DMatrix<f64>,
    c0: &[f64],
    bias: &[f64],
    mu: &[f64],
    lambda: &mut [f64],
    c: &mut [f64],
    opts: &PgsOptions,
    work: &mut PgsWork,
) -> PgsResult {
    debug_assert_eq!(w.nrows(), c0.len());
    debug_assert_eq!(lambda.len(), c0.len());
    warm_start(w, c0, mu, lambda, c);
    let mut res = PgsResult::default();
    for it in 0..opts.max_iterations {
        let (max_change, max_l) = sweep(w, bias, mu, lambda, c, opts.compliance);
        res.iterations = it + 1;
        res.last_change = max_change;
        if max_change <= opts.tol_abs + opts.tol_rel * max_l {
            res.converged = true;
            break;
        }
        if opts.tol_velocity > 0.0 && (it + 2).is_power_of_two() && polish_sticking(w, bias, mu, lambda, c, opts, work) {
            res.converged = true;
            res.polished = true;
            break;
        }
    }
    res
}

/// The warm start projected onto the cones, then `c = c₀ + W λ`.
fn warm_start(w: &DMatrix<f64>, c0: &[f64], mu: &[f64], lambda: &mut [f64], c: &mut [f64]) {
    let n = c0.len();
    let m = n / 3;
    for k in 0..m {
        let ln = lambda[3 * k].max(0.0);
        lambda[3 * k] = ln;
        let (a, b) = (lambda[3 * k + 1], lambda[3 * k + 2]);
        let nt = (a * a + b * b).sqrt();
        let lim = mu[k] * ln;
        if nt > lim {
            let s = if nt > 0.0 { lim / nt } else { 0.0 };
            lambda[3 * k + 1] = a * s;
            lambda[3 * k + 2] = b * s;
        }
    }
    c.copy_from_slice(c0);
    for j in 0..n {
        if lambda[j] != 0.0 {
            let col = w.column(j);
            for i in 0..n {
                c[i] += col[i] * lambda[j];
            }
        }
    }
}

/// One Gauss–Seidel sweep over the contacts (module documentation): the largest impulse change
/// and the largest impulse.
fn sweep(w: &DMatrix<f64>, bias: &[f64], mu: &[f64], lambda: &mut [f64], c: &mut [f64], r: f64) -> (f64, f64) {
    let n = c.len();
    let m = n / 3;
    let mut max_change: f64 = 0.0;
    let mut max_l: f64 = 0.0;
    for k in 0..m {
        let i0 = 3 * k;
        // Normal row.
        let wnn = w[(i0, i0)] + r;
        if !(wnn > 0.0) {
            continue;
        }
        let ln = lambda[i0];
        let ln_new = (ln - (c[i0] + r * ln - bias[k]) / wnn).max(0.0);
        let d = ln_new - ln;
        if d != 0.0 {
            lambda[i0] = ln_new;
            let col = w.column(i0);
            for i in 0..n {
                c[i] += col[i] * d;
            }
        }
        max_change = max_change.max(d.abs());
        // Tangential block: projected gradient step with the scalar 1/ρ, ρ = largest
        // eigenvalue of W_tt + r I, so that the fixed point λ_t = Π(λ_t − c_t/ρ) is exactly
        // the maximal-dissipation condition (λ_t opposes the slip velocity when sliding).
        let (i1, i2) = (i0 + 1, i0 + 2);
        let a11 = w[(i1, i1)] + r;
        let a12 = w[(i1, i2)];
        let a22 = w[(i2, i2)] + r;
        let rho = 0.5 * (a11 + a22) + (0.25 * (a11 - a22) * (a11 - a22) + a12 * a12).sqrt();
        let (l1, l2) = (lambda[i1], lambda[i2]);
        let r1 = c[i1] + r * l1;
        let r2 = c[i2] + r * l2;
        let (mut n1, mut n2) = if rho > 0.0 { (l1 - r1 / rho, l2 - r2 / rho) } else { (0.0, 0.0) };
        let lim = mu[k] * ln_new;
        let nt = (n1 * n1 + n2 * n2).sqrt();
        if nt > lim {
            let s = if nt > 0.0 { lim / nt } else { 0.0 };
            n1 *= s;
            n2 *= s;
        }
        let (d1, d2) = (n1 - l1, n2 - l2);
        if d1 != 0.0 || d2 != 0.0 {
            lambda[i1] = n1;
            lambda[i2] = n2;
            let c1 = w.column(i1);
            let c2 = w.column(i2);
            for i in 0..n {
                c[i] += c1[i] * d1 + c2[i] * d2;
            }
        }
        max_change = max_change.max(d1.abs()).max(d2.abs());
        max_l = max_l.max(ln_new).max(n1.abs()).max(n2.abs());
    }
    (max_change, max_l)
}

/// The sticking polish (module documentation): `true` when it replaced `λ`, `c` by an exact
/// solution; otherwise they are left as they were.
fn polish_sticking(w: &DMatrix<f64>, bias: &[f64], mu: &[f64], lambda: &mut [f64], c: &mut [f64], opts: &PgsOptions, work: &mut PgsWork) -> bool {
    let r = opts.compliance;
    if !loaded_rows_stick(c, bias, mu, lambda, r, &mut work.rows) {
        return false;
    }
    let n = work.rows.len();
    sticking_system(w, bias, lambda, c, r, work);
    if !cholesky_solve(&mut work.a, &mut work.delta, n) {
        return false;
    }
    work.lambda.clear();
    work.lambda.extend_from_slice(lambda);
    work.c.clear();
    work.c.extend_from_slice(c);
    for (p, &j) in work.rows.iter().enumerate() {
        add_impulse(w, lambda, c, j, work.delta[p]);
    }
    if in_cones(mu, lambda) && velocity_residual(c, bias, mu, lambda, r) <= opts.tol_velocity {
        return true;
    }
    lambda.copy_from_slice(&work.lambda);
    c.copy_from_slice(&work.c);
    false
}

/// `λⱼ += d`, `c += W[:, j] d`.
#[inline]
fn add_impulse(w: &DMatrix<f64>, lambda: &mut [f64], c: &mut [f64], j: usize, d: f64) {
    lambda[j] += d;
    for (ci, wi) in c.iter_mut().zip(w.column(j).iter()) {
        *ci += wi * d;
    }
}

/// The rows of the contacts to hold into `rows`: the loaded ones (`λₙ > 0`) and the unloaded
/// ones approaching faster than their target. `false` if a loaded one is on its cone's boundary
/// (sliding: the problem is not linear) or none is to be held.
fn loaded_rows_stick(c: &[f64], bias: &[f64], mu: &[f64], lambda: &[f64], r: f64, rows: &mut Vec<usize>) -> bool {
    rows.clear();
    for (k, &m) in mu.iter().enumerate() {
        let ln = lambda[3 * k];
        if ln <= 0.0 && c[3 * k] + r * ln - bias[k] >= 0.0 {
            continue;
        }
        if ln > 0.0 && norm2(lambda[3 * k + 1], lambda[3 * k + 2]) >= m * ln * (1.0 - 1e-6) {
            return false;
        }
        rows.extend_from_slice(&[3 * k, 3 * k + 1, 3 * k + 2]);
    }
    !rows.is_empty()
}

/// `work.a = W_AA + (r + ε) I` and `work.delta = b_A − (c_A + r λ_A)` on `work.rows`.
fn sticking_system(w: &DMatrix<f64>, bias: &[f64], lambda: &[f64], c: &[f64], r: f64, work: &mut PgsWork) {
    let n = work.rows.len();
    work.a.resize(n * n, 0.0);
    work.delta.resize(n, 0.0);
    let max_diag = work.rows.iter().map(|&j| w[(j, j)]).fold(0.0, f64::max);
    let eps = 1e-12 * max_diag;
    for (p, &i) in work.rows.iter().enumerate() {
        for (q, &j) in work.rows.iter().enumerate() {
            work.a[p * n + q] = w[(i, j)];
        }
        work.a[p * n + p] += r + eps;
        let target = if i % 3 == 0 { bias[i / 3] } else { 0.0 };
        work.delta[p] = target - (c[i] + r * lambda[i]);
    }
}

/// Solves `A x = b` in place (`a`: `n × n` symmetric, row-major, overwritten by its Cholesky
/// factor; `b` by `x`). `false` when `A` is not numerically positive definite.
fn cholesky_solve(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    true
}

/// `√(a² + b²)` (impulses and velocities are far from overflow; `hypot` is a libm call).
#[inline]
fn norm2(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// Whether every impulse is in its cone: `λₙ ≥ 0`, `‖λ_t‖ ≤ μ λₙ`.
fn in_cones(mu: &[f64], lambda: &[f64]) -> bool {
    mu.iter().enumerate().all(|(k, &m)| {
        let ln = lambda[3 * k];
        ln >= 0.0 && norm2(lambda[3 * k + 1], lambda[3 * k + 2]) <= m * ln
    })
}

/// The largest violation of the contact conditions in velocity (m/s), over every contact:
/// a loaded contact moves at its target normal velocity and, inside its cone, does not slip;
/// on the cone's boundary it slips against its friction; an unloaded one does not approach
/// faster than its target.
pub fn velocity_residual(c: &[f64], bias: &[f64], mu: &[f64], lambda: &[f64], r: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, &m) in mu.iter().enumerate() {
        let i0 = 3 * k;
        let ln = lambda[i0];
        let cn = c[i0] + r * ln - bias[k];
        let normal = if ln > 0.0 { cn.abs() } else { (-cn).max(0.0) };
        let (l1, l2) = (lambda[i0 + 1], lambda[i0 + 2]);
        let (c1, c2) = (c[i0 + 1] + r * l1, c[i0 + 2] + r * l2);
        let (nl, slip) = (norm2(l1, l2), norm2(c1, c2));
        let tangent = if ln <= 0.0 {
            0.0
        } else if nl < m * ln * (1.0 - 1e-6) {
            slip
        } else {
            // Sliding: the slip is opposite to the friction impulse.
            let s = slip / nl.max(f64::MIN_POSITIVE);
            norm2(c1 + s * l1, c2 + s * l2)
        };
        worst = worst.max(normal).max(tangent);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_contact_resting_and_sliding() {
        // One point mass m = 2 on the ground: W = I/m; gravity impulse gives c0 = (−g h, 0, 0).
        let m = 2.0;
        let w = DMatrix::identity(3, 3) / m;
        let mut l = vec![0.0; 3];
        let mut c = vec![0.0; 3];
        let wk = &mut PgsWork::default();
        let r = solve_pgs(&w, &[-0.00981, 0.0, 0.0], &[0.0], &[0.5], &mut l, &mut c, &PgsOptions::default(), wk);
        assert!(r.converged);
        assert!((l[0] - m * 0.00981).abs() < 1e-15 && c[0].abs() < 1e-15);
        // Sliding: tangential velocity 1 m/s, friction saturates at μ λₙ and opposes the motion.
        let mut l = vec![0.0; 3];
        solve_pgs(&w, &[-0.00981, 1.0, 0.0], &[0.0], &[0.5], &mut l, &mut c, &PgsOptions::default(), wk);
        assert!((l[1] + 0.5 * l[0]).abs() < 1e-15 && l[2].abs() < 1e-15);
        // Separating contact: no impulse.
        let mut l = vec![0.3, 0.1, 0.0];
        solve_pgs(&w, &[0.1, 0.0, 0.0], &[0.0], &[0.5], &mut l, &mut c, &PgsOptions::default(), wk);
        assert!(l.iter().all(|x| x.abs() < 1e-15));
    }

    /// `W = J M⁻¹ Jᵀ` of a box (mass `m`, diagonal inertia `i`) resting on its four bottom
    /// corners `(±a, ±b, −c)` (from its centre): per contact the rows `z, x, y` of the corner's
    /// velocity `v + ω × r`. W (12 × 12) has rank 6: the split between the corners is not unique.
    fn box_on_corners(m: f64, i: [f64; 3], a: f64, b: f64, c: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let corners = [[a, b], [-a, b], [-a, -b], [a, -b]];
        let mut j = DMatrix::zeros(12, 6);
        for (k, p) in corners.iter().enumerate() {
            let r = nalgebra::Vector3::new(p[0], p[1], -c);
            for (row, d) in [2usize, 0, 1].iter().enumerate() {
                let mut e = nalgebra::Vector3::zeros();
                e[*d] = 1.0;
                // eᵀ (v + ω × r) = eᵀ v + (r × e)ᵀ ω.
                let rxe = r.cross(&e);
                for q in 0..3 {
                    j[(3 * k + row, q)] = e[q];
                    j[(3 * k + row, 3 + q)] = rxe[q];
                }
            }
        }
        let minv = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0 / m, 1.0 / m, 1.0 / m, 1.0 / i[0], 1.0 / i[1], 1.0 / i[2]]));
        let w = &j * minv * j.transpose();
        (j, w)
    }

    /// On a singular W (four coplanar corners), the polish gives an exact sticking solution
    /// after one sweep, where PGS alone needs many: the same contact velocities (1e-9 m/s), every
    /// impulse in its cone, the weight carried. With corner targets no rigid motion meets, once
    /// PGS has unloaded a corner (fewer sweeps than PGS alone); sliding, it is not kept.
    #[test]
    fn the_sticking_polish_solves_a_box_on_four_corners() {
        let (m, h) = (3.0, 1e-3);
        let (j, w) = box_on_corners(m, [0.02, 0.03, 0.04], 0.12, 0.07, 0.05);
        // The free velocity: falling, drifting and turning a little (c₀ = J v_free).
        let vfree = nalgebra::DVector::from_vec(vec![1e-3, -2e-3, -9.81 * h, 5e-3, -3e-3, 1e-2]);
        let mut c0: Vec<f64> = (&j * &vfree).iter().copied().collect();
        let mu = [0.7; 4];
        let off = PgsOptions { tol_velocity: 0.0, max_iterations: 10_000, ..PgsOptions::default() };
        for bias in [[0.0; 4], [0.0, 0.0, 0.0, 2e-3]] {
            let wk = &mut PgsWork::default();
            let (mut l_pgs, mut c_pgs) = (vec![0.0; 12], vec![0.0; 12]);
            let r_pgs = solve_pgs(&w, &c0, &bias, &mu, &mut l_pgs, &mut c_pgs, &off, wk);
            let (mut l, mut c) = (vec![0.0; 12], vec![0.0; 12]);
            let r = solve_pgs(&w, &c0, &bias, &mu, &mut l, &mut c, &PgsOptions::default(), wk);
            let coplanar = bias == [0.0; 4];
            assert!(r_pgs.converged && !r_pgs.polished && r.converged && r.polished, "{r_pgs:?} {r:?}");
            let faster = if coplanar { r.iterations <= 3 && r_pgs.iterations > 10 * r.iterations } else { r.iterations < r_pgs.iterations };
            assert!(faster, "{r_pgs:?} {r:?}");
            assert!(in_cones(&mu, &l) && velocity_residual(&c, &bias, &mu, &l, 0.0) <= 1e-9);
            for (a, b) in c.iter().zip(&c_pgs) {
                assert!((a - b).abs() < 1e-9, "{c:?}\n{c_pgs:?}");
            }
            let weight: f64 = (0..4).map(|k| l[3 * k]).sum();
            if coplanar {
                assert!((weight - m * 9.81 * h).abs() < 1e-12, "{weight}");
            } else {
                // Four corner targets no rigid motion meets: a corner is unloaded.
                assert!((0..4).any(|k| l[3 * k] == 0.0), "{l:?}");
            }
        }
        // Sliding: the friction saturates, the polish does not apply.
        let vfree = nalgebra::DVector::from_vec(vec![0.5, 0.0, -9.81 * h, 0.0, 0.0, 0.0]);
        c0 = (&j * &vfree).iter().copied().collect();
        let (mut l, mut c) = (vec![0.0; 12], vec![0.0; 12]);
        let r = solve_pgs(&w, &c0, &[0.0; 4], &mu, &mut l, &mut c, &PgsOptions::default(), &mut PgsWork::default());
        assert!(r.converged && !r.polished, "{r:?}");
        assert!(velocity_residual(&c, &[0.0; 4], &mu, &l, 0.0) < 1e-6);
    }
}
