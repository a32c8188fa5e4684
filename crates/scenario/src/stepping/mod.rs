//! Capture-point stepping (§4.5.2): the capture-point task (3.66)–(3.68) bounded by the
//! extended polygon (Fig. 4.38) keeps the CP within the swing foot's reach; when the CP leaves
//! the real support polygon the foot closer to it steps there, in two interpolation stages
//! (3.65) — lift towards the current CP at the step height, then down onto the current CP —
//! and at touchdown (sensed from the plant) its contact comes back with a force ramp and the
//! CP task's polygon becomes the new support polygon, which contains the CP. One step only,
//! as in the thesis (more is walking's business).
pub mod policy;
pub mod polygon;
mod report;
pub mod spec;

pub use report::StepReport;
pub use spec::SteppingSpec;

use crate::build;
use crate::error::ScenarioError;
use crate::plant::SensedContact;
use crate::spec::Scenario;
use crate::walk::swing::{self, Target};
use nalgebra::{Rotation3, Vector2, Vector3};
use osid_capture::EventKind;
use osid_rbd::{Model, Motion, SE3};
use osid_tasks::tasks::CapturePoint;
use osid_tasks::{Contact, Controller, Reference, Se3Sample};
use policy::Phase;
use polygon::Sole;

/// Stage 2 steers below the ground from this long before its horizon (s).
const LATE: f64 = 0.02;
/// A sole this close to the ground touches, for a plant that senses no contact (m).
const TOUCH_HEIGHT: f64 = 0.003;

/// A support foot: its contact, sole frame and rectangle, whether it may step.
struct Foot {
    contact: Contact,
    frame_id: usize,
    size: [f64; 2],
    may_step: bool,
}

/// What the stack reads each tick: the measured state and the plant's contacts.
pub struct TickInput<'a> {
    pub t: f64,
    pub model: &'a Model,
    pub q: &'a [f64],
    pub v: &'a [f64],
    pub sensed: Option<&'a [SensedContact]>,
}

/// The stepping stack of a session.
pub struct SteppingStack {
    spec: SteppingSpec,
    feet: Vec<Foot>,
    /// Indices of the feet that may step.
    steppers: Vec<usize>,
    phase: Phase,
    cp_task: String,
    gravity: f64,
    ground_z: f64,
    /// The polygons in force: the real support, the extended one (world x-y, counter-clockwise).
    real: Vec<[f64; 2]>,
    extended: Vec<[f64; 2]>,
    /// The stepping foot's stance neighbour, the side it steps on (+1: the neighbour's left) and
    /// the sole's yaw at lift-off.
    stance: usize,
    side: f64,
    yaw: f64,
    report: StepReport,
    events: Vec<(EventKind, String, String)>,
    soles: Vec<Sole>,
    data: osid_rbd::Data,
    names: [String; 2],
}

/// A polygon as JSON (`[[x, y], …]`), for the log's events.
pub fn polygon_json(p: &[[f64; 2]]) -> String {
    let v: Vec<String> = p.iter().map(|x| format!("[{:.5},{:.5}]", x[0], x[1])).collect();
    format!("[{}]", v.join(","))
}

