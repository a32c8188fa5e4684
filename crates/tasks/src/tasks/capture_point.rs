//! Capture-point task (3.66)–(3.68): keep the LIP capture point `ξ = c + ċ/ω`, `ω = √(g/z_c)`,
//! inside a convex polygon given by half-planes `a_kᵀ ξ ≤ b_k` (an axis-aligned box is four of
//! them), one preview step ahead:
//! `a_kᵀ c̈ ≤ k_a (b_k − a_kᵀ (c + ċ (Δt + 1/ω)))`, `k_a = 2ω / (Δt (ωΔt + 2))`,
//! with rows over the horizontal CoM Jacobian and its drift.
//!
//! [`Bounded::Com`] bounds the CoM itself instead (the limit `ω → ∞` of the same rows:
//! `a_kᵀ c̈ ≤ (2/Δt²)(b_k − a_kᵀ(c + ċΔt))`, the "CoM in the support polygon" inequality that
//! §4.5 compares the capture point with: the CoM may reach the border with a velocity it cannot
//! stop).
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use nalgebra::Vector2;

/// The point a [`CapturePoint`] task keeps in its polygon.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Bounded {
    /// The capture point `ξ = c + ċ/ω` (3.66)–(3.68).
    #[default]
    CapturePoint,
    /// The CoM's ground projection `c`.
    Com,
}

pub struct CapturePoint {
    name: String,
    pub bounded: Bounded,
    /// Half-planes `(a_k, b_k)`: `a_kᵀ ξ ≤ b_k`.
    pub halfplanes: Vec<(Vector2<f64>, f64)>,
    /// Preview `Δt` (s); `None` = the control period.
    pub preview: Option<f64>,
    pub gravity: f64,
    xi: Vec<f64>,
}

impl CapturePoint {
    /// Axis-aligned box `[lo, hi]` (the thesis's form).
    pub fn boxed(name: &str, lo: Vector2<f64>, hi: Vector2<f64>) -> Self {
        let hp = vec![(Vector2::new(1.0, 0.0), hi.x), (Vector2::new(-1.0, 0.0), -lo.x), (Vector2::new(0.0, 1.0), hi.y), (Vector2::new(0.0, -1.0), -lo.y)];
        Self::polygon(name, hp)
    }
    pub fn polygon(name: &str, halfplanes: Vec<(Vector2<f64>, f64)>) -> Self {
        CapturePoint { name: name.into(), bounded: Bounded::CapturePoint, halfplanes, preview: None, gravity: 9.81, xi: vec![0.0; 2] }
    }
    /// Counter-clockwise convex polygon vertices → half-planes.
    pub fn from_vertices(name: &str, v: &[Vector2<f64>]) -> Self {
        let mut t = Self::polygon(name, Vec::with_capacity(v.len()));
        t.set_vertices(v, 0.0);
        t
    }
    /// Replaces the polygon by the counter-clockwise convex `v`, each side moved `margin` inwards
    /// (e.g. the support polygon changing at a step, §4.5.2).
    pub fn set_vertices(&mut self, v: &[Vector2<f64>], margin: f64) {
        let n = v.len();
        self.halfplanes.clear();
        self.halfplanes.extend((0..n).map(|i| {
            let (p, q) = (v[i], v[(i + 1) % n]);
            let e = q - p;
            let a = Vector2::new(e.y, -e.x).normalize(); // outward for CCW
            (a, a.dot(&p) - margin)
        }));
    }
}

impl Task for CapturePoint {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let d = ctx.data;
        let zc = d.com[0].z;
        if !(zc > 1e-3) {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "CoM height must be positive".into() });
        }
        let dt = self.preview.unwrap_or(ctx.dt);
        let c = Vector2::new(d.com[0].x, d.com[0].y);
        let cd = Vector2::new(d.vcom.x, d.vcom.y);
        let (ka, xi, pred) = match self.bounded {
            Bounded::CapturePoint => {
                let w = (self.gravity / zc).sqrt();
                (2.0 * w / (dt * (w * dt + 2.0)), c + cd / w, c + cd * (dt + 1.0 / w))
            }
            Bounded::Com => (2.0 / (dt * dt), c, c + cd * dt),
        };
        self.xi[0] = xi.x;
        self.xi[1] = xi.y;
        rows.reset(self.halfplanes.len(), ctx.model.nv);
        for (i, (a, b)) in self.halfplanes.iter().enumerate() {
            for col in 0..ctx.model.nv {
                rows.a[(i, col)] = a.x * d.Jcom[(0, col)] + a.y * d.Jcom[(1, col)];
            }
            let drift = a.x * d.acom.x + a.y * d.acom.y;
            rows.lo[i] = f64::NEG_INFINITY;
            rows.hi[i] = ka * (b - a.dot(&pred)) - drift;
        }
        Ok(())
    }
    /// The current capture point `ξ` (the CoM's ground projection for [`Bounded::Com`]).
    fn error(&self) -> &[f64] {
        &self.xi
    }
}
