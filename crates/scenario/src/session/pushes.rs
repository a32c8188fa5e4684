//! Pushes: external impulses on a robot body at given times (`[[pushes]]`), the perturbations
//! a standing or walking stack must recover from (thesis §4.5). A push of impulse `I` (N·s,
//! world axes) from `at` over `duration` is the constant force `F = I / (n dt)` held on the
//! plant for the `n = max(1, round(duration / dt))` whole control ticks from tick
//! `round(at / dt)`, at a point fixed in the body, so the plant's momentum changes by exactly `I`
//! (the controller is not told: it sees the push only through the state).
//!
//! ```toml
//! [[pushes]]
//! body = "BODY"               # a link or frame of the robot
//! at = 0.5                    # s
//! duration = 0.1              # s, > 0 (default 0.1)
//! impulse = [15.0, 0.0, 0.0]  # N·s, world axes
//! point = [0.0, 0.0, 0.1]     # optional, in the body's frame (default its origin)
//! ```
use super::Session;
use crate::build;
use crate::error::ScenarioError;
use crate::spec::{Scenario, Spanned};
use nalgebra::Vector3;
use osid_capture as cap;
use osid_rbd::Model;
use osid_sim::ExternalForce;
use serde::Deserialize;

/// One `[[pushes]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PushSpec {
    /// A link (or frame) name of the robot: the push acts on the body carrying it.
    pub body: Spanned<String>,
    /// Start time (s), in `[0, duration)` of the run.
    pub at: Spanned<f64>,
    /// Length (s), > 0.
    #[serde(default = "default_duration")]
    pub duration: Spanned<f64>,
    /// Impulse (N·s, world axes).
    pub impulse: Spanned<[f64; 3]>,
    /// Application point in the frame `body` names (m); default its origin.
    #[serde(default)]
    pub point: Option<Spanned<[f64; 3]>>,
}

fn default_duration() -> Spanned<f64> {
    Spanned::new(0..0, 0.1)
}

/// The model-free checks of the pushes (times, duration, finite vectors), at their lines.
pub(crate) fn validate(sc: &Scenario) -> Result<(), ScenarioError> {
    let run = *sc.spec.duration.get_ref();
    for p in &sc.spec.pushes {
        let (at, d) = (*p.at.get_ref(), *p.duration.get_ref());
        if !(at.is_finite() && at >= 0.0 && at < run) {
            return Err(sc.err_at(&p.at, format!("push: `at` = {at} s is out of range [0, duration = {run} s)")));
        }
        if !(d.is_finite() && d > 0.0) {
            let span = if p.duration.span() == (0..0) { p.at.span() } else { p.duration.span() };
            return Err(sc.source.error_at(span, format!("push: duration must be a positive number of seconds, got {d}")));
        }
        if !p.impulse.get_ref().iter().all(|x| x.is_finite()) {
            return Err(sc.err_at(&p.impulse, format!("push: impulse must be finite, got {:?}", p.impulse.get_ref())));
        }
        if let Some(pt) = &p.point
            && !pt.get_ref().iter().all(|x| x.is_finite())
        {
            return Err(sc.err_at(pt, format!("push: point must be finite, got {:?}", pt.get_ref())));
        }
    }
    Ok(())
}

/// A push resolved on the model: its body's joint, the point in the joint's frame, the force,
/// its ticks `[start, end)` and the log's text.
struct Push {
    force: ExternalForce,
    start: usize,
    end: usize,
    body: String,
    detail: String,
}

/// The scenario's pushes and the forces held on the plant this tick.
pub(super) struct Pushes {
    pushes: Vec<Push>,
    active: Vec<bool>,
    forces: Vec<ExternalForce>,
}

impl Pushes {
    /// Resolves the bodies (an unknown one is an error at its line) and the tick ranges.
    pub(super) fn new(sc: &Scenario, model: &Model, dt: f64) -> Result<Pushes, ScenarioError> {
        let mut pushes = Vec::with_capacity(sc.spec.pushes.len());
        for p in &sc.spec.pushes {
            let frame = &model.frames[build::frame_id(sc, model, &p.body)?];
            let local = Vector3::from(p.point.as_ref().map_or([0.0; 3], |x| *x.get_ref()));
            let n = ((*p.duration.get_ref() / dt).round() as usize).max(1);
            let start = (*p.at.get_ref() / dt).round() as usize;
            let impulse = Vector3::from(*p.impulse.get_ref());
            let force = ExternalForce { joint: frame.parent_joint, point: frame.placement.act_point(&local), force: impulse / (n as f64 * dt) };
            let detail = format!("impulse {:?} N·s over {} s at {:?} (body frame)", p.impulse.get_ref(), n as f64 * dt, local.as_slice());
            pushes.push(Push { force, start, end: start + n, body: p.body.get_ref().clone(), detail });
        }
        let n = pushes.len();
        Ok(Pushes { pushes, active: vec![false; n], forces: Vec::with_capacity(n) })
    }

    pub(super) fn is_empty(&self) -> bool {
        self.pushes.is_empty()
    }

    /// Marks the pushes active at `tick`; `true` if the set changed (then [`Pushes::forces`] is
    /// the new one).
    fn update(&mut self, tick: usize) -> bool {
        let mut changed = false;
        for (p, a) in self.pushes.iter().zip(self.active.iter_mut()) {
            let now = (p.start..p.end).contains(&tick);
            changed |= now != *a;
            *a = now;
        }
        if changed {
            self.forces.clear();
            self.forces.extend(self.pushes.iter().zip(&self.active).filter(|(_, a)| **a).map(|(p, _)| p.force));
        }
        changed
    }
}

impl Session {
    /// Hands the plant the forces of the pushes active this tick (when they change) and logs a
    /// `push` event as each starts. A plant that cannot be pushed was refused at build.
    pub(super) fn apply_pushes(&mut self) -> Result<(), ScenarioError> {
        if self.pushes.is_empty() || !self.pushes.update(self.tick) {
            return Ok(());
        }
        self.plant.set_external_forces(&self.pushes.forces).map_err(|e| ScenarioError::Other(format!("push at t = {:.3} s: {e}", self.t)))?;
        for k in 0..self.pushes.pushes.len() {
            if self.pushes.pushes[k].start == self.tick {
                let (body, detail) = (self.pushes.pushes[k].body.clone(), self.pushes.pushes[k].detail.clone());
                self.event(cap::EventKind::Push, &body, &detail)?;
            }
        }
        Ok(())
    }
}

/// Refuses pushes on a plant that cannot take them (the kinematic integrator), at the first
/// push's line.
pub(super) fn check_plant(sc: &Scenario, plant: &mut dyn crate::plant::Plant) -> Result<(), ScenarioError> {
    match sc.spec.pushes.first() {
        Some(p) => plant.set_external_forces(&[]).map_err(|e| sc.err_at(&p.body, format!("push: {e}"))),
        None => Ok(()),
    }
}