impl SteppingStack {
    /// The stack of `sc`'s `[stepping]` at `q0`: the support feet (every active rectangle
    /// contact), the real and extended polygons, the CP task's polygon set to the extended one.
    pub fn new(sc: &Scenario, model: &Model, ctrl: &mut Controller, q0: &[f64]) -> Result<Option<SteppingStack>, ScenarioError> {
        let Some(ss) = &sc.spec.stepping else { return Ok(None) };
        let spec = ss.get_ref().clone();
        spec.validate().map_err(|m| sc.err_at(ss, m))?;
        if sc.spec.walking.is_some() {
            return Err(sc.err_at(ss, "stepping: a scenario with [walking] steps by its pattern generator, not by [stepping]"));
        }
        let mut feet = Vec::new();
        for c in sc.spec.contacts.iter().filter(|c| c.active && c.shape.get_ref() == "rectangle") {
            let frame_id = build::frame_id(sc, model, &c.frame)?;
            let may_step = spec.feet.get_ref().contains(c.name.get_ref());
            feet.push(Foot { contact: build::contact(sc, model, c)?, frame_id, size: c.size.unwrap_or([0.0; 2]), may_step });
        }
        if let Some(n) = spec.feet.get_ref().iter().find(|n| !feet.iter().any(|f| &f.contact.name == *n)) {
            return Err(sc.err_at(&spec.feet, format!("stepping.feet: `{n}` is not an active rectangle contact under [[contacts]]")));
        }
        let steppers = (0..feet.len()).filter(|&k| feet[k].may_step).collect();
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(model, &mut data, q0)?;
        let mut s = SteppingStack {
            cp_task: spec.capture_point.get_ref().clone(),
            gravity: 9.81,
            ground_z: 0.0,
            real: Vec::new(),
            extended: Vec::new(),
            phase: Phase::Standing,
            stance: 0,
            side: 1.0,
            yaw: 0.0,
            report: StepReport::default(),
            events: Vec::with_capacity(8),
            soles: Vec::with_capacity(feet.len()),
            data,
            names: [String::new(), String::new()],
            feet,
            steppers,
            spec,
        };
        s.read_soles(model);
        s.ground_z = s.feet.iter().map(|f| osid_rbd::frame_placement(model, &s.data, f.frame_id).translation.z).sum::<f64>() / s.feet.len().max(1) as f64;
        let stepping: Vec<Sole> = s.steppers.iter().map(|&k| s.soles[k]).collect();
        s.real = polygon::support(&s.soles);
        s.extended = polygon::extended(&s.soles, &stepping, s.spec.reach);
        s.bound_cp(sc, ctrl)?;
        Ok(Some(s))
    }

    /// The soles of every support foot at the measured kinematics.
    fn read_soles(&mut self, model: &Model) {
        self.soles.clear();
        for f in &self.feet {
            self.soles.push(Sole { placement: osid_rbd::frame_placement(model, &self.data, f.frame_id), size: f.size });
        }
    }

    /// The CP task's polygon: the extended one, shrunk by the margin.
    fn bound_cp(&mut self, sc: &Scenario, ctrl: &mut Controller) -> Result<(), ScenarioError> {
        let name = &self.spec.capture_point;
        let t = ctrl.task_mut(&self.cp_task).map_err(|e| sc.err_at(name, format!("stepping.capture_point: {e}")))?;
        let cp = t.as_any_mut().and_then(|a| a.downcast_mut::<CapturePoint>());
        let cp = cp.ok_or_else(|| sc.err_at(name, format!("stepping.capture_point: task `{}` is not a capture_point task", self.cp_task)))?;
        self.gravity = cp.gravity;
        set_polygon(cp, &self.extended, self.spec.margin);
        self.events.push((EventKind::Phase, "stepping polygons".into(), format!("{{\"real\":{},\"extended\":{}}}", polygon_json(&self.real), polygon_json(&self.extended))));
        Ok(())
    }

    pub fn report(&self) -> &StepReport {
        &self.report
    }
    pub fn phase(&self) -> Phase {
        self.phase
    }
    /// The real support polygon and the extended one in force.
    pub fn polygons(&self) -> (&[[f64; 2]], &[[f64; 2]]) {
        (&self.real, &self.extended)
    }
    /// The events of the last tick, for the log.
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, (EventKind, String, String)> {
        self.events.drain(..)
    }

