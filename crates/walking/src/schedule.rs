//! The gait schedule in MPC samples and what it implies for one horizon (§4.4, Herdt 2010 in
//! Appendix B): which foot supports the ZMP at every sample, which footsteps are variables,
//! their sides and their yaws (fixed before the QP so that it stays linear).
use crate::params::{Timing, WalkingParams};
use crate::polygon::{rectangle_corners, Polygon};
use crate::types::{Footstep, Side, VelocityCommand};

/// One step: double support over samples `(start, lift]`, single support over `(lift, land]`;
/// the swing foot lands at `land` on the step's footstep variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    pub start: u64,
    pub lift: u64,
    pub land: u64,
    pub swing: Side,
    /// The first step from standing: its double support lets the ZMP shift onto the stance.
    pub first: bool,
    /// The command is zero: this step lands parallel beside the stance foot and the walker
    /// stands.
    pub stop: bool,
}

impl Step {
    /// The first step from standing at sample `k`.
    pub fn first(k: u64, t: &Timing, swing: Side) -> Step {
        Step { start: k, lift: k + t.ids, land: k + t.ids + t.ss, swing, first: true, stop: false }
    }
    /// The step after this one (the other foot swings).
    pub fn next(&self, t: &Timing) -> Step {
        let start = self.land;
        Step { start, lift: start + t.ds, land: start + t.ds + t.ss, swing: self.swing.other(), first: false, stop: false }
    }
}

/// The walker's gait state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Gait {
    Standing,
    Walking(Step),
}

/// A foot in the QP: a footprint on the ground or a footstep variable (slot index).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Foot {
    Fixed([f64; 2]),
    Slot(usize),
}

/// The ZMP's polygon at a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Support {
    /// One sole's rectangle (rotated by `yaw`); the ZMP is pulled to its centre.
    Foot { foot: Foot, yaw: f64 },
    /// The polygon `hulls[poly]`: both (fixed) soles' hull, or a stance sole's partial support;
    /// the ZMP is pulled to `zref`.
    Hull { poly: usize, zref: [f64; 2] },
}

/// What a footstep slot is in this horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SlotUse {
    /// Lands beyond the horizon (or not at all): unconstrained, set to its guess by the
    /// regularization.
    Free,
    /// Fixed at its guess (the stop step).
    Pinned,
    /// A variable within reach of the previous footstep, in that foot's frame.
    Reach { prev: Foot, prev_yaw: f64, side: Side },
}

/// One horizon's data for [`crate::Mpc`], preallocated.
#[derive(Debug, Clone)]
pub(crate) struct Horizon {
    /// The CoM state `(c, ċ, c̈)` per axis at the period start.
    pub state: [[f64; 3]; 2],
    /// The velocity reference at each sample.
    pub vref: Vec<[f64; 2]>,
    pub support: Vec<Support>,
    pub slots: Vec<SlotUse>,
    pub slot_side: Vec<Side>,
    pub slot_yaw: Vec<f64>,
    /// Nominal placements: the pinned value, or the regularization target.
    pub slot_guess: Vec<[f64; 2]>,
    /// `[the current feet, the stance and the stop step, the stance sole's partial support]`.
    pub hulls: [Polygon; 3],
    /// A footstep landed since the last solve (the slots moved by one).
    pub shift_slots: bool,
    /// Factor on `√γ` of the ZMP rows: [`STANDING_ZMP_GAIN`] while standing, else 1.
    pub zmp_gain: f64,
}

/// While standing, the ZMP rows weigh `100 γ` (`√γ × 10`): with the walking weights the
/// velocity term (which holds the CoM still) lets the CoM creep to the middle of the feet at a
/// few mm/s; with it the CoM settles there within about a second.
pub(crate) const STANDING_ZMP_GAIN: f64 = 10.0;

impl Horizon {
    pub fn new(n: usize, m: usize) -> Horizon {
        Horizon {
            state: [[0.0; 3]; 2],
            vref: vec![[0.0; 2]; n],
            support: vec![Support::Hull { poly: 0, zref: [0.0; 2] }; n],
            slots: vec![SlotUse::Free; m],
            slot_side: vec![Side::Left; m],
            slot_yaw: vec![0.0; m],
            slot_guess: vec![[0.0; 2]; m],
            hulls: [Polygon::default(); 3],
            shift_slots: false,
            zmp_gain: 1.0,
        }
    }
}

/// `a − b` wrapped to `(−π, π]`.
pub(crate) fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI { d - std::f64::consts::TAU } else { d }
}

