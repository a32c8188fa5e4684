//! The `[imitation]` section: a recording retargeted geometrically (4.1)–(4.2) at the start of
//! the run, whose `q*(t)` the stack then tracks (§4.2's dynamic retargeting).
//!
//! ```toml
//! [imitation]
//! clip = "02_05.bvh"          # in the recordings folder ($OSID_MOCAP_DIR, else ../shared/data/mocap)
//! start = 2.0                 # clip time window (s)
//! end = 6.0
//! stride = 4                  # retarget every 4th recording frame (interpolated between)
//! blend = 1.0                 # s from the initial posture to q*(start) before the clip plays
//! posture = "posture"         # the posture task tracking q*(t) (its joints)
//! follow = [{ task = "right_hand", frame = "RARM_JOINT5", offset = [0.0, 0.0, 0.05] }]
//! track = ["RARM_JOINT5"]     # frames whose error against q*(t) the run reports
//! com = { task = "com", box = [0.03, 0.05] }
//! com_support = [{ at = 4.0, duration = 1.0, contacts = ["right_foot"] }]
//! support_yaw = true          # turn q*(t)'s support heading onto the robot's, too
//! rate = 0.5                  # play the recording at half speed
//! walk = true                 # [walking]'s commands from q*(t)'s base velocity
//! servo = { kp = 3000.0, damping = 1.0 }  # the kinematic replay instead of the stack's torques
//! ```
//!
//! A C3D clip (`clip = "trial.c3d"`) names how its markers become the calibration's nodes:
//!
//! ```toml
//! up = "z"                    # the laboratory's vertical axis ("z" or "y")
//! max_gap = 0.25              # s of a marker's gap filled (linearly, held at the ends)
//! [imitation.nodes]           # node = the mean of these markers (default: one node per marker)
//! LeftLeg = ["LKNE", "LKNM"]
//! ```
use serde::Deserialize;
use toml::Spanned;

/// The section: the clip, its window and calibration, and what the stack does with `q*(t)`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImitationSpec {
    /// Every `stride`-th recording frame is retargeted (the reference interpolates between).
    #[serde(default = "four")]
    pub stride: usize,
    /// A BVH or C3D file (by its extension), relative to [`osid_mocap::data_dir`] (absolute
    /// paths are kept).
    pub clip: Spanned<String>,
    /// C3D: the nodes, each the mean of its markers; none: one node per marker, named after it.
    pub nodes: Option<std::collections::BTreeMap<String, Vec<String>>>,
    /// C3D: the file's vertical axis, `"z"` or `"y"`.
    #[serde(default = "z")]
    pub up: Spanned<String>,
    /// C3D: the longest marker gap filled (s).
    #[serde(default = "quarter")]
    pub max_gap: f64,
    /// The clip's time window (s); after `end` the last frame is held.
    pub start: Spanned<f64>,
    pub end: Spanned<f64>,
    /// The recording frame of the calibration (4.4) (frame 0 of the CMU files is a T-pose).
    #[serde(default = "one")]
    pub calibration_frame: usize,
    /// The sole put on the floor in the calibration's reference pose.
    #[serde(default = "sole")]
    pub sole: String,
    /// Seconds over which the reference goes from the initial posture to `q*(start)`
    /// (minimum jerk); the clip plays from `t = blend`.
    #[serde(default = "blend")]
    pub blend: f64,
    /// The posture task whose targets follow `q*(t)`.
    pub posture: Spanned<String>,
    /// SE(3) tasks whose targets follow a frame of `q*(t)` (plus an offset): the hands, the
    /// free foot. A task the timeline adds later is driven once it exists.
    #[serde(default)]
    pub follow: Vec<FollowSpec>,
    /// Frames whose position error against `q*(t)` is reported (besides the followed ones).
    #[serde(default)]
    pub track: Vec<String>,
    /// The CoM pattern.
    pub com: Option<Spanned<ComPatternSpec>>,
    /// Changes of the support the CoM pattern is centred on (minimum-jerk transitions).
    #[serde(default)]
    pub com_support: Vec<SupportChange>,
    /// Move `q*(t)`'s points by the turn of its support soles' heading onto the robot's as well
    /// as by the translation of their centre: for a recording that turns (05_04's 180° step),
    /// where the robot stays facing forward.
    #[serde(default)]
    pub support_yaw: bool,
    /// The recording played at this rate (0.5: half speed), e.g. a walk slowed to the robot's
    /// stepping.
    #[serde(default = "unit")]
    pub rate: f64,
    /// The walking parts go through the pattern generator: the `[walking]` section's command
    /// timeline is `q*(t)`'s base velocity (forward, sideways, turning, in its own frame),
    /// averaged over each step duration, from the end of the blend to the end of the window, then
    /// a stop. The `[walking]` section then gives no `commands` of its own.
    #[serde(default)]
    pub walk: bool,
    /// Kinematic replay: the plant gets a joint servo's `τ_j = k_p (q*_j − q_j) − k_d,j q̇_j` on
    /// the actuated joints instead of the stack's torques (`k_p` in N·m/rad, capped on light
    /// joints at `0.1 I_j / dt²`; `k_d,j = 2 ζ √(k_p I_j)` with `ζ = damping` and `I_j = 1 /
    /// (M⁻¹)_jj` the joint's apparent inertia at the initial configuration).
    pub servo: Option<Spanned<ServoSpec>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FollowSpec {
    pub task: Spanned<String>,
    pub frame: Spanned<String>,
    /// A trajectory offset (world axes, m) added to the followed position: an edit (§4.2).
    #[serde(default)]
    pub offset: [f64; 3],
    /// Seconds over which the target goes from where the frame is when the task appears (at
    /// the start, or when the timeline adds it) to the followed one (minimum jerk).
    #[serde(default = "half")]
    pub ramp: f64,
    /// Follow `q*(t)`'s displacement rather than its position: when the task appears, the
    /// offset takes up the gap between the frame and `q*(t)`'s (a constant trajectory offset,
    /// §4.2.2), so the target starts where the frame is. For a frame whose place on the robot
    /// differs from the human's (a foot the robot stands wider with).
    #[serde(default)]
    pub relative: bool,
    /// With `relative`: the displacement scaled by this (e.g. a dancer's slide scaled to the
    /// robot's reach).
    #[serde(default = "unit")]
    pub scale: f64,
}

