//! The four-limb to two-limb posture change (§4.6.2, part 1): with the elbow and knee points
//! `k_i` fixed by the tracks, find the torso pose for which every shoulder or hip `s_i` (fixed in
//! the torso) can be joined to its `k_i` by the limb length `l_i`, then move the frontal limbs
//! backward until the CoM is over the rear support.
//!
//! The thesis names the torso's coordinates in its own frame, whose x axis (back to front of the
//! torso) is roughly vertical in the four-limb posture: `(y_t, z_t)` are given and the unknowns
//! are `X = (x_t, θx, θy, θz)`, four unknowns for four distance constraints, consistent with the
//! posture's mobility of 2 (4.10). Here the torso's position is `p = p_fixed + x_t a` with the
//! free direction `a` a world unit vector (the vertical for the four-limb posture) and
//! `p_fixed` the given part; the rotation is `R = R_z(θz) R_y(θy) R_x(θx)`. The cost is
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
    /// The torso position's given part `p_fixed` (world).
    pub torso_fixed: Vector3<f64>,
    /// The free direction `a` of the torso's position (world, unit): `p = p_fixed + x_t a`.
    pub free_axis: Vector3<f64>,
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
        DescentOptions { tol: 1e-5, max_iterations: 50_000 }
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
        finite("limb lengths", &self.lengths)?;
        finite("torso position", self.torso_fixed.as_slice())?;
        finite("free axis", self.free_axis.as_slice())?;
        if (self.free_axis.norm() - 1.0).abs() > 1e-9 {
            return Err(StabilityError::Invalid("the free axis must be a unit vector".into()));
        }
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
        (self.torso_fixed + x[0] * self.free_axis, r)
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

    /// `∂s_i/∂X` (3 × 4): the free axis, then the rotation's three partial derivatives.
    fn attachment_jacobian(&self, i: usize, x: &Vector4<f64>) -> nalgebra::Matrix3x4<f64> {
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), x[1]);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), x[2]);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), x[3]);
        let s = self.attach[i];
        let d_x = rz * ry * Vector3::x().cross(&(rx * s));
        let d_y = rz * Vector3::y().cross(&(ry * rx * s));
        let d_z = Vector3::z().cross(&(rz * ry * rx * s));
        let mut j = nalgebra::Matrix3x4::zeros();
        j.set_column(0, &self.free_axis);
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

/// How moving the frontal limbs back ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BackwardStatus {
    /// The CoM is at least the margin inside the rear support at the last step.
    Reached,
    /// The torso pose at this shift is infeasible (the descent's residual, m): the steps before
    /// it are the plan.
    Infeasible { step: usize, residual: f64 },
    /// The steps ran out before the CoM reached the margin.
    StepsExhausted,
}

/// The steps of moving the frontal limbs back and how it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct BackwardPlan {
    pub steps: Vec<BackwardStep>,
    pub status: BackwardStatus,
}

/// How to move the frontal limbs back: which limbs, along which horizontal world direction, by
/// how much per step, until the CoM is how far inside the rear support, in at most how many steps.
#[derive(Clone, Debug, PartialEq)]
pub struct BackwardMotion {
    pub frontal: Vec<usize>,
    pub direction: Vector2<f64>,
    pub step: f64,
    pub margin: f64,
    pub max_steps: usize,
}