fn rotate(yaw: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = yaw.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The hull of two soles, each shrunk by the ZMP margin.
pub(crate) fn feet_hull(p: &WalkingParams, a: &Footstep, b: &Footstep) -> Polygon {
    let (hl, hw) = (p.foot_length / 2.0 - p.zmp_margin, p.foot_width / 2.0 - p.zmp_margin);
    let mut pts = [[0.0; 2]; 8];
    pts[..4].copy_from_slice(&rectangle_corners(a.position(), a.yaw, hl, hw));
    pts[4..].copy_from_slice(&rectangle_corners(b.position(), b.yaw, hl, hw));
    Polygon::hull(&pts)
}

/// The stop step: parallel beside the stance foot at the nominal width.
pub(crate) fn stop_target(p: &WalkingParams, stance: &Footstep, swing: Side) -> Footstep {
    let d = rotate(stance.yaw, [0.0, swing.sign() * p.step_nominal_width]);
    Footstep { side: swing, x: stance.x + d[0], y: stance.y + d[1], yaw: stance.yaw }
}

/// The walker's situation at a replan (sample `k`).
pub(crate) struct Situation<'a> {
    pub params: &'a WalkingParams,
    pub timing: &'a Timing,
    pub k: u64,
    pub gait: Gait,
    /// Footprints, `[left, right]`.
    pub feet: [Footstep; 2],
    pub heading: f64,
    pub cmd: VelocityCommand,
    /// Where a sole stands on part of itself only (`[left, right]`, world, shrunk by the
    /// margin): its support replaces the rectangle while it is the stance.
    pub partial: [Option<Partial>; 2],
    /// The swing foot touched down before its landing sample: its footstep is where it is.
    pub touched: bool,
}

/// A sole's partial support: the hull of its contact points and their centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Partial {
    pub polygon: Polygon,
    pub centroid: [f64; 2],
}

impl Partial {
    /// The support of a sole at `at` on `points` (sole coordinates), each moved toward their
    /// centroid by `margin` (at most halfway); `None` for fewer than 3 points or more than
    /// [`crate::polygon::MAX_EDGES`].
    pub fn new(at: &Footstep, points: &[[f64; 2]], margin: f64) -> Option<Partial> {
        if points.len() < 3 || points.len() > crate::polygon::MAX_EDGES || points.iter().flatten().any(|x| !x.is_finite()) {
            return None;
        }
        let n = points.len() as f64;
        let c = points.iter().fold([0.0; 2], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
        let mut world = [[0.0; 2]; crate::polygon::MAX_EDGES];
        for (w, p) in world.iter_mut().zip(points) {
            let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
            let d = dx.hypot(dy);
            let keep = if d > 0.0 { (1.0 - margin / d).max(0.5) } else { 0.0 };
            let r = rotate(at.yaw, [c[0] + keep * dx, c[1] + keep * dy]);
            *w = [at.x + r[0], at.y + r[1]];
        }
        let rc = rotate(at.yaw, c);
        let polygon = Polygon::hull(&world[..points.len()]);
        (polygon.edges().len() >= 3).then_some(Partial { polygon, centroid: [at.x + rc[0], at.y + rc[1]] })
    }
}

pub(crate) fn foot(feet: &[Footstep; 2], side: Side) -> &Footstep {
    match side {
        Side::Left => &feet[0],
        Side::Right => &feet[1],
    }
}

impl Situation<'_> {
    /// Fills `hz` (everything but the CoM state) for this situation.
    pub fn fill(&self, hz: &mut Horizon) {
        let [l, r] = &self.feet;
        hz.hulls[0] = feet_hull(self.params, l, r);
        hz.zmp_gain = if self.gait == Gait::Standing { STANDING_ZMP_GAIN } else { 1.0 };
        match self.gait {
            Gait::Standing => self.fill_standing(hz),
            Gait::Walking(step) => {
                self.plan_footsteps(&step, hz);
                self.fill_supports(&step, hz);
                self.fill_velocity(hz);
            }
        }
    }

    fn fill_standing(&self, hz: &mut Horizon) {
        let [l, r] = &self.feet;
        let mid = [(l.x + r.x) / 2.0, (l.y + r.y) / 2.0];
        hz.support.iter_mut().for_each(|s| *s = Support::Hull { poly: 0, zref: mid });
        hz.vref.iter_mut().for_each(|v| *v = [0.0; 2]);
        hz.slots.iter_mut().for_each(|s| *s = SlotUse::Free);
        hz.slot_guess.iter_mut().for_each(|g| *g = mid);
    }

