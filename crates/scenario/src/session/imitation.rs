//! The session's side of the dynamic retargeting (§4.2): the imitation stack's tick before each
//! solve.
use super::Session;
use crate::error::ScenarioError;

impl Session {
    /// The references of `q*(t)`: posture, followed frames, CoM pattern.
    pub(super) fn imitate(&mut self) -> Result<(), ScenarioError> {
        let Some(s) = &mut self.imitation else { return Ok(()) };
        if let Err(e) = s.tick(&mut self.ctrl, self.t, &self.q) {
            let msg = format!("imitation failed at t = {:.3} s: {e}", self.t);
            self.fail(msg.clone())?;
            return Err(ScenarioError::Other(msg));
        }
        Ok(())
    }
}