    /// One tick before the controller's solve: the CoM and CP at the measured state, then the
    /// policy's phase: the trigger, the stage targets, the touchdown.
    pub fn tick(&mut self, ctrl: &mut Controller, inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let c = osid_rbd::center_of_mass(inp.model, &mut self.data, inp.q, Some(inp.v), None)?;
        let cd = self.data.vcom;
        let w = (self.gravity / c.z.max(1e-3)).sqrt();
        let (com, cp) = ([c.x, c.y], [c.x + cd.x / w, c.y + cd.y / w]);
        self.read_soles(inp.model);
        match self.phase {
            Phase::Standing => self.watch(ctrl, cp, inp)?,
            Phase::Lift { foot, t_lift, t_final } => self.lift_stage(ctrl, foot, (t_lift, t_final), cp, inp)?,
            Phase::Descend { foot, t0, t_final } => self.descent_stage(ctrl, foot, (t0, t_final), cp, inp)?,
            Phase::Landed { .. } => {}
        }
        let landed = matches!(self.phase, Phase::Landed { .. });
        self.report.observe(inp.t, com, cp, &self.real, &self.extended, landed);
        Ok(())
    }

    /// Standing: a step when the CP leaves the real support polygon.
    fn watch(&mut self, ctrl: &mut Controller, cp: [f64; 2], inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let Some(k) = policy::trigger(cp, &self.real, self.spec.trigger_margin, &self.soles, &self.steppers) else { return Ok(()) };
        self.report.t_cp_exit = Some(inp.t);
        self.lift(ctrl, k, cp, inp)
    }

    /// Lift-off of foot `k`: its contact goes, the swing tasks come (stage 1).
    fn lift(&mut self, ctrl: &mut Controller, k: usize, cp: [f64; 2], inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let name = self.feet[k].contact.name.clone();
        ctrl.remove_contact(&name, 0.0, inp.t)?;
        let m = self.soles[k].placement;
        self.stance = self.nearest_support(k);
        let st = &self.soles[self.stance].placement;
        self.side = if (st.rotation.transpose() * (m.translation - st.translation)).y >= 0.0 { 1.0 } else { -1.0 };
        self.yaw = crate::heading::yaw(&m.rotation);
        self.names = [format!("{name}_step"), format!("{name}_step_orientation")];
        let t_final = inp.t + self.spec.lift_duration;
        let tg = policy::lift_target(self.goal(cp), self.ground_z, self.spec.step_height, t_final);
        let frame = inp.model.frames[self.feet[k].frame_id].name.clone();
        let names = swing::TaskNames { position: &self.names[0], orientation: &self.names[1] };
        swing::add_tasks(ctrl, &names, &frame, tg, self.flat(), self.spec.swing_kp, self.spec.swing_level)?;
        self.phase = Phase::Lift { foot: k, t_lift: inp.t, t_final };
        self.report.foot = Some(name.clone());
        self.report.t_lift = Some(inp.t);
        self.events.push((EventKind::ContactRemoved, name.clone(), "capture-point step".into()));
        self.events.push((EventKind::Phase, "step lift-off".into(), format!("{name}: the capture point ({:.3}, {:.3}) left the support polygon", cp[0], cp[1])));
        Ok(())
    }

    /// The support foot other than `k` whose sole is nearest `k`'s.
    fn nearest_support(&self, k: usize) -> usize {
        let c = self.soles[k].centre();
        let d = |j: &usize| {
            let o = self.soles[*j].centre();
            (o[0] - c[0]).hypot(o[1] - c[1])
        };
        (0..self.feet.len()).filter(|&j| j != k).min_by(|a, b| d(a).total_cmp(&d(b))).unwrap_or(k)
    }

    /// Where the step aims: the CP, clear of the stance sole.
    fn goal(&self, cp: [f64; 2]) -> [f64; 2] {
        if self.feet.len() < 2 {
            return cp;
        }
        policy::clear_of(&self.soles[self.stance], self.side, cp, self.spec.min_width)
    }

