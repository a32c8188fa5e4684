//! Herdt's cost (Appendix B) in factored form. Per axis, `α‖J‖² + β‖Ċ − Ċ_ref‖² +
//! γ‖Z − Z_ref‖²` over `(J, X^f)` is `xᵀ H x − 2 gᵀ x + const` with
//! `H = [αI + β P_vuᵀP_vu + γ P_zuᵀP_zu, −γ P_zuᵀU; −γ UᵀP_zu, γ UᵀU]` and
//! `g = [β P_vuᵀ(Ċ_ref − P_vs ĉ) + γ P_zuᵀ(Z_fixed − P_zs ĉ); −γ Uᵀ(Z_fixed − P_zs ĉ)]` (the
//! expanded QP of Appendix B, with the ZMP targets of the fixed feet in `Z_fixed`). With
//! `H = L Lᵀ` (Cholesky) and `L y = g` the level-1 rows `Lᵀ x = y` have the same minimizer as the
//! `6N` stacked rows, in `2(N + M)` upper-triangular rows. The jerk block is constant (its
//! factor is computed once per ZMP weight); only the footstep columns — which sample belongs to
//! which footstep — change, a Schur complement of `M × M`.
use crate::lip::Predictions;
use crate::schedule::{Foot, Horizon, Support, STANDING_ZMP_GAIN};
use osid_hqp::LevelMut;

/// The lower Cholesky factor of the symmetric positive definite `a` (row-major `n × n`), in
/// place (the upper triangle is zeroed); false if `a` is not positive definite.
fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let d = a[j * n + j] - (0..j).map(|k| a[j * n + k] * a[j * n + k]).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let s = a[i * n + j] - (0..j).map(|k| a[i * n + k] * a[j * n + k]).sum::<f64>();
            a[i * n + j] = s / d;
        }
        for i in 0..j {
            a[i * n + j] = 0.0;
        }
    }
    true
}

/// Solves `L z = b` in place (`L` lower, row-major `n × n`).
fn forward(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i * n + k] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// The factored cost's constant factors and per-period scratch.
#[derive(Debug, Clone)]
pub(crate) struct FactoredCost {
    n: usize,
    m: usize,
    weights: [f64; 3],
    /// Cholesky factors of the jerk block, walking and standing ZMP weight.
    ljj: [Vec<f64>; 2],
    /// `L_jj⁻¹ H_jf`, row-major `n × m`.
    ljf: Vec<f64>,
    /// `H_ff − L_jfᵀ L_jf` and then its factor, `m × m`.
    s: Vec<f64>,
    /// `g`, then `y` (`n + m`).
    g: Vec<f64>,
    /// ZMP and velocity residual targets per sample.
    zr: Vec<f64>,
    tv: Vec<f64>,
    /// Samples per slot.
    count: Vec<usize>,
}

impl FactoredCost {
    pub fn new(pred: &Predictions, m: usize, weights: [f64; 3]) -> FactoredCost {
        let n = pred.n;
        let ljj = [1.0, STANDING_ZMP_GAIN * STANDING_ZMP_GAIN].map(|gain| {
            let mut h = vec![0.0; n * n];
            for r in 0..n {
                for c in 0..n {
                    let sum = |p: &crate::lip::Prediction| (0..n).map(|i| p.u_row(i, n)[r] * p.u_row(i, n)[c]).sum::<f64>();
                    h[r * n + c] = weights[1] * sum(&pred.vel) + weights[2] * gain * sum(&pred.zmp) + if r == c { weights[0] } else { 0.0 };
                }
            }
            let ok = cholesky(&mut h, n);
            debug_assert!(ok, "the jerk block is positive definite (α > 0)");
            h
        });
        FactoredCost { n, m, weights, ljj, ljf: vec![0.0; n * m], s: vec![0.0; m * m], g: vec![0.0; n + m], zr: vec![0.0; n], tv: vec![0.0; n], count: vec![0; m] }
    }

    /// Rows `2(N + M)` of level 1 for `hz`, axis by axis (`x` then `y`).
    pub fn write(&mut self, l: &mut LevelMut<'_>, hz: &Horizon, pred: &Predictions) {
        let standing = hz.zmp_gain != 1.0;
        self.footstep_columns(hz, pred);
        for axis in 0..2 {
            self.targets(hz, pred, axis);
            self.solve_targets(standing);
            self.write_rows(l, axis, standing);
        }
    }

