//! The session's side of capture-point stepping (§4.5.2): the stack's tick before each solve,
//! its events to the log.
use super::Session;
use crate::error::ScenarioError;
use crate::stepping::TickInput;

impl Session {
    /// The stepping stack's tick: the trigger, the swing stages, the touchdown.
    pub(super) fn step_on_capture_point(&mut self) -> Result<(), ScenarioError> {
        let Some(s) = &mut self.stepping else { return Ok(()) };
        let inp = TickInput { t: self.t, model: &self.model, q: &self.q, v: &self.v, sensed: self.plant.contacts() };
        let res = s.tick(&mut self.ctrl, &inp);
        let events: Vec<_> = s.drain_events().collect();
        for (kind, name, detail) in events {
            self.event(kind, &name, &detail)?;
        }
        if let Err(e) = res {
            let msg = format!("stepping failed at t = {:.3} s: {e}", self.t);
            self.fail(msg.clone())?;
            return Err(ScenarioError::Other(msg));
        }
        Ok(())
    }
}
