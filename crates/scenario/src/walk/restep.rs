//! Re-step: a feasible answer to a first touch that cannot end planar — a policy of this
//! stack, not of the thesis (§4.4.1 rotates the sole about what it touches until it is down).
//! A sole touching a 4 cm stone across its edge would have to tilt 10–35° to rest on the
//! ground, beyond the ankle's range; the landing then diverges. When the touch's height and
//! where the touching region lies in the sole say the rest would tilt the sole by more than
//! `[walking] restep_tilt`, the foot lifts a little and lands again on a footprint moved off
//! the touched region (by the overlap plus [`MARGIN`]); the walker pins that footstep (its MPC
//! replans the CoM and the next footsteps with it) and delays the landing as needed.
//!
//! Only what the plant senses goes in: which sole points touch and their loads, the sole's
//! height; the stones' positions are not known to the controller.
use super::landing::{self, Support};
use super::{FootState, WalkingStack, side_name, swing, yaw_of};
use crate::error::ScenarioError;
use nalgebra::Vector3;
use osid_capture::EventKind;
use osid_rbd::SE3;
use osid_tasks::Controller;
use osid_walking::Footstep;

/// Clearance beyond the touched region (m).
pub const MARGIN: f64 = 0.025;
/// The longest footprint move (m): farther, the foot lands as it touched.
pub const MAX_SHIFT: f64 = 0.18;
/// The re-step swing: its duration (s) and its apex above the touch (m).
pub const DURATION: f64 = 0.3;
pub const HEIGHT: f64 = 0.02;
/// Re-steps per step at most (a second stone where the first one sent the foot: at most one more).
pub const MAX_PER_STEP: u8 = 2;

impl WalkingStack {
    /// At an early first touch on `held` (sole coordinates; `hull` the loaded points), sole at
    /// `m`: re-steps if the planar rest would tilt the sole beyond `restep_tilt`. Returns
    /// whether it did (the foot is then swinging to the moved footprint).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn restep(&mut self, ctrl: &mut Controller, k: usize, index: usize, resteps: u8, (held, hull): (&Support, &[[f64; 2]]), m: &SE3, t: f64) -> Result<bool, ScenarioError> {
        let Some(max_tilt) = self.spec.restep_tilt else { return Ok(false) };
        let height = m.translation.z - self.ground_z;
        let tilt = landing::rest_tilt(held, &self.feet[k].corners, height);
        if resteps >= MAX_PER_STEP || tilt <= max_tilt {
            return Ok(false);
        }
        let Some(shift) = landing::step_off(hull, &self.feet[k].corners, MARGIN, self.feet[k].side.sign()).filter(|s| s[0].hypot(s[1]) <= MAX_SHIFT) else { return Ok(false) };
        let w = m.rotation * Vector3::new(shift[0], shift[1], 0.0);
        let side = self.feet[k].side;
        let yaw = yaw_of(m);
        let to = Vector3::new(m.translation.x + w.x, m.translation.y + w.y, self.ground_z);
        let step = swing::Step { from: m.translation, to, yaw_from: yaw, yaw_to: yaw, t_lift: t, t_land: t + DURATION, height: HEIGHT, lift: 0.0 };
        // The walker's footstep pinned where the foot goes; its landing no earlier than the swing's.
        self.walker.set_footprint(side, Footstep { side, x: to.x, y: to.y, yaw });
        while self.walker.reference().swing.is_some_and(|s| s.t_land + 1e-9 < step.t_land) && self.walker.delay_landing() {}
        self.moved[k] = true;
        let (pos, rot) = self.swing_names(k);
        swing::steer(ctrl, &swing::TaskNames { position: &pos, orientation: &rot }, step.target(t), step.orientation(t))?;
        let detail = format!(
            "{} foot: touched {:.3} m up on {}, rest tilt {:.1}° > {:.1}°: footprint moved by ({:.3}, {:.3}) m",
            side_name(side), height, held.case().name(), tilt.to_degrees(), max_tilt.to_degrees(), w.x, w.y
        );
        self.events.push((EventKind::Phase, format!("step {index} re-steps"), detail));
        self.state[k] = FootState::Swing { step, index, resteps: resteps + 1 };
        Ok(true)
    }
}
