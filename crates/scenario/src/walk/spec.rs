//! The `[walking]` section of a scenario: which contacts are the feet, which tasks the walking
//! stack drives, the gait (step duration, double support, step height, CoM height), optional
//! overrides of the pattern generator's parameters (the names of `osid_walking::WalkingParams`),
//! and the velocity-command timeline.
//!
//! ```toml
//! [walking]
//! left = "left_foot"          # foot contacts ([[contacts]], rectangles)
//! right = "right_foot"
//! com = "com"                 # a com task masked to x-y: the WPG's CoM (the waist holds the height)
//! waist = "waist"             # optional se3 task: height, roll, pitch (and heading, if masked in)
//! swing_level = 4             # level of the swing foot's interpolation and orientation tasks
//! step_duration = 0.8
//! double_support = 0.1
//! step_height = 0.05
//! commands = [ { at = 0.5, vx = 0.2 }, { at = 12.0, vx = 0.1, wz = 0.3 }, { at = 18.0 } ]
//! ```
use serde::Deserialize;
use toml::Spanned;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkingSpec {
    /// The left and right foot contacts (names under `[[contacts]]`, rectangles: their size is
    /// the sole the WPG's ZMP polygons and the landing corners use).
    pub left: Spanned<String>,
    pub right: Spanned<String>,
    /// The com task whose reference the stack sets every tick.
    pub com: Spanned<String>,
    /// An se3 task on the waist: the stack holds its height, roll and pitch and turns its yaw
    /// with the WPG's heading.
    #[serde(default)]
    pub waist: Option<Spanned<String>>,
    /// Level of the swing-foot tasks the stack adds and removes (and of the landing corner tasks).
    pub swing_level: i32,
    /// Stiffness of the swing sole's orientation task (kv = 2√kp).
    #[serde(default = "d_swing_kp")]
    pub swing_kp: f64,
    /// Apex of the swing foot above the higher of its two footprints (m).
    #[serde(default = "d_step_height")]
    pub step_height: f64,
    /// A step: double support then single support (s).
    #[serde(default = "d_step_duration")]
    pub step_duration: f64,
    #[serde(default = "d_double_support")]
    pub double_support: f64,
    /// Standing still before the first lift-off (s; default one step).
    pub initial_double_support: Option<f64>,
    /// The pendulum's height (m; default the CoM height at the initial state).
    pub com_height: Option<f64>,
    pub mpc_period: Option<f64>,
    pub horizon: Option<usize>,
    pub step_max_forward: Option<f64>,
    pub step_max_backward: Option<f64>,
    pub step_min_width: Option<f64>,
    pub step_max_width: Option<f64>,
    /// Lateral distance between the feet's centers when standing (default: the initial one).
    pub step_nominal_width: Option<f64>,
    pub step_max_yaw: Option<f64>,
    pub zmp_margin: Option<f64>,
    pub weight_jerk: Option<f64>,
    pub weight_velocity: Option<f64>,
    pub weight_zmp: Option<f64>,
    /// Compliant landing (§4.4.1): an early touch stops the foot; with one or two contact
    /// points the far corners are driven down. `false`: the swing foot goes to its footprint and
    /// the contact is added at the planned landing time, whatever touched.
    #[serde(default = "yes")]
    pub compliance: bool,
    /// A foot standing on part of its sole takes every point the plant reports touching into
    /// its support while it stands (`WalkingStack::grow_stance`): a rigid sole on four coplanar
    /// points carries its load on any three, and the three loaded at the landing may be a
    /// triangle of a larger support. `false`: the support stays the landing's loaded points.
    #[serde(default = "yes")]
    pub grow_support: bool,
    /// Foothold selection on the scene's stones (`walk::foothold`, a policy): each footstep is
    /// moved by at most a few centimetres to where the sole is mostly on one level.
    #[serde(default)]
    pub foothold: bool,
    /// A vertical first stage of the swing (s; default 0, none): the sole rises to 70 % of the
    /// step height above its footprint before moving on (`swing::Step::lift`).
    #[serde(default)]
    pub swing_lift: f64,
    /// Re-step (compliant landing, a policy of this stack): a first touch on a point or an edge
    /// whose planar rest on the ground would tilt the sole by more than this (rad) lifts the
    /// foot again and lands it on a footprint moved off what it touched (`walk::restep`).
    /// Default: none (the §4.4.1 landing whatever the tilt).
    #[serde(default)]
    pub restep_tilt: Option<f64>,
    /// Vision-aided landing (§4.4.4, `walk::vision`): the swing's final target height is the
    /// ground reconstructed from the head camera under the footprint. Default off (the flat
    /// ground's height).
    #[serde(default)]
    pub vision: bool,
    /// The vision options (absent: the defaults). When the map is fused (`walk::vision`):
    /// `"before"` (default) the run, from frames along
    /// a straight walk ahead; `"during"` the run, on a worker thread, from the head camera's
    /// placement at camera rate.
    pub vision_fusion: Option<Spanned<String>>,
    /// The camera's frame in the robot model (default `head_camera`).
    pub vision_camera: Option<Spanned<String>>,
    /// The camera's tilt down from that frame's optical axis (rad, default 0.8: it sees the
    /// ground from ~0.56 m ahead of the head of hrp2c; 1.2 from ~0.1 m).
    pub vision_tilt: Option<Spanned<f64>>,
    /// The TSDF's voxel edge (m, default 0.01); the grid must fit the memory cap (256 MiB).
    pub vision_voxel: Option<Spanned<f64>>,
    /// A sensed normal force on the swing foot above this is a touch (N).
    #[serde(default = "d_touch_force")]
    pub touch_force: f64,
    /// The velocity command, piecewise constant from each entry's `at` (robot heading frame).
    #[serde(default)]
    pub commands: Vec<CommandSpec>,
}

