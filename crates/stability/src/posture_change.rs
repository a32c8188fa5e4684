//! The four-limb to two-limb posture change (§4.6.2, part 1): with the elbow and knee points
//! `k_i` fixed by the tracks, find the torso pose for which every shoulder or hip `s_i` (fixed in
//! the torso) can be joined to its `k_i` by the limb length `l_i`, then move the frontal limbs
//! backward until the CoM is over the rear support.
//!
//! The torso's lateral and vertical position `(y_t, z_t)` are given; the unknowns are
//! `X = (x_t, θx, θy, θz)` (torso rotation `R = R_z(θz) R_y(θy) R_x(θx)`), four unknowns for
//! four distance constraints, consistent with the posture's mobility of 2 (4.10). The cost is
//! `c_i = (d_i − l_i)²`, `d_i = ‖s_i(X) − k_i‖` (4.11), and `X` follows its gradient,
//! `X ← X − α J_t C`, `J_t = (∂C/∂X)ᵀ` (4.12), with
//! `∂c_i/∂X = 2 (d_i − l_i)/d_i · (s_i − k_i)ᵀ ∂s_i/∂X` (4.13). The step `α > 0` is found by
//! backtracking (the cost is quartic near its zero, so a fixed step crawls).
use crate::error::{Result, StabilityError, finite};
use crate::polygon::SupportPolygon;
use nalgebra::{Rotation3, Vector2, Vector3, Vector4};

/// The limbs of a posture: attachment points in the torso frame, their targets in the world,
/// the limb lengths, and the torso's fixed lateral and vertical position.
#[derive(Clone, Debug, PartialEq)]
pub struct LimbPosture {
    pub attach: Vec<Vector3<f64>>,
    pub targets: Vec<Vector3<f64>>,
    pub lengths: Vec<f64>,
    /// `(y_t, z_t)`.
    pub torso_yz: [f64; 2],
}

/// A torso pose solved for feasibility.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorsoSolution {
    /// `(x_t, θx, θy, θz)`.
    pub x: Vector4<f64>,
    /// `max_i |d_i − l_i|` (m).
    pub residual: f64,
    pub iterations: usize,
}

/// Stopping rule of the descent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DescentOptions {
    /// Feasible when every `|d_i − l_i|` is below this (m).
    pub tol: f64,
    pub max_iterations: usize,
}

impl Default for DescentOptions {
    fn default() -> Self {
        DescentOptions { tol: 1e-6, max_iterations: 20_000 }
    }
}

impl LimbPosture {
    fn validate(&self) -> Result<()> {
        let n = self.attach.len();
        if n == 0 || self.targets.len() != n || self.lengths.len() != n {
            return Err(StabilityError::Invalid(format!(
                "{} attachment points, {} targets and {} lengths: one of each per limb, at least one limb",
                n,
                self.targets.len(),
                self.lengths.len()
            )));
        }
        for (a, t) in self.attach.iter().zip(&self.targets) {
            finite("limb points", a.as_slice())?;
            finite("limb points", t.as_slice())?;
        }
        finite("limb lengths and torso position", &[self.lengths.as_slice(), &self.torso_yz].concat())?;
        if self.lengths.iter().any(|&l| l <= 0.0) {
            return Err(StabilityError::Invalid("a limb length must be positive".into()));
        }
        Ok(())
    }