    /// The sole flat at its lift-off yaw.
    fn flat(&self) -> Reference<Se3Sample> {
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), self.yaw).into_inner();
        Reference::Constant(Se3Sample { pos: SE3::new(rot, Vector3::zeros()), vel: Motion::zero(), acc: Motion::zero() })
    }

    fn steer(&mut self, ctrl: &mut Controller, tg: Target) -> Result<(), ScenarioError> {
        let names = swing::TaskNames { position: &self.names[0], orientation: &self.names[1] };
        let flat = self.flat();
        swing::steer(ctrl, &names, tg, flat)?;
        Ok(())
    }

    /// Stage 1: towards the current CP at the step height, until the height is reached.
    fn lift_stage(&mut self, ctrl: &mut Controller, k: usize, (t_lift, t_final): (f64, f64), cp: [f64; 2], inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let z = self.soles[k].placement.translation.z;
        if policy::lifted(z, self.ground_z, self.spec.step_height, inp.t, t_final) && inp.t > t_lift {
            let t_final = inp.t + self.spec.descent_duration;
            self.phase = Phase::Descend { foot: k, t0: inp.t, t_final };
            self.report.t_stage2 = Some(inp.t);
            self.events.push((EventKind::Phase, "step descent".into(), format!("sole {:.3} m above the ground", z - self.ground_z)));
            return self.descent_stage(ctrl, k, (inp.t, t_final), cp, inp);
        }
        self.steer(ctrl, policy::lift_target(self.goal(cp), self.ground_z, self.spec.step_height, t_final))
    }

    /// Stage 2: onto the current CP, until the sole touches.
    fn descent_stage(&mut self, ctrl: &mut Controller, k: usize, (t0, t_final): (f64, f64), cp: [f64; 2], inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        if inp.t > t0 && self.touches(k, inp) {
            return self.land(ctrl, k, cp, inp.t);
        }
        self.steer(ctrl, policy::descent_target(self.goal(cp), self.ground_z, inp.t, t_final, LATE))
    }

    /// The plant's normal force on foot `k`'s body from surfaces it can stand on (the walking's
    /// touch rule), or for a plant that senses none, its sole at the ground.
    fn touches(&self, k: usize, inp: &TickInput<'_>) -> bool {
        let Some(sensed) = inp.sensed else { return self.soles[k].placement.translation.z - self.ground_z < TOUCH_HEIGHT };
        let joint = inp.model.frames[self.feet[k].frame_id].parent_joint;
        let f: f64 = sensed.iter().filter(|c| c.joint == joint && c.normal.z >= 0.7).map(|c| c.force.dot(&c.normal).max(0.0)).sum();
        f >= self.spec.touch_force
    }

    /// Touchdown: the swing tasks go, the contact comes back with its force ramp, and the CP task
    /// is bounded by the new support polygon.
    fn land(&mut self, ctrl: &mut Controller, k: usize, cp: [f64; 2], t: f64) -> Result<(), ScenarioError> {
        let names = swing::TaskNames { position: &self.names[0], orientation: &self.names[1] };
        for n in swing::remove_tasks(ctrl, &names)? {
            self.events.push((EventKind::TaskRemoved, n.to_string(), String::new()));
        }
        let c = self.feet[k].contact.clone();
        self.events.push((EventKind::ContactAdded, c.name.clone(), format!("touchdown, ramp {} s", self.spec.landing_ramp)));
        ctrl.add_contact(c, self.spec.landing_ramp, t)?;
        self.real = polygon::support(&self.soles);
        self.extended.clone_from(&self.real);
        if let Some(task) = ctrl.task_mut(&self.cp_task)?.as_any_mut().and_then(|a| a.downcast_mut::<CapturePoint>()) {
            set_polygon(task, &self.real, self.spec.margin);
        }
        self.phase = Phase::Landed { foot: k };
        let margin = polygon::inside_margin(&self.real, cp);
        self.report.t_land = Some(t);
        self.report.landing = Some(self.soles[k].centre());
        self.report.cp_margin_at_land = Some(margin);
        self.events.push((EventKind::Phase, "step touchdown".into(), format!("{{\"support\":{},\"cp_margin\":{margin:.4}}}", polygon_json(&self.real))));
        Ok(())
    }
}

fn set_polygon(task: &mut CapturePoint, poly: &[[f64; 2]], margin: f64) {
    let v: Vec<Vector2<f64>> = poly.iter().map(|p| Vector2::new(p[0], p[1])).collect();
    task.set_vertices(&v, margin);
}
