//! Tools a planner needs around the whole-body stack, from the thesis's CHIMP work (§4.6):
//!
//! * [`mobility`]: the Chebychev–Grübler–Kutzbach mobility of a closed-chain posture (4.10),
//!   beside the instantaneous mobility `nv − rank J_c` of the same posture;
//! * [`posture_change`]: the torso pose that makes a limb posture feasible, by gradient descent
//!   on the feasibility cost (4.11)–(4.13), and the frontal limbs moved back until the CoM is
//!   over the rear support (the four-to-two-limb change of §4.6.2);
//! * [`mstop`]: the speed, turn-rate and acceleration bounds under which a sudden stop does not
//!   tip the robot (4.14)–(4.21);
//! * [`polygon`] and [`balance_point`]: the static margin `C(p)` of a CoM point (4.22) and the
//!   point that maximizes it (4.23), exactly as a linear program solved by osid-hqp (the
//!   Chebyshev centre) and by the thesis's barrier gradient method (4.24).
pub mod balance_point;
pub mod error;
pub mod mobility;
pub mod mstop;
pub mod polygon;
pub mod posture_change;

pub use balance_point::{BalancePoint, GradientOptions, chebyshev_centre, gradient_balance_point};
pub use error::{Result, StabilityError};
pub use mobility::{ContactJoint, Mobility, grubler, posture_mobility};
pub use polygon::SupportPolygon;

/// The README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
