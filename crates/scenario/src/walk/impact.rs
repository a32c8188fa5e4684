//! How hard each landing hits, as the plant measures it (the simulator's state and contact
//! impulses, not the controller's estimate): the quantities the vision-aided landing (§4.4.4)
//! is meant to lower.
//!
//! * **Impact speed**: the swing sole's downward speed `−ż` (its frame origin, world z) in the
//!   plant's state of the last tick before the plant first reports a loaded contact on that
//!   foot's body. The native plant's contacts are rigid (impulses at the velocity level), so the
//!   state of the contact tick itself already has the approach velocity removed: the speed the
//!   impulse takes away is the one just before it.
//! * **Peak force**: the largest total normal force (environment on the robot, ≥ 0) the plant
//!   senses on that body over the [`PEAK_WINDOW`] after the first contact (the first contact tick
//!   included).
//!
//! * **First-tick force**: the total normal force of the first contact tick (the impact's
//!   impulse over the tick); the 100 ms peak also holds the weight shifting onto the foot.
//!
//! A landing is the first contact of a step's foot after it has been in the air (a re-step's
//! second touchdown is not another landing; a swing that never leaves the ground has none).
use crate::plant::SensedContact;
use osid_rbd::{Data, Model, ReferenceFrame};

/// The window after the first contact over which the peak normal force is taken (s).
pub const PEAK_WINDOW: f64 = 0.1;
/// A body carrying more normal force than this is in contact (N).
pub const CONTACT_FORCE: f64 = 1.0;
/// A first contact with a point this far above the flat ground is on a stone (m).
pub const ON_STONE: f64 = 0.005;

/// One landing as the plant measured it.
#[derive(Clone, Debug, PartialEq)]
pub struct Impact {
    /// The step (1-based, as in the walking report's landings) and foot.
    pub step: usize,
    pub side: &'static str,
    /// Time of the first contact tick (s).
    pub t: f64,
    /// Downward sole speed entering the first contact (m/s; > 0 descending).
    pub speed: f64,
    /// Largest total normal force on the foot over [`PEAK_WINDOW`] (N), and whether the window
    /// was complete when the run ended.
    pub peak_force: f64,
    pub complete: bool,
    /// Total normal force of the first contact tick (N): the impact impulse over the tick,
    /// before the weight shifts onto the foot.
    pub first_force: f64,
    /// Highest first-contact point above the flat ground (m); on a stone above [`ON_STONE`].
    pub height: f64,
    pub on_stone: bool,
}

/// Per foot: the step it was last in the air in, the last step measured, its last sole speed,
/// the landing being measured.
#[derive(Clone, Copy, Debug, Default)]
struct FootMeter {
    airborne_step: Option<usize>,
    measured_step: Option<usize>,
    last_vz: f64,
    open: Option<usize>,
}

