//! The session's side of walking: the stack's tick before each solve (its events to the log,
//! its failures end the run) and the walking checks at the end.
use super::{CheckResult, Session};
use crate::error::ScenarioError;
use crate::spec::Scenario;
use crate::walk::{TickInput, WalkingStack};
use osid_rbd::Model;
use osid_tasks::Controller;

/// The walking stack of `sc`, if it walks, checked against the controller's tasks.
pub(super) fn stack(sc: &Scenario, model: &Model, data: &mut osid_rbd::Data, q0: &[f64], ctrl: &mut Controller) -> Result<Option<WalkingStack>, ScenarioError> {
    if sc.spec.walking.is_none() {
        return Ok(None);
    }
    let com = osid_rbd::center_of_mass(model, data, q0, None, None)?;
    osid_rbd::forward_kinematics(model, data, q0)?;
    let mut w = WalkingStack::new(sc, model, data, com)?;
    if let Some(w) = &mut w {
        w.check(sc, ctrl)?;
    }
    Ok(w)
}

impl Session {
    /// The walking stack's tick: references, lift-offs, landings.
    pub(super) fn walk(&mut self) -> Result<(), ScenarioError> {
        let Some(w) = &mut self.walking else { return Ok(()) };
        let c = self.ctrl.data().com[0];
        let inp = TickInput { t: self.t, dt: self.dt, model: &self.model, q: &self.q, sensed: self.plant.contacts(), com: [c.x, c.y] };
        let res = w.tick(&mut self.ctrl, &inp);
        let events: Vec<_> = w.drain_events().collect();
        let failure = w.failure().map(str::to_string);
        for (kind, name, detail) in events {
            self.event(kind, &name, &detail)?;
        }
        if let Err(e) = res {
            let msg = format!("walking failed at t = {:.3} s: {e}", self.t);
            self.fail(msg.clone())?;
            return Err(ScenarioError::Other(msg));
        }
        if let Some(f) = failure {
            self.fail(f)?;
        }
        Ok(())
    }

    /// The walking report into the summary, and the `[checks]` that read it.
    pub(super) fn walking_checks(&mut self) {
        let Some(w) = &self.walking else { return };
        let r = w.report().clone();
        let c = &self.scenario.spec.checks;
        if let Some(n) = c.min_steps {
            self.summary.checks.push(CheckResult { name: "min_steps".into(), passed: r.steps() >= n, detail: format!("{} steps landed (≥ {n})", r.steps()) });
        }
        if let Some(s) = c.max_stance_slip {
            let detail = format!("stance soles moved at most {:.2} mm (≤ {:.1} mm)", r.max_stance_slip * 1e3, s * 1e3);
            self.summary.checks.push(CheckResult { name: "max_stance_slip".into(), passed: r.max_stance_slip <= s, detail });
        }
        if c.walking_stopped {
            let detail = match r.stopped_at {
                Some(t) => format!("standing in double support from {t:.3} s"),
                None => "the walker never stopped".into(),
            };
            let passed = r.stopped_at.is_some();
            self.summary.checks.push(CheckResult { name: "walking_stopped".into(), passed, detail });
        }
        self.summary.walking = Some(r);
    }
}
