//! Joint position limits (3.57)–(3.58) and velocity limits (3.59)–(3.60), as inequality tasks on
//! the actuated accelerations `q̈_a` (rows `[0₆ I]`).
//!
//! Position: `(2/Δt²)(q_min − q − q̇Δt) ≤ q̈ ≤ (2/Δt²)(q_max − q − q̇Δt)`, with the preview
//! `Δt = T_s/λ_s` (here `preview`, default `10 T_s`), intersected with the exact one-period bound
//! `q + q̇ T_s + q̈ T_s² ∈ [q_min, q_max]` of semi-implicit Euler (so a limit is never crossed at
//! the next sample); velocity: `(q̇_min − q̇)/Δt ≤ q̈ ≤ (q̇_max − q̇)/Δt` (default `Δt = 5 T_s`).
//! Joints with infinite limits get no row.
use crate::error::TaskError;
use crate::task::{Space, Task, TaskContext, TaskRows};
use osid_rbd::{JointKind, Model};

fn bounded_joints(model: &Model, pos: bool) -> Vec<(usize, usize, f64, f64)> {
    let mut out = vec![];
    for j in 1..model.njoints {
        if let JointKind::Revolute { .. } | JointKind::Prismatic { .. } | JointKind::RevoluteUnbounded { .. } = model.joints[j] {
            let (iq, iv) = (model.idx_q[j], model.idx_v[j]);
            let (lo, hi) = if pos {
                if matches!(model.joints[j], JointKind::RevoluteUnbounded { .. }) {
                    continue;
                }
                (model.lower_position_limit[iq], model.upper_position_limit[iq])
            } else {
                let v = model.velocity_limit[iv];
                if !(v > 0.0) {
                    continue;
                }
                (-v, v)
            };
            if lo.is_finite() || hi.is_finite() {
                out.push((iq, iv, lo, hi));
            }
        }
    }
    out
}

pub struct JointPositionLimits {
    name: String,
    /// Preview horizon `Δt` (s); `None` = 10 control periods.
    pub preview: Option<f64>,
    /// Limits shrunk by this margin (rad or m) on each side.
    pub margin: f64,
    rows: Vec<(usize, usize, f64, f64)>,
}

impl JointPositionLimits {
    pub fn new(name: &str) -> Self {
        JointPositionLimits { name: name.into(), preview: None, margin: 0.0, rows: vec![] }
    }
    pub fn with_preview(mut self, dt: f64) -> Self {
        self.preview = Some(dt);
        self
    }
}

impl Task for JointPositionLimits {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        self.rows = bounded_joints(model, true);
        if let Some(p) = self.preview {
            if !(p > 0.0 && p.is_finite()) {
                return Err(TaskError::InvalidTask { task: self.name.clone(), reason: "preview must be > 0".into() });
            }
        }
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let dt = self.preview.unwrap_or(10.0 * ctx.dt);
        let k = 2.0 / (dt * dt);
        rows.reset(self.rows.len(), ctx.model.nv);
        let ts = ctx.dt;
        let ks = 1.0 / (ts * ts);
        for (i, &(iq, iv, lo, hi)) in self.rows.iter().enumerate() {
            let (q, v) = (ctx.q[iq], ctx.v[iv]);
            rows.a[(i, iv)] = 1.0;
            // (3.58) with the preview Δt, intersected with the exact one-period bound of the
            // semi-implicit Euler integrator, q + q̇ T_s + q̈ T_s² ∈ [q_min, q_max], so that the next
            // sample never crosses a limit (the preview alone only shapes the braking).
            rows.lo[i] = if lo.is_finite() {
                (k * (lo + self.margin - q - v * dt)).max(ks * (lo + self.margin - q - v * ts))
            } else {
                f64::NEG_INFINITY
            };
            rows.hi[i] = if hi.is_finite() {
                (k * (hi - self.margin - q - v * dt)).min(ks * (hi - self.margin - q - v * ts))
            } else {
                f64::INFINITY
            };
            if rows.lo[i] > rows.hi[i] {
                // Limits closer than the margin: aim at the middle.
                let mid = 0.5 * (rows.lo[i] + rows.hi[i]);
                rows.lo[i] = mid;
                rows.hi[i] = mid;
            }
        }
        Ok(())
    }
}

pub struct JointVelocityLimits {
    name: String,
    /// Horizon `Δt` (s); `None` = 1 control period... times 5 for smoothness.
    pub horizon: Option<f64>,
    /// Fraction of the URDF velocity limit to use.
    pub scale: f64,
    rows: Vec<(usize, usize, f64, f64)>,
}

impl JointVelocityLimits {
    pub fn new(name: &str) -> Self {
        JointVelocityLimits { name: name.into(), horizon: None, scale: 1.0, rows: vec![] }
    }
}

impl Task for JointVelocityLimits {
    fn name(&self) -> &str {
        &self.name
    }
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }
    fn space(&self) -> Space {
        Space::Motion
    }
    fn check(&mut self, model: &Model) -> Result<(), TaskError> {
        self.rows = bounded_joints(model, false);
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let dt = self.horizon.unwrap_or(5.0 * ctx.dt);
        rows.reset(self.rows.len(), ctx.model.nv);
        for (i, &(_iq, iv, lo, hi)) in self.rows.iter().enumerate() {
            let v = ctx.v[iv];
            rows.a[(i, iv)] = 1.0;
            rows.lo[i] = (self.scale * lo - v) / dt;
            rows.hi[i] = (self.scale * hi - v) / dt;
        }
        Ok(())
    }
}