/// Measures the landings of both feet from the plant's state each tick.
pub struct ImpactMeter {
    data: Data,
    /// (sole frame, body joint, name) of the left and right foot.
    feet: [(usize, usize, &'static str); 2],
    ground_z: f64,
    meters: [FootMeter; 2],
    pub impacts: Vec<Impact>,
}

impl ImpactMeter {
    /// A meter for feet `(sole frame, body joint)`, left then right, over ground at `ground_z`.
    pub fn new(model: &Model, feet: [(usize, usize); 2], ground_z: f64) -> ImpactMeter {
        let names = ["left", "right"];
        ImpactMeter {
            data: model.create_data(),
            feet: std::array::from_fn(|k| (feet[k].0, feet[k].1, names[k])),
            ground_z,
            meters: [FootMeter::default(); 2],
            impacts: Vec::with_capacity(64),
        }
    }

    /// One tick of the plant's state `(q, v)` and contacts; `swinging[k]` is the step foot `k`
    /// is swinging or landing in (None while it supports). Returns the landing whose window
    /// closed this tick, for the log.
    pub fn observe(&mut self, model: &Model, q: &[f64], v: &[f64], t: f64, sensed: &[SensedContact], swinging: [Option<usize>; 2]) -> Result<[Option<usize>; 2], osid_rbd::RbdError> {
        osid_rbd::forward_kinematics_v(model, &mut self.data, q, v)?;
        let mut closed = [None; 2];
        for k in 0..2 {
            let (frame, joint, _) = self.feet[k];
            let (force, top) = load(sensed, joint);
            let vz = osid_rbd::frame_velocity(model, &self.data, frame, ReferenceFrame::LocalWorldAligned).linear.z;
            closed[k] = self.track_window(k, t, force);
            self.track_touchdown(k, t, swinging[k], (force, top));
            self.meters[k].last_vz = vz;
        }
        Ok(closed)
    }

    /// The open landing's peak force; its index once its window has passed.
    fn track_window(&mut self, k: usize, t: f64, force: f64) -> Option<usize> {
        let i = self.meters[k].open?;
        let imp = &mut self.impacts[i];
        if t - imp.t >= PEAK_WINDOW - 1e-9 {
            imp.complete = true;
            self.meters[k].open = None;
            return Some(i);
        }
        imp.peak_force = imp.peak_force.max(force);
        None
    }

    /// A swinging foot without load is in the air; its first loaded tick after that is its
    /// landing, whether the stack still swings it or has already put its contact in (a landing
    /// on time over the flat ground, before the plant touches).
    fn track_touchdown(&mut self, k: usize, t: f64, swinging: Option<usize>, (force, top): (f64, f64)) {
        let m = &mut self.meters[k];
        if force < CONTACT_FORCE {
            if swinging.is_some() {
                m.airborne_step = swinging;
            }
            return;
        }
        let Some(step) = m.airborne_step.filter(|s| m.measured_step != Some(*s)) else { return };
        m.measured_step = Some(step);
        m.open = Some(self.impacts.len());
        let height = top - self.ground_z;
        self.impacts.push(Impact {
            step,
            side: self.feet[k].2,
            t,
            speed: -m.last_vz,
            peak_force: force,
            complete: false,
            first_force: force,
            height,
            on_stone: height > ON_STONE,
        });
    }
}

/// Total normal force on `joint`'s body and the height of its highest loaded point.
fn load(sensed: &[SensedContact], joint: usize) -> (f64, f64) {
    let mut force = 0.0;
    let mut top = f64::NEG_INFINITY;
    for c in sensed.iter().filter(|c| c.joint == joint) {
        let fz = c.force.dot(&c.normal).max(0.0);
        force += fz;
        if fz > 0.0 {
            top = top.max(c.point.z);
        }
    }
    (force, top)
}

/// Mean and largest of `x` (0 for none).
pub fn mean_max(x: impl Iterator<Item = f64>) -> (f64, f64, usize) {
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0);
    for v in x {
        sum += v;
        max = max.max(v);
        n += 1;
    }
    (if n > 0 { sum / n as f64 } else { 0.0 }, max, n)
}

impl super::WalkingStack {
    /// Measures the landings from the plant's state (call before [`super::WalkingStack::tick`],
    /// while a foot that lands this tick is still swinging): each landing's window closed this
    /// tick goes to the report and the log (an event "landing impact").
    pub fn observe_plant(&mut self, model: &Model, q: &[f64], v: &[f64], t: f64, sensed: &[SensedContact]) -> Result<(), osid_rbd::RbdError> {
        let swinging = std::array::from_fn(|k| match &self.state[k] {
            super::FootState::Swing { index, .. } | super::FootState::Landing { index, .. } => Some(*index),
            _ => None,
        });
        let meter = self.impacts.get_or_insert_with(|| {
            let feet = std::array::from_fn(|k| (self.feet[k].frame_id, self.feet[k].joint));
            ImpactMeter::new(model, feet, self.ground_z)
        });
        let closed = meter.observe(model, q, v, t, sensed, swinging)?;
        for i in closed.into_iter().flatten() {
            let imp = meter.impacts[i].clone();
            let detail = format!(
                "step {} {} foot: {:.3} m/s, peak {:.0} N, {} ({:.3} m)",
                imp.step, imp.side, imp.speed, imp.peak_force, if imp.on_stone { "on a stone" } else { "on the ground" }, imp.height
            );
            self.events.push((osid_capture::EventKind::Phase, "landing impact".into(), detail));
            self.report.impacts.push(imp);
        }
        Ok(())
    }

    /// Landings still inside their window when the run ends go to the report (incomplete).
    pub fn close_impacts(&mut self) {
        let Some(m) = &self.impacts else { return };
        for i in m.meters.iter().filter_map(|fm| fm.open) {
            self.report.impacts.push(m.impacts[i].clone());
        }
        self.report.impacts.sort_by(|a, b| a.t.total_cmp(&b.t));
    }
}