    /// The footstep slots: side, yaw (the heading integrated from the command at the middle of
    /// the foot's stance, clipped to `step_max_yaw` from the previous foot), nominal placement
    /// and role.
    fn plan_footsteps(&self, step: &Step, hz: &mut Horizon) {
        let (p, t) = (self.params, self.timing);
        let stance = *foot(&self.feet, step.swing.other());
        let period = t.period;
        let (mut prev, mut prev_yaw, mut side) = (Foot::Fixed(stance.position()), stance.yaw, step.swing);
        let mut prev_pos = stance.position();
        // a footstep landing at the last sample `k + N` has no sample of stance in this preview: it
        // would be fixed by the regularization alone, so it is left out (a free slot)
        let horizon_end = self.k + t.horizon as u64 - 1;
        for j in 0..hz.slots.len() {
            let land = step.land + j as u64 * t.step();
            let mid_stance = (land as f64 - self.k as f64) * period + t.step() as f64 * period / 2.0;
            let target = self.heading + self.cmd.wz * mid_stance;
            let yaw = if step.stop { stance.yaw } else { prev_yaw + angle_diff(target, prev_yaw).clamp(-p.step_max_yaw, p.step_max_yaw) };
            let stride = t.step() as f64 * period;
            let d = rotate(prev_yaw, [self.cmd.vx * stride, side.sign() * p.step_nominal_width + self.cmd.vy * stride]);
            let guess = [prev_pos[0] + d[0], prev_pos[1] + d[1]];
            let (yaw, guess) = if self.touched && j == 0 {
                let at = foot(&self.feet, step.swing);
                (at.yaw, at.position())
            } else {
                (yaw, guess)
            };
            hz.slots[j] = match (step.stop, j) {
                (_, 0) if self.touched => SlotUse::Pinned,
                (true, 0) => SlotUse::Pinned,
                (true, _) => SlotUse::Free,
                _ if land <= horizon_end => SlotUse::Reach { prev, prev_yaw, side },
                _ => SlotUse::Free,
            };
            (hz.slot_side[j], hz.slot_yaw[j], hz.slot_guess[j]) = (side, yaw, guess);
            (prev, prev_yaw, prev_pos, side) = (Foot::Slot(j), yaw, guess, side.other());
        }
        if step.stop {
            let target = if self.touched { *foot(&self.feet, step.swing) } else { stop_target(p, &stance, step.swing) };
            hz.slot_guess[0] = target.position();
            hz.hulls[1] = feet_hull(p, &stance, &target);
        }
    }

    /// The support of every sample `k + 1 + i`: phases are half-open `(start, end]`.
    fn fill_supports(&self, step: &Step, hz: &mut Horizon) {
        let stance = *foot(&self.feet, step.swing.other());
        let partial = self.partial[step.swing.other().index()];
        if let Some(p) = partial {
            hz.hulls[2] = p.polygon;
        }
        let stop_mid = [(stance.x + hz.slot_guess[0][0]) / 2.0, (stance.y + hz.slot_guess[0][1]) / 2.0];
        let period = self.timing.step();
        for (i, s) in hz.support.iter_mut().enumerate() {
            let t = self.k + 1 + i as u64;
            *s = if t <= step.land {
                if step.first && t < step.lift {
                    Support::Hull { poly: 0, zref: stance.position() }
                } else if let Some(p) = partial {
                    Support::Hull { poly: 2, zref: p.centroid }
                } else {
                    Support::Foot { foot: Foot::Fixed(stance.position()), yaw: stance.yaw }
                }
            } else if step.stop {
                Support::Hull { poly: 1, zref: stop_mid }
            } else {
                let j = ((t - step.land - 1) / period) as usize;
                Support::Foot { foot: Foot::Slot(j), yaw: hz.slot_yaw[j] }
            };
        }
    }

    /// The velocity reference: the command rotated by the planned heading at each sample.
    fn fill_velocity(&self, hz: &mut Horizon) {
        let c = self.cmd;
        for (i, v) in hz.vref.iter_mut().enumerate() {
            let heading = self.heading + c.wz * (i + 1) as f64 * self.timing.period;
            *v = rotate(heading, [c.vx, c.vy]);
        }
    }
}

/// The mean yaw of the two feet (the initial heading).
pub(crate) fn mean_yaw(feet: &[Footstep; 2]) -> f64 {
    feet[1].yaw + angle_diff(feet[0].yaw, feet[1].yaw) / 2.0
}