/// A velocity command from time `at` on: `vx`, `vy` (m/s) in the heading frame, `wz` (rad/s).
/// All zero (the default) means stop: the walker ends in double support.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandSpec {
    pub at: f64,
    #[serde(default)]
    pub vx: f64,
    #[serde(default)]
    pub vy: f64,
    #[serde(default)]
    pub wz: f64,
}

fn d_swing_kp() -> f64 {
    200.0
}
fn d_step_height() -> f64 {
    0.05
}
fn d_step_duration() -> f64 {
    0.8
}
fn d_double_support() -> f64 {
    0.1
}
fn d_touch_force() -> f64 {
    5.0
}
fn yes() -> bool {
    true
}

impl WalkingSpec {
    /// The checks that need no model: positive durations and heights, commands in time order.
    pub fn validate(&self, duration: f64) -> Result<(), String> {
        let positive = [
            ("step_duration", self.step_duration),
            ("step_height", self.step_height),
            ("swing_kp", self.swing_kp),
            ("touch_force", self.touch_force),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("walking.{name} must be finite and > 0, got {v}"));
            }
        }
        if let Some(a) = self.restep_tilt
            && !(a.is_finite() && a > 0.0 && a < std::f64::consts::FRAC_PI_2)
        {
            return Err(format!("walking.restep_tilt must be in (0, π/2) rad, got {a}"));
        }
        let single = self.step_duration - self.double_support;
        if !(self.swing_lift.is_finite() && self.swing_lift >= 0.0 && self.swing_lift < 0.5 * single) {
            return Err(format!("walking.swing_lift must be in [0, half the single support {single}), got {}", self.swing_lift));
        }
        if !(self.double_support.is_finite() && self.double_support >= 0.0 && self.double_support < self.step_duration) {
            return Err(format!("walking.double_support must be in [0, step_duration), got {}", self.double_support));
        }
        let mut last = f64::NEG_INFINITY;
        for c in &self.commands {
            if !(c.at.is_finite() && c.at >= 0.0 && c.at <= duration) {
                return Err(format!("walking.commands: time {} s is out of range [0, duration = {duration} s]", c.at));
            }
            if c.at < last {
                return Err(format!("walking.commands: times must increase ({} s after {last} s)", c.at));
            }
            if ![c.vx, c.vy, c.wz].iter().all(|x| x.is_finite()) {
                return Err(format!("walking.commands: the command at {} s is not finite", c.at));
            }
            last = c.at;
        }
        Ok(())
    }

    /// The pattern generator's parameters: its defaults, the gait and sole given here, and
    /// the overrides.
    pub fn params(&self, foot: [f64; 2], com_height: f64, nominal_width: f64) -> osid_walking::WalkingParams {
        let mut p = osid_walking::WalkingParams {
            com_height: self.com_height.unwrap_or(com_height),
            single_support: self.step_duration - self.double_support,
            double_support: self.double_support,
            initial_double_support: self.initial_double_support.unwrap_or(self.step_duration),
            foot_length: foot[0],
            foot_width: foot[1],
            step_nominal_width: self.step_nominal_width.unwrap_or(nominal_width),
            ..Default::default()
        };
        let overrides = [
            (&mut p.mpc_period, self.mpc_period),
            (&mut p.step_max_forward, self.step_max_forward),
            (&mut p.step_max_backward, self.step_max_backward),
            (&mut p.step_min_width, self.step_min_width),
            (&mut p.step_max_width, self.step_max_width),
            (&mut p.step_max_yaw, self.step_max_yaw),
            (&mut p.zmp_margin, self.zmp_margin),
            (&mut p.weight_jerk, self.weight_jerk),
            (&mut p.weight_velocity, self.weight_velocity),
            (&mut p.weight_zmp, self.weight_zmp),
        ];
        for (dst, v) in overrides {
            if let Some(v) = v {
                *dst = v;
            }
        }
        if let Some(n) = self.horizon {
            p.horizon = n;
        }
        p
    }
}