/// Part 1 of the posture change (§4.6.2): shift the frontal limbs' targets by `motion.step`
/// along `motion.direction`, solving the torso pose at each shift from the last one (the first
/// from `x0`), until the CoM (the point `com` of the torso frame) is at least `motion.margin`
/// inside `rear_support`. A best effort: the plan holds the feasible steps and says whether the
/// margin was reached, a shift was infeasible, or the steps ran out.
pub fn move_frontal_back(posture: &LimbPosture, x0: Vector4<f64>, com: Vector3<f64>, rear_support: &SupportPolygon, motion: &BackwardMotion) -> Result<BackwardPlan> {
    posture.validate()?;
    let BackwardMotion { frontal, direction: backward, step, margin, max_steps } = motion.clone();
    finite("backward motion", &[backward.x, backward.y, step, margin])?;
    finite("initial torso pose", x0.as_slice())?;
    if step <= 0.0 || backward.norm() < 1e-12 || frontal.iter().any(|&i| i >= posture.attach.len()) {
        return Err(StabilityError::Invalid("a positive step, a non-zero direction and frontal limbs among the posture's".into()));
    }
    let dir = Vector3::new(backward.x, backward.y, 0.0).normalize();
    let mut p = posture.clone();
    let mut x = x0;
    let mut steps = Vec::new();
    for k in 0..=max_steps {
        let torso = match p.solve(x, &DescentOptions::default()) {
            Ok(t) => t,
            Err(StabilityError::Infeasible { cost, .. }) => return Ok(BackwardPlan { steps, status: BackwardStatus::Infeasible { step: k, residual: cost } }),
            Err(e) => return Err(e),
        };
        x = torso.x;
        let (t, r) = p.torso(&x);
        let c = t + r * com;
        let com_margin = rear_support.margin(Vector2::new(c.x, c.y));
        steps.push(BackwardStep { shift: k as f64 * step, torso, com_margin });
        if com_margin >= margin {
            return Ok(BackwardPlan { steps, status: BackwardStatus::Reached });
        }
        for &i in &frontal {
            p.targets[i] += step * dir;
        }
    }
    Ok(BackwardPlan { steps, status: BackwardStatus::StepsExhausted })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A box torso with four limbs; the targets are placed at the limb lengths from a known pose.
    pub(crate) fn posture_from(x_star: Vector4<f64>) -> LimbPosture {
        let attach = vec![Vector3::new(0.3, 0.2, 0.0), Vector3::new(0.3, -0.2, 0.0), Vector3::new(-0.3, 0.15, 0.0), Vector3::new(-0.3, -0.15, 0.0)];
        let mut p = LimbPosture { attach, targets: vec![Vector3::zeros(); 4], lengths: vec![0.35, 0.35, 0.4, 0.4], torso_fixed: Vector3::new(0.0, 0.0, 0.5), free_axis: Vector3::x() };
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
        assert!(sol.residual < 1e-5);
        // independent check of feasibility: the distances from scratch
        let (t, r) = p.torso(&sol.x);
        for i in 0..4 {
            assert!(((t + r * p.attach[i] - p.targets[i]).norm() - p.lengths[i]).abs() < 1e-5);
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

    #[test]
    fn moving_the_front_limbs_back_reports_feasible_steps_and_how_it_ended() {
        let x_star = Vector4::new(0.0, 0.0, 0.0, 0.0);
        let p = posture_from(x_star);
        let rear = SupportPolygon::hull(&[[-0.6, -0.3], [-0.2, -0.3], [-0.2, 0.3], [-0.6, 0.3]]).unwrap();
        let motion = BackwardMotion { frontal: vec![0, 1], direction: Vector2::new(-1.0, 0.0), step: 0.01, margin: 0.05, max_steps: 3 };
        let plan = move_frontal_back(&p, x_star, Vector3::zeros(), &rear, &motion).unwrap();
        assert_eq!(plan.status, BackwardStatus::StepsExhausted);
        assert_eq!(plan.steps.len(), 4);
        for (k, s) in plan.steps.iter().enumerate() {
            assert!((s.shift - 0.01 * k as f64).abs() < 1e-15);
            let mut moved = p.clone();
            for i in [0, 1] {
                moved.targets[i].x -= s.shift;
            }
            assert!(moved.residual(&s.torso.x) < 1e-5, "step {k} is not feasible");
        }
        // far enough back the arms cannot reach: infeasible, with the feasible steps kept
        let far = BackwardMotion { step: 0.25, max_steps: 10, ..motion.clone() };
        let plan = move_frontal_back(&p, x_star, Vector3::zeros(), &rear, &far).unwrap();
        assert!(matches!(plan.status, BackwardStatus::Infeasible { step, .. } if step == plan.steps.len()), "{:?}", plan.status);
        // the CoM already inside: reached at once
        let inside = move_frontal_back(&p, x_star, Vector3::new(-0.4, 0.0, 0.0), &rear, &motion).unwrap();
        assert_eq!((inside.status, inside.steps.len()), (BackwardStatus::Reached, 1));
        let bad = BackwardMotion { step: 0.0, ..motion };
        assert!(matches!(move_frontal_back(&p, x_star, Vector3::zeros(), &rear, &bad), Err(StabilityError::Invalid(_))));
    }
}
