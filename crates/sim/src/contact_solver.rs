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
//! sweep is below `tol_abs + tol_rel · max|λ|`, or after `max_iterations` sweeps. Warm starting
//! (the caller passes last step's impulses of matched contacts) makes one to a few sweeps enough
//! in steady contact.
use nalgebra::DMatrix;

/// PGS settings.
#[derive(Clone, Debug, PartialEq)]
pub struct PgsOptions {
    pub max_iterations: usize,
    pub tol_rel: f64,
    pub tol_abs: f64,
    /// Compliance `r` added to the diagonal of `W` (s/kg·…): 0 is a rigid contact.
    pub compliance: f64,
}

impl Default for PgsOptions {
    fn default() -> Self {
        PgsOptions { max_iterations: 200, tol_rel: 1e-9, tol_abs: 1e-13, compliance: 0.0 }
    }
}

/// Outcome of one solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PgsResult {
    pub iterations: usize,
    /// Largest impulse change of the last sweep.
    pub last_change: f64,
    pub converged: bool,
}

/// Solves for `lambda` (length 3m; in: warm start, out: solution). `c` (length 3m) receives the
/// final contact velocities `c₀ + W λ`. `bias[k]` is the target normal velocity `bₙ` of contact `k`
/// and `mu[k]` its friction coefficient.
pub fn solve_pgs(
    w: &DMatrix<f64>,
    c0: &[f64],
    bias: &[f64],
    mu: &[f64],
    lambda: &mut [f64],
    c: &mut [f64],
    opts: &PgsOptions,
) -> PgsResult {
    let n = c0.len();
    let m = n / 3;
    debug_assert_eq!(w.nrows(), n);
    debug_assert_eq!(lambda.len(), n);
    let r = opts.compliance;
    // Project the warm start onto the cones, then c = c0 + W λ.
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
    let mut res = PgsResult::default();
    for it in 0..opts.max_iterations {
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
        res.iterations = it + 1;
        res.last_change = max_change;
        if max_change <= opts.tol_abs + opts.tol_rel * max_l {
            res.converged = true;
            break;
        }
    }
    res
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
        let r = solve_pgs(&w, &[-0.00981, 0.0, 0.0], &[0.0], &[0.5], &mut l, &mut c, &PgsOptions::default());
        assert!(r.converged);
        assert!((l[0] - m * 0.00981).abs() < 1e-15 && c[0].abs() < 1e-15);
        // Sliding: tangential velocity 1 m/s, friction saturates at μ λₙ and opposes the motion.
        let mut l = vec![0.0; 3];
        solve_pgs(&w, &[-0.00981, 1.0, 0.0], &[0.0], &[0.5], &mut l, &mut c, &PgsOptions::default());
        assert!((l[1] + 0.5 * l[0]).abs() < 1e-15 && l[2].abs() < 1e-15);
        // Separating contact: no impulse.
        let mut l = vec![0.3, 0.1, 0.0];
        solve_pgs(&w, &[0.1, 0.0, 0.0], &[0.0], &[0.5], &mut l, &mut c, &PgsOptions::default());
        assert!(l.iter().all(|x| x.abs() < 1e-15));
    }
}
