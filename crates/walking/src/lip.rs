//! The linear inverted pendulum with piecewise-constant jerk (Appendix B): one axis's state
//! `ĉ = (c, ċ, c̈)`, its exact step over a period, and the recursive predictions over the
//! horizon `C_{k+1..k+N} = P_s ĉ_k + P_u J_k` of the position, velocity, acceleration and ZMP.

/// One axis's state `(c, ċ, c̈)` advanced for `t` seconds under the constant jerk `j`
/// (`x̂_{k+1} = A x̂_k + B x⁽³⁾_k` of Appendix B for `t = T`).
pub fn integrate(s: [f64; 3], j: f64, t: f64) -> [f64; 3] {
    let [c, v, a] = s;
    [c + v * t + a * t * t / 2.0 + j * t * t * t / 6.0, v + a * t + j * t * t / 2.0, a + j * t]
}

/// The ZMP `c − (h/g) c̈` of one axis (Appendix B, `x^z = [1 0 −zc/g] x̂`).
pub fn zmp(s: [f64; 3], h_over_g: f64) -> f64 {
    s[0] - h_over_g * s[2]
}

/// The prediction matrices of one quantity: `N × 3` for the state, `N × N` (lower triangular,
/// row-major) for the jerks.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// `P_s`, row-major `N × 3`.
    pub s: Vec<f64>,
    /// `P_u`, row-major `N × N`, zero above the diagonal.
    pub u: Vec<f64>,
}

impl Prediction {
    fn build(n: usize, fs: impl Fn(f64) -> [f64; 3], fu: impl Fn(f64) -> f64) -> Prediction {
        let mut s = vec![0.0; 3 * n];
        let mut u = vec![0.0; n * n];
        for i in 0..n {
            s[3 * i..3 * i + 3].copy_from_slice(&fs((i + 1) as f64));
            for j in 0..=i {
                u[i * n + j] = fu((i - j) as f64);
            }
        }
        Prediction { s, u }
    }
    /// Row `i` (sample `k + 1 + i`) of `P_s`.
    pub fn s_row(&self, i: usize) -> &[f64] {
        &self.s[3 * i..3 * i + 3]
    }
    /// Row `i` of `P_u` (length `N`).
    pub fn u_row(&self, i: usize, n: usize) -> &[f64] {
        &self.u[i * n..(i + 1) * n]
    }
    /// `(P_s ĉ)_i`: the free response at sample `i`.
    pub fn free(&self, i: usize, state: [f64; 3]) -> f64 {
        let r = self.s_row(i);
        r[0] * state[0] + r[1] * state[1] + r[2] * state[2]
    }
    /// `(P_s ĉ + P_u J)_i`.
    pub fn predict(&self, i: usize, n: usize, state: [f64; 3], jerks: &[f64]) -> f64 {
        let u = self.u_row(i, n);
        self.free(i, state) + u[..=i].iter().zip(jerks).map(|(a, b)| a * b).sum::<f64>()
    }
}

/// The recursive predictions of Appendix B over `N` samples of period `T`
/// (rows `i = 1..N`, columns `j = 1..N`, `d = i − j ≥ 0`):
/// `Pps(i) = [1, iT, i²T²/2]`, `Ppu(i,j) = (1 + 3d + 3d²)T³/6`;
/// `Pvs(i) = [0, 1, iT]`, `Pvu(i,j) = (1 + 2d)T²/2` (the thesis prints the bottom-left entry
/// `(1 + 2N)T²/2`, a typo for `(2N − 1)T²/2`);
/// `Pzs(i) = [1, iT, i²T²/2 − h/g]`, `Pzu(i,j) = (1 + 3d + 3d²)T³/6 − T h/g`.
#[derive(Debug, Clone)]
pub struct Predictions {
    /// Samples `N`.
    pub n: usize,
    /// CoM position.
    pub pos: Prediction,
    /// CoM velocity.
    pub vel: Prediction,
    /// ZMP.
    pub zmp: Prediction,
}

impl Predictions {
    /// The matrices for `n` samples of period `t` and pendulum ratio `h_over_g = h/g`.
    pub fn new(n: usize, t: f64, h_over_g: f64) -> Predictions {
        let t2 = t * t / 2.0;
        let t3 = t * t * t / 6.0;
        let cubic = |d: f64| (1.0 + 3.0 * d + 3.0 * d * d) * t3;
        Predictions {
            n,
            pos: Prediction::build(n, |i| [1.0, i * t, i * i * t2], cubic),
            vel: Prediction::build(n, |i| [0.0, 1.0, i * t], |d| (1.0 + 2.0 * d) * t2),
            zmp: Prediction::build(n, |i| [1.0, i * t, i * i * t2 - h_over_g], |d| cubic(d) - t * h_over_g),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The predictions equal the step-by-step recursion of `integrate`.
    #[test]
    fn predictions_match_the_recursion() {
        let (n, t, hg) = (7, 0.1, 0.8 / 9.81);
        let p = Predictions::new(n, t, hg);
        let s0 = [0.3, -0.2, 0.5];
        let jerks: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3).sin()).collect();
        let mut s = s0;
        for i in 0..n {
            s = integrate(s, jerks[i], t);
            assert!((p.pos.predict(i, n, s0, &jerks) - s[0]).abs() < 1e-12);
            assert!((p.vel.predict(i, n, s0, &jerks) - s[1]).abs() < 1e-12);
            assert!((p.zmp.predict(i, n, s0, &jerks) - zmp(s, hg)).abs() < 1e-12);
        }
    }
}
