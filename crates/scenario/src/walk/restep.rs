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
use super::{FootState, WalkingStack, side_name, swing};
use crate::heading;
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

/// A landing whose loaded points' hull covers less than this fraction of the sole (or is a
/// point or an edge) cannot carry the single support that follows: the foot re-steps.
pub const MIN_COVERAGE: f64 = 0.25;

impl WalkingStack {
    /// At an early first touch on `held` (sole coordinates; `hull` the loaded points), sole at
    /// `m`: re-steps if the planar rest would tilt the sole beyond `restep_tilt`. Returns
    /// whether it did (the foot is then swinging to the moved footprint).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn restep(&mut self, ctrl: &mut Controller, k: usize, index: usize, resteps: u8, (held, hull): (&Support, &[[f64; 2]]), m: &SE3, t: f64) -> Result<bool, ScenarioError> {
        let Some(max_tilt) = self.spec.restep_tilt else { return Ok(false) };
        let height = m.translation.z - self.ground_z;
        let tilt = landing::rest_tilt(held, &self.feet[k].corners, height);
        if tilt <= max_tilt {
            return Ok(false);
        }
        let why = format!("touched {:.3} m up on {}, rest tilt {:.1}° > {:.1}°", height, held.case().name(), tilt.to_degrees(), max_tilt.to_degrees());
        self.step_off(ctrl, k, (index, resteps), hull, m, t, why)
    }

    /// A sole about to land on `hull` (its loaded points, sole coordinates) that covers less than
    /// [`MIN_COVERAGE`] of it: re-steps off it (with re-steps on, and any left for this step).
    /// The foot may be holding part of itself already (a compliant landing): that contact and
    /// its corner tasks go, the swing tasks come back. Returns whether it re-stepped.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn restep_poor(&mut self, ctrl: &mut Controller, k: usize, (index, resteps): (usize, u8), hull: &[[f64; 2]], m: &SE3, t: f64) -> Result<bool, ScenarioError> {
        let size = self.feet[k].size;
        let cover = landing::coverage(hull, size[0], size[1]);
        if self.spec.restep_tilt.is_none() || (hull.len() >= 3 && cover >= MIN_COVERAGE) {
            return Ok(false);
        }
        let why = format!("the loaded points ({}) cover {:.0} % of the sole (< {:.0} %)", hull.len(), 100.0 * cover, 100.0 * MIN_COVERAGE);
        let (pos, _) = self.swing_names(k);
        let added = ctrl.task_mut(&pos).is_err();
        if added {
            let now = swing::Step { from: m.translation, to: m.translation, yaw_from: heading::yaw(&m.rotation), yaw_to: heading::yaw(&m.rotation), t_lift: t, t_land: t + DURATION, height: HEIGHT, lift: 0.0 };
            self.add_swing_tasks(ctrl, k, &now, t)?;
        }
        let moved = self.step_off(ctrl, k, (index, resteps), hull, m, t, why)?;
        if moved {
            self.remove_corner_tasks_except(ctrl, k, &[])?;
            let name = self.feet[k].contact.name.clone();
            if ctrl.has_contact(&name) {
                ctrl.remove_contact(&name, 0.0, t)?;
                self.events.push((EventKind::ContactRemoved, name, "re-step".into()));
            }
            self.report.retract(index);
        } else if added {
            self.remove_swing_tasks(ctrl, k)?;
        }
        Ok(moved)
    }

    /// Lifts foot `k` (sole at `m`, touching on `hull`) a little and swings it to a footprint
    /// moved off `hull` ([`landing::step_off`]), pinned in the walker. `false` when this step has
    /// no re-step left or the move would be longer than [`MAX_SHIFT`].
    #[allow(clippy::too_many_arguments)]
    fn step_off(&mut self, ctrl: &mut Controller, k: usize, (index, resteps): (usize, u8), hull: &[[f64; 2]], m: &SE3, t: f64, why: String) -> Result<bool, ScenarioError> {
        if resteps >= MAX_PER_STEP {
            return Ok(false);
        }
        let Some(shift) = landing::step_off(hull, &self.feet[k].corners, MARGIN, self.feet[k].side.sign()).filter(|s| s[0].hypot(s[1]) <= MAX_SHIFT) else { return Ok(false) };
        let w = m.rotation * Vector3::new(shift[0], shift[1], 0.0);
        let side = self.feet[k].side;
        let yaw = heading::yaw(&m.rotation);
        let to = Vector3::new(m.translation.x + w.x, m.translation.y + w.y, self.ground_z);
        let step = swing::Step { from: m.translation, to, yaw_from: yaw, yaw_to: yaw, t_lift: t, t_land: t + DURATION, height: HEIGHT, lift: 0.0 };
        // The walker's footstep pinned where the foot goes; its landing no earlier than the swing's.
        self.walker.set_footprint(side, Footstep { side, x: to.x, y: to.y, yaw });
        while self.walker.reference().swing.is_some_and(|s| s.t_land + 1e-9 < step.t_land) && self.walker.delay_landing() {}
        self.moved[k] = true;
        let (pos, rot) = self.swing_names(k);
        swing::steer(ctrl, &swing::TaskNames { position: &pos, orientation: &rot }, step.target(t), step.orientation(t))?;
        let detail = format!("{} foot: {why}: footprint moved by ({:.3}, {:.3}) m", side_name(side), w.x, w.y);
        self.events.push((EventKind::Phase, format!("step {index} re-steps"), detail));
        self.state[k] = FootState::Swing { step, index, resteps: resteps + 1 };
        Ok(true)
    }
}
