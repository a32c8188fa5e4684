//! What a capture-point step did (§4.5.3's timings: the step at 0.27 s, the CP bounded by
//! 1.0 s, the touchdown at 1.10 s in the thesis's run).
use super::polygon;

/// The step of a `[stepping]` run (times in s, `None`: did not happen).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// The foot contact that stepped.
    pub foot: Option<String>,
    /// The capture point left the real support polygon (the loss of balance).
    pub t_cp_exit: Option<f64>,
    /// Lift-off (stage 1), the end of stage 1, touchdown (sensed from the plant).
    pub t_lift: Option<f64>,
    pub t_stage2: Option<f64>,
    pub t_land: Option<f64>,
    /// The CoM's ground projection left the initial real support polygon (before the touchdown).
    pub t_com_exit: Option<f64>,
    /// The capture point inside the new support polygon, for good (from then to the end).
    pub t_cp_inside_new: Option<f64>,
    /// Where the stepping sole landed (world x-y) and the CP's margin inside the new support
    /// polygon at touchdown (m, negative = outside).
    pub landing: Option<[f64; 2]>,
    pub cp_margin_at_land: Option<f64>,
    /// The largest distance of the CP outside the extended polygon, before the touchdown (m).
    pub max_cp_outside_extended: f64,
}

impl StepReport {
    /// Per tick: the CoM and CP against the polygons in force.
    pub(super) fn observe(&mut self, t: f64, com: [f64; 2], cp: [f64; 2], real: &[[f64; 2]], extended: &[[f64; 2]], landed: bool) {
        if landed {
            let inside = polygon::inside_margin(real, cp) >= 0.0;
            match (inside, self.t_cp_inside_new) {
                (true, None) => self.t_cp_inside_new = Some(t),
                (false, Some(_)) => self.t_cp_inside_new = None,
                _ => {}
            }
            return;
        }
        if self.t_com_exit.is_none() && polygon::inside_margin(real, com) < 0.0 {
            self.t_com_exit = Some(t);
        }
        self.max_cp_outside_extended = self.max_cp_outside_extended.max(-polygon::inside_margin(extended, cp));
    }

    /// One line for the run's report.
    pub fn line(&self) -> String {
        let f = |x: Option<f64>| x.map_or("never".to_string(), |t| format!("{t:.3} s"));
        format!(
            "step ({}): CP left the support at {}, lift-off {}, stage 2 {}, touchdown {} at {}, CoM left the support {}, CP inside the new support from {}; CP at most {:.1} mm outside the extended polygon",
            self.foot.as_deref().unwrap_or("none"),
            f(self.t_cp_exit),
            f(self.t_lift),
            f(self.t_stage2),
            f(self.t_land),
            self.landing.map_or("-".to_string(), |p| format!("({:.3}, {:.3}) m, CP {:.1} mm inside", p[0], p[1], self.cp_margin_at_land.unwrap_or(f64::NAN) * 1e3)),
            f(self.t_com_exit),
            f(self.t_cp_inside_new),
            self.max_cp_outside_extended.max(0.0) * 1e3
        )
    }
}
