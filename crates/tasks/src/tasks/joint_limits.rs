//! Joint position limits (3.57)–(3.58) and velocity limits (3.59)–(3.60), as inequality tasks on
//! the actuated accelerations `q̈_a` (rows `[0₆ I]`).
//!
//! Position, per joint, with the limits shrunk by the margin `m` (`q̄_min = q_min + m`,
//! `q̄_max = q_max − m`; `m` is clamped to a quarter of the range), the preview
//! `Δt = T_s/λ_s` (here `preview`, default `10 T_s`), `k = 2/Δt²` and `k_s = 1/T_s²`.
//! The preview (braking) bound brakes towards the shrunk limits `q̄`; the one-period bound and
//! the "beyond a limit" cases below are at the URDF limits `q_min`, `q_max` (with `m = 0` the two
//! coincide). The margin is thus a buffer: a tracking error that carries a joint past `q̄` (a
//! contact landing, the simulator's or the robot's torque tracking) meets the soft, critically
//! damped preview bound, which brings it back smoothly, and not the one-period bound, whose
//! stiffness `1/T_s²` would ask tens of rad/s² in one tick for a micro-radian crossing (measured
//! in the armchair: a wrist 1 µrad past `q̄` at 0.05 rad/s, 49 rad/s² asked, 100 N force swings).
//! The URDF limit keeps the one-period guarantee.
//!
//! * **the braking bound.** With a damping ratio ζ and `c = √2 ζ Δt`, the preview bound is
//!   `k(q̄_min − q − c q̇) ≤ q̈ ≤ k(q̄_max − q − c q̇)`. With ζ = 1/√2 (`c = Δt`) this is (3.58)
//!   exactly ([`JointPositionLimits::THESIS`]). When the bound is saturated, the distance to the limit
//!   `e = q̄_max − q` obeys `ë + (2√2 ζ/Δt) ė + (2/Δt²) e = 0`. That is a second-order system
//!   with natural frequency `√2/Δt` and damping ratio ζ. (3.58)'s ζ = 0.707 overshoots by
//!   `e^{−π} ≈ 4.3 %` (the "strong rebound" of §D3.1.1): a joint braking along its bound runs
//!   into the one-period bound below. That bound's stiffness is `1/T_s²` (10⁶ at 1 kHz), so
//!   the admitted acceleration then changes by tens of rad/s² in one tick, and every contact
//!   force of the stack changes with it (measured on the ladder: 180–500 N in a tick).
//!   The default ζ = 1 ([`JointPositionLimits::CRITICAL`]) brakes without overshoot, with the same stiffness and
//!   more damping. The one-period bound is then only a safety net for tracking errors.
//! * **inside** (`q_min − ε ≤ q ≤ q_max + ε`, `ε = 1e-9`): the preview bound
//!   `k(q̄_min − q − c q̇) ≤ q̈ ≤ k(q̄_max − q − c q̇)` intersected with the exact one-period bound
//!   `q + q̇ T_s + q̈ T_s² ∈ [q_min, q_max]` of semi-implicit Euler (so a URDF limit is never crossed
//!   at the next sample), i.e. `max(k(q̄_min − q − c q̇), k_s(q_min − q − q̇T_s)) ≤ q̈ ≤
//!   min(k(q̄_max − q − c q̇), k_s(q_max − q − q̇T_s))`;
//! * **beyond a limit** (e.g. `q > q_max + ε`, after a torque-tracking error in a simulator or on
//!   the robot; excess `d = q − q_max`): the one-period bound alone would ask `k_s d + q̇/T_s`
//!   (thousands of rad/s² for a few mrad, below the other side's bound). It is clipped so that it
//!   never asks more than `a_cap = q̇_max/Δt + max(q̇, 0)/T_s`: the deceleration that stops the
//!   joint from its URDF velocity limit `q̇_max` within the preview (0 if the URDF has none), plus
//!   the stop of its outward motion within one period (what the one-period bound asks of a joint
//!   that reaches its limit at speed `q̇`); and the preview return `q + q̇Δt + ½q̈Δt² = q̄_max`
//!   is kept:
//!   `q̈ ≤ min(k(q̄_max − q − c q̇), max(k_s(q_max − q − q̇T_s), −a_cap))`.
//!   So a small excess (a tracking error, `k_s d ≤ q̇_max/Δt`) is corrected within one period as
//!   before, and a large one asks at most `max(a_cap, k(d + |q̇|Δt))`. With ideal tracking the
//!   outward motion stops within one period (no further excursion) and the joint comes back at
//!   about `q̇_max/Δt`, i.e. within `≈ √(2dΔt/q̇_max)` (measured: 4–6 ms for 5 mrad with the
//!   default 10-period preview, 35–45 ms for 15 mrad with a 0.2 s preview). The other side keeps
//!   its inside bound;
//! * **if the two sides cross** (`lo > hi`: the joint moves so fast towards one limit, or is so
//!   far beyond it, that the bound of that side is below the other side's preview bound, e.g.
//!   `k_s(q_max − q − q̇T_s) < k(q̄_min − q − c q̇)`; with a 0.2 s preview at 1 kHz, for a joint
//!   reaching its limit faster than ≈ 0.05 rad/s per rad of range), the side the joint is beyond,
//!   or else moving towards, keeps its bound and the other side keeps only its one-period bound
//!   (its preview term constrains motion towards that far limit, which is not happening), e.g.
//!   `k_s(q_min − q − q̇T_s) ≤ q̈ ≤ min(k(q̄_max − q − c q̇), k_s(q_max − q − q̇T_s))`; such a
//!   pair never crosses.
//!   (This used to be an equality at the midpoint of the crossed bounds.)
//!
//! So `lo ≤ hi` always holds, and no row is an equality unless the (margin-shrunk) range is a
//! single point. Note that the braking bounds can still be infeasible *together with the contacts*
//! (a joint in a closed chain arriving at its limit at speed, whose one-period stop the chain
//! cannot follow): the level is then met in least squares and reported infeasible by the solver.
//!
//! Velocity: `(q̇_min − q̇)/Δt ≤ q̈ ≤ (q̇_max − q̇)/Δt` (default `Δt = 5 T_s`).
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

