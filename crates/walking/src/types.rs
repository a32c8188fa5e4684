//! The vocabulary the stack reads: feet, commands, phases, the reference of a control tick,
//! the MPC's plan and the gait events.

/// A foot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The left foot.
    Left,
    /// The right foot.
    Right,
}

impl Side {
    /// The other foot.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
    /// `0` for the left foot, `1` for the right one: its place in `[left, right]` pairs.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }
    /// `+1` for the left foot, `−1` for the right one: the sign of its lateral offset from the
    /// other foot in that foot's frame (a left foot is on the left of a right foot).
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// A footprint: the sole frame on the ground (world), at the centre of the sole's rectangle,
/// `x` forward along the foot, yaw about the vertical.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footstep {
    /// Which foot.
    pub side: Side,
    /// World x (m).
    pub x: f64,
    /// World y (m).
    pub y: f64,
    /// Yaw about z (rad).
    pub yaw: f64,
}

impl Footstep {
    /// The footprint's position.
    pub fn position(&self) -> [f64; 2] {
        [self.x, self.y]
    }
    pub(crate) fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.yaw.is_finite()
    }
}

/// The user's velocity command, in the robot's heading frame: forward, leftward (m/s) and
/// turning rate (rad/s). Herdt's `Ẋ^r` (Appendix B).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VelocityCommand {
    /// Forward velocity (m/s).
    pub vx: f64,
    /// Leftward velocity (m/s).
    pub vy: f64,
    /// Yaw rate (rad/s).
    pub wz: f64,
}

impl VelocityCommand {
    /// The threshold below which a command counts as zero (a stop).
    pub const ZERO: f64 = 1e-3;
    /// `|v| < 1e-3` and `|wz| < 1e-3`: the walker stops.
    pub fn is_zero(&self) -> bool {
        self.vx.hypot(self.vy) < Self::ZERO && self.wz.abs() < Self::ZERO
    }
    pub(crate) fn is_finite(&self) -> bool {
        self.vx.is_finite() && self.vy.is_finite() && self.wz.is_finite()
    }
}

/// The support phase at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// Both feet on the ground, no step planned; the ZMP and the CoM go to the middle of the
    /// feet.
    Standing,
    /// Both feet on the ground before a lift-off.
    Double,
    /// One foot on the ground, the other swinging.
    Single {
        /// The foot on the ground.
        stance: Side,
    },
}

/// A step in progress (from lift-off to landing), for the swing-foot task.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Swing {
    /// The swinging foot.
    pub side: Side,
    /// Its footprint before the step.
    pub from: Footstep,
    /// Its planned landing footprint (re-planned every MPC period until it lands).
    pub to: Footstep,
    /// Lift-off time (s, walker clock).
    pub t_lift: f64,
    /// Landing time (s, walker clock).
    pub t_land: f64,
}

/// What the stack reads every control tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// Walker clock (s).
    pub t: f64,
    /// CoM x-y (m); its height is `com_height`.
    pub com: [f64; 2],
    /// CoM velocity x-y (m/s).
    pub com_vel: [f64; 2],
    /// CoM acceleration x-y (m/s²).
    pub com_acc: [f64; 2],
    /// ZMP of the linear inverted pendulum, `c − (h/g) c̈` (Appendix B).
    pub zmp: [f64; 2],
    /// The support phase.
    pub phase: Phase,
    /// Where the left foot is (its planned footprint; while it swings, its last one).
    pub left: Footstep,
    /// Where the right foot is.
    pub right: Footstep,
    /// The step in progress: `Some` during single support and during the double support that
    /// precedes it.
    pub swing: Option<Swing>,
    /// The robot's heading (rad): the integral of the applied yaw-rate command.
    pub heading: f64,
}

/// The last MPC solution.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// The planned future footsteps in landing order: the QP's footstep variables, then
    /// nominal placements (the regularization's target) of the slots that land beyond the
    /// horizon. While walking there are `Mpc::max_footsteps()` of them (2 with the defaults);
    /// while stopping only the final, parallel one; empty while standing.
    pub footsteps: Vec<Footstep>,
    /// The ZMP preview at the N samples.
    pub zmp: Vec<[f64; 2]>,
    /// The CoM preview at the N samples.
    pub com: Vec<[f64; 2]>,
    /// Active-set iterations of the solve.
    pub iterations: usize,
    /// Wall time of the solve (µs).
    pub solve_us: f64,
}

/// A gait event.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// A foot leaves the ground.
    Lift {
        /// Which foot.
        side: Side,
        /// When (s).
        t: f64,
    },
    /// A foot lands.
    Land {
        /// Which foot.
        side: Side,
        /// Its new footprint.
        at: Footstep,
        /// When (s).
        t: f64,
    },
    /// The walker is standing again (after a zero command).
    Stopped {
        /// When (s).
        t: f64,
    },
}

/// A command clipped to what the step limits allow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clip {
    /// The command given.
    pub requested: VelocityCommand,
    /// The command the walker uses.
    pub applied: VelocityCommand,
}
