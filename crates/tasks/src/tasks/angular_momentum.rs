//! Centroidal angular-momentum task: the angular part of the centroidal momentum
//! `h_g = A_g(q) q̇` (linear and angular momentum about the CoM, world axes) follows
//! `L̇* = L̇_ref − k_p (L − L_ref)`:
//!
//! ```text
//! A_g,ang q̈ = L̇* − (Ȧ_g q̇)_ang
//! ```
//!
//! Momentum is a velocity-level quantity, so the reference is first order (one gain). With
//! `L_ref = 0` it damps the whole-body rotation about the CoM, the regulation balance
//! controllers put below the CoM task. The task keeps its own rbd workspace for `A_g` and its
//! drift (the controller's holds the frame kinematics only).
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use nalgebra::Vector3;
use osid_rbd::{Data, Model};

pub struct AngularMomentum {
    name: String,
    /// Target momentum `L_ref` (world axes, kg·m²/s); constant, so `L̇_ref = 0`.
    pub target: Vector3<f64>,
    /// Gain `k_p` (1/s).
    pub kp: f64,
    /// Selected axes `[x, y, z]`.
    pub mask: [bool; 3],
    data: Option<Data>,
    err: Vec<f64>,
}

impl AngularMomentum {
    pub fn new(name: &str, target: Vector3<f64>, kp: f64) -> AngularMomentum {
        AngularMomentum { name: name.into(), target, kp, mask: [true; 3], data: None, err: Vec::with_capacity(3) }
    }
    pub fn with_mask(mut self, mask: [bool; 3]) -> Self {
        self.mask = mask;
        self
    }
}

impl Task for AngularMomentum {
    fn name(&self) -> &str {
        &self.name
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        if !self.mask.iter().any(|m| *m) {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "empty mask".into() });
        }
        if !(self.kp.is_finite() && self.kp >= 0.0) || !self.target.iter().all(|x| x.is_finite()) {
            return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "kp must be finite and ≥ 0, the target finite".into() });
        }
        self.data = Some(model.create_data());
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let data = self.data.get_or_insert_with(|| ctx.model.create_data());
        let (h, dh) = osid_rbd::centroidal_momentum_drift(ctx.model, data, ctx.q, ctx.v)?;
        let e = h.angular - self.target;
        self.err.clear();
        let m = self.mask.iter().filter(|b| **b).count();
        rows.reset(m, ctx.model.nv);
        let mut i = 0;
        for k in (0..3).filter(|&k| self.mask[k]) {
            self.err.push(e[k]);
            rows.a.row_mut(i).copy_from(&data.Ag.row(3 + k));
            rows.set_eq(i, -self.kp * e[k] - dh.angular[k]);
            i += 1;
        }
        Ok(())
    }
    fn error(&self) -> &[f64] {
        &self.err
    }
}
