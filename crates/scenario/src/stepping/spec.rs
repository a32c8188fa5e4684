//! The `[stepping]` section of a scenario: the capture-point task whose polygon the stepping
//! policy (§4.5.2) sets, the feet that may step, the extended polygon (Fig. 4.38) and the step.
//!
//! ```toml
//! [stepping]
//! capture_point = "balance"          # a capture_point task (its polygon is set by the stack)
//! feet = ["right_foot", "left_foot"] # rectangle contacts that may step (the closer to the CP lifts)
//! swing_level = 4                    # level of the swing foot's interpolation and orientation tasks
//! step_height = 0.05                 # stage 1 ends at this height above the ground (m)
//! reach = [0.3, 0.15]                # how far a sole's centre can move, along / across the sole (m)
//! margin = 0.01                      # the extended and the new support polygon shrunk by this (m)
//! lift_duration = 0.25               # stage 1's interpolation horizon (s)
//! descent_duration = 0.45            # stage 2's (s)
//! landing_ramp = 0.05                # the landed foot's contact force ramp (s)
//! min_width = 0.17                   # the step's centre at least this far across the stance sole (m)
//! trigger_margin = 0.0               # step once the CP is this close to the real polygon's edge (m)
//! ```
use serde::Deserialize;
use toml::Spanned;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteppingSpec {
    /// The `capture_point` task bounded by the extended polygon, then by the new support.
    pub capture_point: Spanned<String>,
    /// The foot contacts (names under `[[contacts]]`, rectangles) that may step; the support
    /// polygon is that of every active rectangle contact among them and the others declared.
    pub feet: Spanned<Vec<String>>,
    /// Level of the swing tasks (below the capture point, e.g. below the reach).
    pub swing_level: i32,
    #[serde(default = "d_swing_kp")]
    pub swing_kp: f64,
    #[serde(default = "d_step_height")]
    pub step_height: f64,
    /// The reachable footprint region of each stepping foot: its sole's centre moved by up to
    /// `reach[0]` along the sole (forward, backward) and `reach[1]` across it (m).
    pub reach: [f64; 2],
    #[serde(default = "d_margin")]
    pub margin: f64,
    #[serde(default = "d_lift")]
    pub lift_duration: f64,
    #[serde(default = "d_descent")]
    pub descent_duration: f64,
    #[serde(default = "d_ramp")]
    pub landing_ramp: f64,
    /// Sensed normal force on the swing foot's body that counts as a touch (N).
    #[serde(default = "d_touch")]
    pub touch_force: f64,
    /// The step's centre is kept at least this far from the stance sole's, across it (m).
    #[serde(default = "d_min_width")]
    pub min_width: f64,
    /// A step starts once the CP is closer than this to the real support polygon's edge, inside
    /// it (m; 0: when it leaves the polygon, as in §4.5.2). A push's CP moves fast: stepping a
    /// little early leaves the swing foot the time the CP takes to cross the margin.
    #[serde(default)]
    pub trigger_margin: f64,
}

fn d_swing_kp() -> f64 {
    100.0
}
fn d_step_height() -> f64 {
    0.05
}
fn d_margin() -> f64 {
    0.01
}
fn d_lift() -> f64 {
    0.25
}
fn d_descent() -> f64 {
    0.45
}
fn d_ramp() -> f64 {
    0.05
}
fn d_touch() -> f64 {
    20.0
}
fn d_min_width() -> f64 {
    0.17
}

impl SteppingSpec {
    /// Values that need no model.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [("step_height", self.step_height), ("lift_duration", self.lift_duration), ("descent_duration", self.descent_duration), ("swing_kp", self.swing_kp), ("touch_force", self.touch_force)];
        for (n, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!("stepping.{n}: must be a positive number, got {x}"));
            }
        }
        let nonneg = [("reach", self.reach[0]), ("reach", self.reach[1]), ("margin", self.margin), ("landing_ramp", self.landing_ramp), ("min_width", self.min_width), ("trigger_margin", self.trigger_margin)];
        for (n, x) in nonneg {
            if !(x.is_finite() && x >= 0.0) {
                return Err(format!("stepping.{n}: must be finite and ≥ 0, got {x}"));
            }
        }
        if self.feet.get_ref().is_empty() {
            return Err("stepping.feet: name at least one foot contact".into());
        }
        Ok(())
    }
}