/// `c*(t)`: the CoM of `q*(t)` relative to the centre of `q*(t)`'s support soles, moved onto
/// the robot's support centre and clamped into `centre ± box`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComPatternSpec {
    pub task: String,
    /// Half extents (m, x and y) of the box around the support centre.
    #[serde(rename = "box")]
    pub half: [f64; 2],
}

/// From `at` (s, run time) the CoM pattern's support centre moves over `duration` to the
/// centre of `contacts`' soles.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportChange {
    pub at: f64,
    pub duration: f64,
    pub contacts: Vec<String>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoSpec {
    pub kp: f64,
    #[serde(default = "unit")]
    pub damping: f64,
}

fn four() -> usize {
    4
}
fn half() -> f64 {
    0.5
}
fn unit() -> f64 {
    1.0
}
fn one() -> usize {
    1
}
fn z() -> Spanned<String> {
    Spanned::new(0..0, "z".into())
}
fn quarter() -> f64 {
    0.25
}
fn sole() -> String {
    "r_sole".into()
}
fn blend() -> f64 {
    1.0
}

impl ImitationSpec {
    /// Numbers in range (no model needed); the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        let (s, e) = (*self.start.get_ref(), *self.end.get_ref());
        if !(s.is_finite() && e.is_finite() && s >= 0.0 && e > s) {
            return Err(format!("imitation: the window {s}..{e} s must be finite with 0 ≤ start < end"));
        }
        if self.stride == 0 || !(self.blend.is_finite() && self.blend >= 0.0) {
            return Err(format!("imitation: stride {} must be ≥ 1 and blend {} ≥ 0", self.stride, self.blend));
        }
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return Err(format!("imitation.rate: {} must be finite and > 0", self.rate));
        }
        if let Some(c) = &self.com
            && !c.get_ref().half.iter().all(|h| h.is_finite() && *h >= 0.0)
        {
            return Err("imitation.com: box half extents must be finite and ≥ 0".into());
        }
        if let Some(sv) = &self.servo {
            let ServoSpec { kp, damping } = *sv.get_ref();
            if !(kp.is_finite() && damping.is_finite() && kp >= 0.0 && damping >= 0.0) {
                return Err(format!("imitation.servo: kp {kp} and damping {damping} must be finite and ≥ 0"));
            }
        }
        for c in &self.com_support {
            if !(c.at.is_finite() && c.duration.is_finite() && c.duration >= 0.0) || c.contacts.is_empty() {
                return Err(format!("imitation.com_support at {}: needs a finite time, a duration ≥ 0 and contacts", c.at));
            }
        }
        Ok(())
    }
}
