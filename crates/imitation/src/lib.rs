//! Motion imitation (thesis §4.2): human motion capture onto a robot.
//!
//! * [`calibration`]: the human nodes mapped onto robot frames, `ᵂT*_qi(t) = ᵂT_M · ᴹT_mi(t) ·
//!   ^{mi}T_qi` (4.4), with the scale of the leg lengths;
//! * [`retarget`]: the geometric retargeting (4.1)–(4.2) by the kinematic mode of the stack, per
//!   frame, warm-started, within the joint bounds, and its error per body;
//! * [`replay`]: an MCAP log of a retargeting, the robot and the human skeleton side by side;
//! * [`scalogram`]: the frequency analysis (Fig. 4.16): the wavelet scalogram of a trajectory and
//!   the windows where the robot lost the demonstration's oscillations.
pub mod calibration;
pub mod error;
pub mod replay;
pub mod retarget;
pub mod scalogram;

pub use calibration::{Calibration, Link, Orientation, hrp2c_cmu_links};
pub use error::{ImitationError, Result};
pub use replay::write_replay;
pub use retarget::{BodyError, RetargetOptions, Retargeted, retarget, standing};
pub use scalogram::{Detection, LostOscillation, Scalogram, lost_oscillations, scales_for};