    /// The torso's placement for `X`.
    pub fn torso(&self, x: &Vector4<f64>) -> (Vector3<f64>, Rotation3<f64>) {
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), x[3])
            * Rotation3::from_axis_angle(&Vector3::y_axis(), x[2])
            * Rotation3::from_axis_angle(&Vector3::x_axis(), x[1]);
        (Vector3::new(x[0], self.torso_yz[0], self.torso_yz[1]), r)
    }

    /// `s_i(X)` in the world.
    pub fn attachment(&self, i: usize, x: &Vector4<f64>) -> Vector3<f64> {
        let (p, r) = self.torso(x);
        p + r * self.attach[i]
    }

    /// The costs `c_i = (d_i − l_i)²` (4.11).
    pub fn cost(&self, x: &Vector4<f64>) -> Vec<f64> {
        (0..self.attach.len()).map(|i| ((self.attachment(i, x) - self.targets[i]).norm() - self.lengths[i]).powi(2)).collect()
    }

    /// `max_i |d_i − l_i|`.
    pub fn residual(&self, x: &Vector4<f64>) -> f64 {
        self.cost(x).iter().map(|c| c.sqrt()).fold(0.0, f64::max)
    }

    /// `∂s_i/∂X` (3 × 4): `e_x`, then the rotation's three partial derivatives.
    fn attachment_jacobian(&self, i: usize, x: &Vector4<f64>) -> nalgebra::Matrix3x4<f64> {
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), x[1]);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), x[2]);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), x[3]);
        let s = self.attach[i];
        let d_x = rz * ry * Vector3::x().cross(&(rx * s));
        let d_y = rz * Vector3::y().cross(&(ry * rx * s));
        let d_z = Vector3::z().cross(&(rz * ry * rx * s));
        let mut j = nalgebra::Matrix3x4::zeros();
        j.set_column(0, &Vector3::x());
        j.set_column(1, &d_x);
        j.set_column(2, &d_y);
        j.set_column(3, &d_z);
        j
    }

    /// The descent direction `J_t C` of (4.12)–(4.13): the gradient of `½ ‖C‖²`.
    pub fn gradient(&self, x: &Vector4<f64>) -> Vector4<f64> {
        let mut g = Vector4::zeros();
        for i in 0..self.attach.len() {
            let e = self.attachment(i, x) - self.targets[i];
            let d = e.norm().max(1e-12);
            let c = (d - self.lengths[i]).powi(2);
            let dc = (2.0 * (d - self.lengths[i]) / d) * (e.transpose() * self.attachment_jacobian(i, x));
            g += c * dc.transpose();
        }
        g
    }

    /// Gradient descent (4.12) from `x0` to a feasible torso pose.
    pub fn solve(&self, x0: Vector4<f64>, options: &DescentOptions) -> Result<TorsoSolution> {
        self.validate()?;
        finite("initial torso pose", x0.as_slice())?;
        let half_sq = |x: &Vector4<f64>| 0.5 * self.cost(x).iter().map(|c| c * c).sum::<f64>();
        let (mut x, mut alpha) = (x0, 1.0);
        for k in 0..options.max_iterations {
            if self.residual(&x) < options.tol {
                return Ok(TorsoSolution { x, residual: self.residual(&x), iterations: k });
            }
            let (g, f) = (self.gradient(&x), half_sq(&x));
            alpha *= 4.0;
            while alpha > 1e-300 && half_sq(&(x - alpha * g)) > f - 1e-4 * alpha * g.norm_squared() {
                alpha *= 0.5;
            }
            x -= alpha * g;
        }
        let residual = self.residual(&x);
        if residual < options.tol {
            return Ok(TorsoSolution { x, residual, iterations: options.max_iterations });
        }
        Err(StabilityError::Infeasible { step: 0, cost: residual, iterations: options.max_iterations })
    }
}

/// One step of moving the frontal limbs back: their shift, the torso pose, the CoM's margin in
/// the rear support.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackwardStep {
    pub shift: f64,
    pub torso: TorsoSolution,
    pub com_margin: f64,
}