    /// `g` and the residual targets of the axis.
    fn targets(&mut self, hz: &Horizon, pred: &Predictions, axis: usize) {
        let (n, [_, beta, gamma]) = (self.n, self.weights);
        let gamma = gamma * hz.zmp_gain * hz.zmp_gain;
        self.g.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            self.tv[i] = hz.vref[i][axis] - pred.vel.free(i, hz.state[axis]);
            let zfree = pred.zmp.free(i, hz.state[axis]);
            self.zr[i] = match hz.support[i] {
                Support::Foot { foot: Foot::Slot(j), .. } => {
                    self.g[n + j] += gamma * zfree;
                    -zfree
                }
                Support::Foot { foot: Foot::Fixed(at), .. } => at[axis] - zfree,
                Support::Hull { zref, .. } => zref[axis] - zfree,
            };
        }
        for i in 0..n {
            let (pv, pz) = (&pred.vel.u_row(i, n)[..=i], &pred.zmp.u_row(i, n)[..=i]);
            for c in 0..=i {
                self.g[c] += beta * pv[c] * self.tv[i] + gamma * pz[c] * self.zr[i];
            }
        }
    }

    /// `L_jf = L_jj⁻¹ H_jf` and the Schur complement's factor `L_s`.
    fn footstep_columns(&mut self, hz: &Horizon, pred: &Predictions) {
        let (n, m) = (self.n, self.m);
        let gamma = self.weights[2] * hz.zmp_gain * hz.zmp_gain;
        let ljj = &self.ljj[usize::from(hz.zmp_gain != 1.0)];
        self.ljf.iter_mut().for_each(|v| *v = 0.0);
        self.count.iter_mut().for_each(|c| *c = 0);
        let mut col = [0.0; crate::params::MAX_HORIZON];
        for j in 0..m {
            col[..n].iter_mut().for_each(|v| *v = 0.0);
            for i in 0..n {
                if matches!(hz.support[i], Support::Foot { foot: Foot::Slot(s), .. } if s == j) {
                    self.count[j] += 1;
                    pred.zmp.u_row(i, n)[..=i].iter().zip(&mut col[..=i]).for_each(|(p, c)| *c -= gamma * p);
                }
            }
            forward(ljj, n, &mut col[..n]);
            for (r, &v) in col[..n].iter().enumerate() {
                self.ljf[r * m + j] = v;
            }
        }
        for a in 0..m {
            for b in 0..m {
                let cross: f64 = (0..n).map(|r| self.ljf[r * m + a] * self.ljf[r * m + b]).sum();
                self.s[a * m + b] = match (self.count[a], a == b) {
                    (0, true) => 1.0,
                    (0, false) => 0.0,
                    (c, true) => gamma * c as f64 - cross,
                    (_, false) if self.count[b] == 0 => 0.0,
                    _ => -cross,
                };
            }
        }
        let ok = cholesky(&mut self.s, m);
        debug_assert!(ok, "the Schur complement of a referenced footstep is positive");
    }

    /// `y = L⁻¹ g` in place of `g`.
    fn solve_targets(&mut self, standing: bool) {
        let (n, m) = (self.n, self.m);
        let (gj, gf) = self.g.split_at_mut(n);
        forward(&self.ljj[usize::from(standing)], n, gj);
        for (j, g) in gf.iter_mut().enumerate() {
            *g -= (0..n).map(|r| self.ljf[r * m + j] * gj[r]).sum::<f64>();
        }
        forward(&self.s, m, gf);
    }

    /// The rows `Lᵀ` with targets `y`: for axis `a`, rows `a(N + M) ..`; the jerk columns
    /// `aN ..`, the footstep columns `2N + aM ..`; a footstep no sample refers to gets a free row.
    fn write_rows(&self, l: &mut LevelMut<'_>, axis: usize, standing: bool) {
        let (n, m) = (self.n, self.m);
        let ljj = &self.ljj[usize::from(standing)];
        let base = axis * (n + m);
        let (jc, fc) = (axis * n, 2 * n + axis * m);
        for r in 0..n + m {
            let row = l.row_mut(base + r);
            row.iter_mut().for_each(|v| *v = 0.0);
            let free = r >= n && self.count[r - n] == 0;
            if r < n {
                for c in r..n {
                    row[jc + c] = ljj[c * n + r];
                }
                for j in 0..m {
                    row[fc + j] = self.ljf[r * m + j];
                }
            } else if !free {
                let j = r - n;
                for k in j..m {
                    row[fc + k] = if self.count[k] == 0 { 0.0 } else { self.s[k * m + j] };
                }
            }
            let (lo, hi) = l.bounds_mut();
            (lo[base + r], hi[base + r]) = if free { (f64::NEG_INFINITY, f64::INFINITY) } else { (self.g[r], self.g[r]) };
        }
    }
}