/// Tolerance (rad or m) under which a position past a limit counts as on it (the one-period
/// bound lands exactly on the limit, up to rounding).
const BEYOND_TOL: f64 = 1e-9;

/// Acceleration bounds `(lo, hi)` of one joint (see the module doc for the formulas):
/// position `q`, velocity `v`, URDF limits `[lo, hi]` (one may be infinite), URDF velocity limit
/// `vmax` (0 or non-finite: none), margin, preview `dt` and control period `ts`. Always `lo ≤ hi`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn position_bounds(q: f64, v: f64, lo: f64, hi: f64, vmax: f64, margin: f64, dt: f64, ts: f64, zeta: f64) -> (f64, f64) {
    let m = margin.max(0.0).min(0.25 * (hi - lo));
    // The preview brakes towards the limits shrunk by the margin; the one-period bound and the
    // "beyond" cases are at the URDF limits (the margin is the buffer between the two).
    let (lo_u, hi_u) = (lo, hi);
    let (lo, hi) = (lo + m, hi - m);
    let k = 2.0 / (dt * dt);
    let ks = 1.0 / (ts * ts);
    // The velocity coefficient of the preview bound: √2·ζ·Δt (Δt for (3.58), ζ = 1/√2).
    // (3.58) exactly (not √2·(1/√2)·Δt, which rounds differently) for the thesis' ζ.
    let c = if zeta == JointPositionLimits::THESIS { dt } else { std::f64::consts::SQRT_2 * zeta * dt };
    // Preview (3.58) and one-period bounds of each side (±∞ for an infinite limit).
    let side = |lim: f64, lim_u: f64| if lim.is_finite() { (k * (lim - q - v * c), ks * (lim_u - q - v * ts)) } else { (lim, lim) };
    let (lo_p, lo_s) = side(lo, lo_u);
    let (hi_p, hi_s) = side(hi, hi_u);
    // Beyond a limit: the one-period bound clipped to the demand a_cap = q̇_max/Δt + outward
    // q̇/T_s, and at least the preview return; inside: the intersection.
    let a_ret = if vmax.is_finite() && vmax > 0.0 { vmax / dt } else { 0.0 };
    let l = if q < lo_u - BEYOND_TOL { lo_p.max(lo_s.min(a_ret + (-v).max(0.0) / ts)) } else { lo_p.max(lo_s) };
    let h = if q > hi_u + BEYOND_TOL { hi_p.min(hi_s.max(-a_ret - v.max(0.0) / ts)) } else { hi_p.min(hi_s) };
    if l <= h {
        return (l, h);
    }
    // The sides cross: the side the joint is beyond, or else moving towards, keeps its bound; the
    // other side drops its preview term (the `min`/`max` only matter for absurd velocities).
    let upper = if q > hi_u + BEYOND_TOL {
        true
    } else if q < lo_u - BEYOND_TOL {
        false
    } else {
        v > 0.0
    };
    if upper { (lo_s.min(h), h) } else { (l, hi_s.max(l)) }
}