/// Part 1 of the posture change (§4.6.2): shift the frontal limbs' targets (`frontal`, indices)
/// by `step` along the world direction `backward` (horizontal), solving the torso pose at each
/// shift from the last one, until the CoM (a point `com` of the torso frame) is at least
/// `margin` inside `rear_support`. An infeasible shift, or `max_steps` shifts without reaching
/// the margin, is an error naming the step.
pub fn move_frontal_back(
    posture: &LimbPosture,
    frontal: &[usize],
    backward: Vector2<f64>,
    step: f64,
    com: Vector3<f64>,
    rear_support: &SupportPolygon,
    margin: f64,
    max_steps: usize,
) -> Result<Vec<BackwardStep>> {
    posture.validate()?;
    finite("backward motion", &[backward.x, backward.y, step, margin])?;
    if step <= 0.0 || backward.norm() < 1e-12 || frontal.iter().any(|&i| i >= posture.attach.len()) {
        return Err(StabilityError::Invalid("a positive step, a non-zero direction and frontal limbs among the posture's".into()));
    }
    let dir = Vector3::new(backward.x, backward.y, 0.0).normalize();
    let mut p = posture.clone();
    let mut x = Vector4::zeros();
    let mut out = Vec::new();
    for k in 0..=max_steps {
        let torso = p.solve(x, &DescentOptions::default()).map_err(|e| match e {
            StabilityError::Infeasible { cost, iterations, .. } => StabilityError::Infeasible { step: k, cost, iterations },
            e => e,
        })?;
        x = torso.x;
        let (t, r) = p.torso(&x);
        let c = t + r * com;
        let com_margin = rear_support.margin(Vector2::new(c.x, c.y));
        out.push(BackwardStep { shift: k as f64 * step, torso, com_margin });
        if com_margin >= margin {
            return Ok(out);
        }
        for &i in frontal {
            p.targets[i] += step * dir;
        }
    }
    Err(StabilityError::Infeasible { step: max_steps, cost: out.last().map_or(f64::NAN, |s| -s.com_margin), iterations: 0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box torso with four limbs; the targets are placed at the limb lengths from a known pose.
    pub(crate) fn posture_from(x_star: Vector4<f64>) -> LimbPosture {
        let attach = vec![Vector3::new(0.3, 0.2, 0.0), Vector3::new(0.3, -0.2, 0.0), Vector3::new(-0.3, 0.15, 0.0), Vector3::new(-0.3, -0.15, 0.0)];
        let mut p = LimbPosture { attach, targets: vec![Vector3::zeros(); 4], lengths: vec![0.35, 0.35, 0.4, 0.4], torso_yz: [0.0, 0.5] };
        let dirs = [Vector3::new(0.3, 0.1, -1.0), Vector3::new(0.3, -0.1, -1.0), Vector3::new(-0.2, 0.1, -1.0), Vector3::new(-0.2, -0.1, -1.0)];
        for i in 0..4 {
            p.targets[i] = p.attachment(i, &x_star) + p.lengths[i] * dirs[i].normalize();
        }
        p
    }

    #[test]
    fn the_gradient_matches_finite_differences() {
        let p = posture_from(Vector4::new(0.1, 0.05, -0.1, 0.2));
        let x = Vector4::new(0.05, 0.1, 0.02, 0.1);
        let g = p.gradient(&x);
        let f = |x: &Vector4<f64>| 0.5 * p.cost(x).iter().map(|c| c * c).sum::<f64>();
        for k in 0..4 {
            let h = 1e-6;
            let mut xp = x;
            xp[k] += h;
            let mut xm = x;
            xm[k] -= h;
            let fd = (f(&xp) - f(&xm)) / (2.0 * h);
            assert!((fd - g[k]).abs() < 1e-9 * (1.0 + g[k].abs()), "component {k}: {fd} vs {}", g[k]);
        }
    }

    #[test]
    fn descent_finds_the_pose_the_targets_came_from() {
        let x_star = Vector4::new(0.1, 0.05, -0.1, 0.2);
        let p = posture_from(x_star);
        let sol = p.solve(Vector4::new(0.05, 0.0, 0.0, 0.1), &DescentOptions::default()).unwrap();
        assert!(sol.residual < 1e-6);
        // independent check of feasibility: the distances from scratch
        let (t, r) = p.torso(&sol.x);
        for i in 0..4 {
            assert!(((t + r * p.attach[i] - p.targets[i]).norm() - p.lengths[i]).abs() < 1e-6);
        }
        assert!((sol.x - x_star).norm() < 1e-3, "{:?} vs {x_star:?}", sol.x);
    }

    #[test]
    fn unreachable_targets_are_infeasible() {
        let mut p = posture_from(Vector4::zeros());
        p.targets[0] += Vector3::new(0.0, 0.0, -2.0);
        let err = p.solve(Vector4::zeros(), &DescentOptions { max_iterations: 500, ..Default::default() }).unwrap_err();
        assert!(matches!(err, StabilityError::Infeasible { .. }), "{err}");
        let mut bad = posture_from(Vector4::zeros());
        bad.lengths[1] = -0.1;
        assert!(matches!(bad.solve(Vector4::zeros(), &DescentOptions::default()), Err(StabilityError::Invalid(_))));
    }
}