pub struct JointPositionLimits {
    name: String,
    /// Preview horizon `Δt` (s); `None` = 10 control periods.
    pub preview: Option<f64>,
    /// Damping ratio ζ of the braking bound (see the module doc): [`Self::CRITICAL`] (default)
    /// never overshoots a limit; [`Self::THESIS`] (1/√2) is (3.58) as written.
    pub damping_ratio: f64,
    /// The preview brakes towards the limits shrunk by this margin (rad or m) on each side (at
    /// most a quarter of the range); the one-period bound stays at the URDF limits (module doc).
    pub margin: f64,
    rows: Vec<(usize, usize, f64, f64)>,
}

impl JointPositionLimits {
    /// Critically damped braking (ζ = 1), the default.
    pub const CRITICAL: f64 = 1.0;
    /// (3.58) as written: ζ = 1/√2.
    pub const THESIS: f64 = std::f64::consts::FRAC_1_SQRT_2;

    pub fn new(name: &str) -> Self {
        JointPositionLimits { name: name.into(), preview: None, damping_ratio: Self::CRITICAL, margin: 0.0, rows: vec![] }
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
        if !(self.damping_ratio > 0.0 && self.damping_ratio.is_finite()) {
            return Err(TaskError::InvalidTask {
                task: self.name.clone(),
                reason: format!("damping must be a finite ratio > 0, got {}", self.damping_ratio),
            });
        }
        Ok(())
    }
    fn compute(&mut self, ctx: &TaskContext<'_>, rows: &mut TaskRows) -> Result<(), TaskError> {
        let dt = self.preview.unwrap_or(10.0 * ctx.dt);
        rows.reset(self.rows.len(), ctx.model.nv);
        let ts = ctx.dt;
        for (i, &(iq, iv, lo, hi)) in self.rows.iter().enumerate() {
            let (q, v) = (ctx.q[iq], ctx.v[iv]);
            rows.a[(i, iv)] = 1.0;
            let (l, h) = position_bounds(q, v, lo, hi, ctx.model.velocity_limit[iv], self.margin, dt, ts, self.damping_ratio);
            rows.lo[i] = l;
            rows.hi[i] = h;
        }
        Ok(())
    }
    /// The kinematic form: `(q̄_min − q)/dt ≤ q̇ ≤ (q̄_max − q)/dt` over the step `dt`, so that
    /// `q + q̇ dt` stays within the (margin-shrunk) limits; `rate` is not used.
    fn compute_velocity(&mut self, ctx: &TaskContext<'_>, _rate: f64, rows: &mut TaskRows) -> Result<(), TaskError> {
        rows.reset(self.rows.len(), ctx.model.nv);
        for (i, &(iq, iv, lo, hi)) in self.rows.iter().enumerate() {
            let m = self.margin.max(0.0).min(0.25 * (hi - lo));
            let q = ctx.q[iq];
            rows.a[(i, iv)] = 1.0;
            // (m ≤ a quarter of the range: the bounds never cross; a joint given beyond a limit is
            // brought back inside in one step.)
            rows.lo[i] = (lo + m - q) / ctx.dt;
            rows.hi[i] = (hi - m - q) / ctx.dt;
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
    /// The kinematic form: `s q̇_min ≤ q̇ ≤ s q̇_max` (`s` = `scale`).
    fn compute_velocity(&mut self, ctx: &TaskContext<'_>, _rate: f64, rows: &mut TaskRows) -> Result<(), TaskError> {
        rows.reset(self.rows.len(), ctx.model.nv);
        for (i, &(_iq, iv, lo, hi)) in self.rows.iter().enumerate() {
            rows.a[(i, iv)] = 1.0;
            rows.lo[i] = self.scale * lo;
            rows.hi[i] = self.scale * hi;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A joint driven hard towards its upper limit (it asks +50 rad/s² throughout), integrated by
    /// semi-implicit Euler at 1 kHz with the admitted acceleration `min(50, hi)` (the bound
    /// saturated, as the hierarchy does). Returns (largest q − q_max, largest change of the
    /// admitted acceleration in one tick once braking started, ticks on which the one-period
    /// bound was the tighter one).
    fn brake(zeta: f64) -> (f64, f64, usize) {
        let (lo, hi, ts, dt) = (-1.0, 1.0, 1e-3, 0.2);
        let (mut q, mut v) = (0.0, 0.0);
        let (mut over, mut jump, mut one_period) = (f64::NEG_INFINITY, 0.0f64, 0);
        let mut prev: Option<f64> = None;
        for _ in 0..5000 {
            let (l, h) = position_bounds(q, v, lo, hi, 0.0, 0.0, dt, ts, zeta);
            assert!(l <= h);
            let a = h.min(50.0);
            let hs = (hi - q - v * ts) / (ts * ts);
            if hs < 2.0 / (dt * dt) * (hi - q - std::f64::consts::SQRT_2 * zeta * dt * v) {
                one_period += 1;
            }
            if a < 50.0 {
                if let Some(p) = prev {
                    jump = jump.max((a - p).abs());
                }
                prev = Some(a);
            }
            v += a * ts;
            q += v * ts;
            over = over.max(q - hi);
        }
        (over, jump, one_period)
    }

    #[test]
    fn critical_damping_brakes_smoothly_and_the_thesis_form_hits_the_one_period_bound() {
        let (over_c, jump_c, one_c) = brake(JointPositionLimits::CRITICAL);
        let (over_t, jump_t, one_t) = brake(JointPositionLimits::THESIS);
        eprintln!("critical: over {over_c:.3e} jump {jump_c:.3} one-period ticks {one_c}");
        eprintln!("thesis:   over {over_t:.3e} jump {jump_t:.3} one-period ticks {one_t}");
        // Neither crosses the limit (the one-period bound guarantees that)...
        assert!(over_c <= 1e-12 && over_t <= 1e-12);
        // ...but (3.58) as written overshoots its own braking schedule onto the stiff
        // one-period bound, and the admitted acceleration jumps when it does.
        assert!(one_t > 0, "the thesis form should reach the one-period bound");
        assert!(jump_t > 20.0, "jump with the thesis form: {jump_t}");
        // Critically damped: never on the one-period bound, and the admitted acceleration moves
        // by at most 1 rad/s² per tick (measured 0.71, where braking starts; thesis form: 498).
        assert_eq!(one_c, 0);
        assert!(jump_c < 1.0, "jump with critical damping: {jump_c}");
    }

    #[test]
    fn the_margin_absorbs_a_tracking_error_without_a_stiff_bound() {
        // A joint braking towards its upper limit (it asks +50 rad/s² throughout) with an outward
        // tracking error: it realizes the admitted acceleration plus 0.3 rad/s². The preview
        // brakes it to the shrunk limit 0.99; the error carries it into the margin, towards the
        // equilibrium hi − m + 0.3/k = 0.996 (k = 2/Δt² = 50). Stated bounds: the URDF limit 1.0 is
        // never crossed, the joint does enter the margin (else the test shows nothing), and the
        // admitted acceleration moves by less than 1 rad/s² per tick once braking started (the
        // one-period bound at the shrunk limit, as before, asks tens of rad/s² in one tick when
        // the joint crosses it).
        let (lo, hi, margin, ts, dt) = (-1.0, 1.0, 0.01, 1e-3, 0.2);
        let (mut q, mut v) = (0.9, 0.3);
        let (mut over_urdf, mut into_margin, mut jump) = (f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0f64);
        let mut prev: Option<f64> = None;
        for _ in 0..5000 {
            let (l, h) = position_bounds(q, v, lo, hi, 3.0, margin, dt, ts, JointPositionLimits::CRITICAL);
            assert!(l <= h);
            let a = h.min(50.0);
            if a < 50.0 {
                if let Some(p) = prev {
                    jump = jump.max((a - p).abs());
                }
                prev = Some(a);
            }
            v += (a + 0.3) * ts;
            q += v * ts;
            over_urdf = over_urdf.max(q - hi);
            into_margin = into_margin.max(q - (hi - margin));
        }
        eprintln!("margin: over the URDF limit {over_urdf:.3e}, into the margin {into_margin:.3e}, jump {jump:.3}");
        assert!(over_urdf < 0.0, "crossed the URDF limit by {over_urdf}");
        assert!(into_margin > 1e-3, "the error did not carry the joint into the margin ({into_margin})");
        assert!(jump < 1.0, "the admitted acceleration jumped by {jump} rad/s² in one tick");
    }

    #[test]
    fn bounds_never_cross() {
        for zeta in [JointPositionLimits::THESIS, JointPositionLimits::CRITICAL, 2.0] {
            for &q in &[-1.2, -1.0, -0.999, 0.0, 0.999, 1.0, 1.2] {
                for &v in &[-50.0, -3.0, -0.1, 0.0, 0.1, 3.0, 50.0] {
                    let (l, h) = position_bounds(q, v, -1.0, 1.0, 2.0, 0.01, 0.2, 1e-3, zeta);
                    assert!(l <= h, "q {q} v {v} zeta {zeta}: {l} > {h}");
                }
            }
        }
    }
}
