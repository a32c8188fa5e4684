//! The walking stack (§4.4.2): the pattern generator (`osid-walking`) gives the CoM, the
//! heading and the footprints; every tick this module sets the CoM task's x-y reference and the
//! waist's height, tilt and heading, moves the swing foot by the two-stage interpolation tasks,
//! unloads a foot over the double support before it lifts (force ramp), adds its contact when
//! it lands, and — compliant landing (§4.4.1) — stops a foot that touches early, driving its far
//! corners down with z-only tasks while it touches with one or two points.
pub mod foothold;
pub mod impact;
pub mod landing;
pub mod restep;
pub mod spec;
pub mod swing;
pub mod vision;
mod report;

pub use report::{LandingRecord, WalkingReport};
pub use spec::{CommandSpec, WalkingSpec};

use crate::build;
use crate::error::ScenarioError;
use crate::plant::SensedContact;
use crate::spec::{ContactSpec, Scenario};
use landing::{Case, Support};
use nalgebra::{Rotation3, Vector3};
use osid_capture::EventKind;
use osid_rbd::{Model, SE3};
use osid_tasks::tasks::{Com, Se3};
use osid_tasks::{Contact, ContactGeometry, Controller, Gains, Reference, Se3Sample};
use osid_walking::{Event, Footstep, Side, VelocityCommand, Walker};

/// Sensed points closer than this on the sole count as one (m).
const POINT_TOL: f64 = 0.005;
/// A landing on an obstacle whose loaded points' hull covers less of the sole than this stands
/// on that hull, not on the whole sole (a stone's top under part of the sole: the rest is over
/// the air and cannot carry force).
const FULL_COVERAGE: f64 = 0.95;
/// A sensed point carrying less normal force than this is not part of the contact area (N).
const POINT_FORCE: f64 = 0.5;
/// A standing foot's support hull is replaced when it grows by this fraction of the sole.
const GROW_COVERAGE: f64 = 0.05;
/// A sensed point this close to the surface (m) can carry load: it is part of the support.
const TOUCH_GAP: f64 = 2e-5;
/// A landing foot's held support changes when a point of it moves more than this (m).
const HOLD_TOL: f64 = 0.01;
/// A landing that has not found the ground this long after its planned time fails (s).
const LATE_LANDING: f64 = 0.3;
/// The swing stops following the re-planned footstep this long before landing (s).
const FREEZE: f64 = 0.1;
/// A sole down this long before its planned landing, or less, lands on the plan (s).
const ON_TIME: f64 = 0.03;
/// The shortest unloading of a foot before its lift-off (s).
const MIN_UNLOAD: f64 = 0.05;
/// A foot within this height of its footprint at the landing time has landed (m).
const LANDED_HEIGHT: f64 = 0.003;

/// One foot: its contact, sole frame, body and corners.
struct Foot {
    side: Side,
    contact: Contact,
    ramp: f64,
    frame_id: usize,
    joint: usize,
    size: [f64; 2],
    corners: [[f64; 2]; 4],
    corner_frames: [String; 4],
}

/// What a foot is doing.
#[derive(Clone, Debug)]
enum FootState {
    /// Its contact is in the controller.
    Support,
    /// Its contact's force bound is ramping down before lift-off.
    Unloading,
    /// In the air, on the swing tasks (`resteps`: how often this step lifted again, [`restep`]).
    Swing { step: swing::Step, index: usize, resteps: u8 },
    /// Touched early on a point or an edge: its contact holds `held`, z tasks drive `corners`
    /// down (§4.4.1).
    Landing { step: swing::Step, index: usize, case: Case, held: Support, corners: Vec<usize>, resteps: u8 },
}

/// The walking stack of a session.
pub struct WalkingStack {
    walker: Walker,
    spec: WalkingSpec,
    feet: [Foot; 2],
    state: [FootState; 2],
    com_task: String,
    waist: Option<(String, SE3)>,
    ground_z: f64,
    com_z: f64,
    next_command: usize,
    command: VelocityCommand,
    steps: usize,
    report: WalkingReport,
    /// Events of the tick for the session's log: (kind, name, detail).
    events: Vec<(EventKind, String, String)>,
    /// A failure that ends the run (no ground under a footprint, an obstacle above the step).
    failure: Option<String>,
    scratch: Vec<[f64; 2]>,
    /// Kinematics at the measured state (the soles, the corners).
    data: osid_rbd::Data,
    last_heading: f64,
    /// Height of a contact on the side of something the swing foot hit this tick.
    side_hit: Option<f64>,
    /// Height of the highest loaded point under the foot this tick (the top of what it touches).
    touch_top: f64,
    /// The scene's stones for the foothold selection (`[walking] foothold = true`, vision off).
    terrain: Option<foothold::Terrain>,
    /// Whether each foot's swing goes to a footstep moved by the foothold selection.
    moved: [bool; 2],
    /// What a foot standing on part of its sole has touched while it stands
    /// ([`WalkingStack::grow_stance`]).
    stance: [Option<Stance>; 2],
    /// The reconstructed ground for the vision-aided landing (`[walking] vision = true`).
    vision: Option<vision::VisionMap>,
    /// Diagnosis trace on stderr (env `OSID_WALK_TRACE`, read once).
    trace: bool,
    /// The plant's measures of each landing ([`impact`], from the first [`Self::observe_plant`]).
    impacts: Option<impact::ImpactMeter>,
}

/// What the stack reads each tick.
pub struct TickInput<'a> {
    pub t: f64,
    pub dt: f64,
    pub model: &'a Model,
    /// The measured configuration.
    pub q: &'a [f64],
    /// The plant's contacts, `None` for a plant that senses none (then feet land on time).
    pub sensed: Option<&'a [SensedContact]>,
    /// The measured CoM (x, y).
    pub com: [f64; 2],
}

/// A foot standing on part of its sole: the hull of the points it has touched while it stands
/// (sole coordinates, with room for the points a tick may add), and the share of the sole its
/// held contact covers.
struct Stance {
    touched: Vec<[f64; 2]>,
    held: f64,
}

impl Stance {
    fn new(hull: &[[f64; 2]], held: f64) -> Stance {
        let mut touched = Vec::with_capacity(hull.len() + 16);
        touched.extend_from_slice(hull);
        Stance { touched, held }
    }
}

fn side_name(s: Side) -> &'static str {
    match s {
        Side::Left => "left",
        Side::Right => "right",
    }
}

fn rz(yaw: f64) -> nalgebra::Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner()
}

/// The name of a corner frame the stack adds to the model: `<contact>_corner<k>`.
pub fn corner_frame(contact: &str, k: usize) -> String {
    format!("{contact}_corner{k}")
}

fn foot_spec<'a>(sc: &'a Scenario, name: &toml::Spanned<String>) -> Result<&'a ContactSpec, ScenarioError> {
    let c = sc.spec.contacts.iter().find(|c| c.name.get_ref() == name.get_ref());
    let c = c.ok_or_else(|| sc.err_at(name, format!("walking: unknown contact `{}` (declare it under [[contacts]])", name.get_ref())))?;
    if c.shape.get_ref() != "rectangle" {
        return Err(sc.err_at(name, format!("walking: the foot contact `{}` must be a rectangle (its size is the sole)", name.get_ref())));
    }
    Ok(c)
}

/// Adds the sole corners of the walking feet to the model as frames, for the landing's z tasks.
pub fn add_corner_frames(sc: &Scenario, model: &mut Model) -> Result<(), ScenarioError> {
    let Some(w) = &sc.spec.walking else { return Ok(()) };
    for name in [&w.get_ref().left, &w.get_ref().right] {
        let c = foot_spec(sc, name)?;
        let f = build::frame_id(sc, model, &c.frame)?;
        let (joint, placement) = (model.frames[f].parent_joint, model.frames[f].placement);
        let size = c.size.unwrap_or([0.0, 0.0]);
        for (k, e) in landing::corners(size[0], size[1]).iter().enumerate() {
            let p = placement * SE3::new(nalgebra::Matrix3::identity(), Vector3::new(e[0], e[1], 0.0));
            model.add_frame(&corner_frame(name.get_ref(), k), joint, p)?;
        }
    }
    Ok(())
}

impl WalkingStack {
    /// The stack of `sc`'s `[walking]` at the initial state (its kinematics in `data`): the
    /// walker starts standing on the feet where they are, with the CoM where it is.
    pub fn new(sc: &Scenario, model: &Model, data: &osid_rbd::Data, com: Vector3<f64>) -> Result<Option<WalkingStack>, ScenarioError> {
        let Some(ws) = &sc.spec.walking else { return Ok(None) };
        let spec = ws.get_ref().clone();
        spec.validate(*sc.spec.duration.get_ref()).map_err(|m| sc.err_at(ws, m))?;
        let feet = [Self::foot(sc, model, &spec.left, Side::Left)?, Self::foot(sc, model, &spec.right, Side::Right)?];
        let place = |f: &Foot| osid_rbd::frame_placement(model, data, f.frame_id);
        let (ml, mr) = (place(&feet[0]), place(&feet[1]));
        let step = |m: &SE3, side| Footstep { side, x: m.translation.x, y: m.translation.y, yaw: crate::heading::yaw(&m.rotation) };
        let (left, right) = (step(&ml, Side::Left), step(&mr, Side::Right));
        let width = (ml.translation - mr.translation).xy().norm();
        let params = spec.params(feet[0].size, com.z, width);
        let walker = Walker::new(params, left, right, [com.x, com.y]).map_err(|e| sc.err_at(ws, format!("walking: {e}")))?;
        let waist = match &spec.waist {
            Some(n) => Some((n.get_ref().clone(), SE3::identity())),
            None => None,
        };
        let mut stack = WalkingStack {
            walker,
            com_task: spec.com.get_ref().clone(),
            waist,
            ground_z: 0.5 * (ml.translation.z + mr.translation.z),
            com_z: com.z,
            feet,
            state: [FootState::Support, FootState::Support],
            next_command: 0,
            command: VelocityCommand::default(),
            steps: 0,
            report: WalkingReport::default(),
            events: Vec::with_capacity(16),
            failure: None,
            scratch: Vec::with_capacity(32),
            data: model.create_data(),
            last_heading: 0.0,
            side_hit: None,
            touch_top: f64::NEG_INFINITY,
            terrain: None,
            moved: [false; 2],
            stance: [None, None],
            vision: None,
            trace: std::env::var_os("OSID_WALK_TRACE").is_some(),
            impacts: None,
            spec,
        };
        if stack.spec.foothold && !stack.spec.vision {
            let scene = build::load_scene(sc)?;
            stack.terrain = Some(foothold::Terrain::from_scene(&scene, stack.ground_z));
        }
        if stack.spec.vision {
            let feet_mid = 0.5 * (ml.translation + mr.translation);
            stack.vision = Some(vision::VisionMap::from_scenario(sc, ws, model, data, feet_mid)?);
        }
        Ok(Some(stack))
    }

    fn foot(sc: &Scenario, model: &Model, name: &toml::Spanned<String>, side: Side) -> Result<Foot, ScenarioError> {
        let c = foot_spec(sc, name)?;
        let frame_id = build::frame_id(sc, model, &c.frame)?;
        let size = c.size.unwrap_or([0.0, 0.0]);
        Ok(Foot {
            side,
            contact: build::contact(sc, model, c)?,
            ramp: c.ramp,
            frame_id,
            joint: model.frames[frame_id].parent_joint,
            size,
            corners: landing::corners(size[0], size[1]),
            corner_frames: std::array::from_fn(|k| corner_frame(name.get_ref(), k)),
        })
    }

    /// Checks the tasks the stack drives exist (after the controller was built).
    pub fn check(&mut self, sc: &Scenario, ctrl: &mut Controller) -> Result<(), ScenarioError> {
        let spec = self.spec.clone();
        let com = ctrl.task_mut(&self.com_task).map_err(|e| sc.err_at(&spec.com, format!("walking.com: {e}")))?;
        if com.as_any_mut().and_then(|a| a.downcast_mut::<Com>()).is_none() {
            return Err(sc.err_at(&spec.com, format!("walking.com: task `{}` is not a com task", self.com_task)));
        }
        if let (Some((name, target)), Some(n)) = (&mut self.waist, &spec.waist) {
            let t = ctrl.task_mut(name).map_err(|e| sc.err_at(n, format!("walking.waist: {e}")))?;
            let se3 = t.as_any_mut().and_then(|a| a.downcast_mut::<Se3>());
            let se3 = se3.ok_or_else(|| sc.err_at(n, format!("walking.waist: task `{name}` is not an se3 task")))?;
            *target = se3.target();
        }
        Ok(())
    }

    /// The plan of this tick for the log (`/walking`): references, footsteps with their soles,
    /// the ZMP preview, the swing sole's planned position.
    pub fn fill_log(&self, model: &Model, w: &mut osid_capture::WalkingFrame, t: f64) {
        let r = self.walker.reference();
        w.active = true;
        w.phase.push_str(match r.phase {
            osid_walking::Phase::Standing => "standing",
            osid_walking::Phase::Double => "double",
            osid_walking::Phase::Single { .. } => "single",
        });
        w.com_ref = r.com;
        w.zmp_ref = r.zmp;
        let size = self.feet[0].size;
        for f in [r.left, r.right].iter().chain(self.walker.plan().footsteps.iter()) {
            let sign = if f.side == Side::Left { 1.0 } else { -1.0 };
            w.footsteps.push([sign, f.x, f.y, f.yaw]);
            let (c, s) = (f.yaw.cos(), f.yaw.sin());
            w.footprints.push(landing::corners(size[0], size[1]).map(|e| [f.x + c * e[0] - s * e[1], f.y + s * e[0] + c * e[1], self.ground_z]));
        }
        w.zmp_preview.extend_from_slice(&self.walker.plan().zmp);
        w.foot_size = size;
        for (k, s) in self.state.iter().enumerate() {
            if let FootState::Swing { step, .. } | FootState::Landing { step, .. } = s {
                let p = step.planned(t);
                let m = osid_rbd::frame_placement(model, &self.data, self.feet[k].frame_id);
                w.swing_ref = Some([p.x, p.y, p.z]);
                w.swing = Some([m.translation.x, m.translation.y, m.translation.z]);
            }
        }
    }

    /// Whether the diagnosis trace is on (env `OSID_WALK_TRACE`).
    pub fn tracing(&self) -> bool {
        self.trace
    }
    pub fn walker(&self) -> &Walker {
        &self.walker
    }
    pub fn report(&self) -> &WalkingReport {
        &self.report
    }
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }
    /// The events of the last tick, for the log.
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, (EventKind, String, String)> {
        self.events.drain(..)
    }

    /// One tick before the controller's solve: the command, the walker's reference at `t`, the
    /// CoM and waist references, lift-offs and landings.
    pub fn tick(&mut self, ctrl: &mut Controller, inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        self.apply_commands(inp.t)?;
        osid_rbd::forward_kinematics(inp.model, &mut self.data, inp.q)?;
        if let Some(v) = &mut self.vision {
            v.tick(inp.t, inp.model, &self.data).map_err(|e| ScenarioError::Other(format!("walking.vision at t = {:.3} s: {e}", inp.t)))?;
            self.report.vision_frames = v.frames();
        }
        if inp.t > 0.0 {
            self.walker.tick(inp.dt).map_err(|e| ScenarioError::Other(format!("walking pattern generator at t = {:.3} s: {e}", inp.t)))?;
        }
        let r = *self.walker.reference();
        let rate = if inp.t > 0.0 { crate::heading::wrap(r.heading - self.last_heading) / inp.dt } else { 0.0 };
        self.last_heading = r.heading;
        self.track(ctrl, &r, rate)?;
        self.gait_events(ctrl, inp)?;
        for k in 0..2 {
            self.update_foot(ctrl, k, inp)?;
        }
        self.prepare_lift(ctrl, inp.t)?;
        let soles: [(bool, [f64; 2]); 2] = std::array::from_fn(|k| {
            let m = osid_rbd::frame_placement(inp.model, &self.data, self.feet[k].frame_id);
            (matches!(self.state[k], FootState::Support), [m.translation.x, m.translation.y])
        });
        self.report.observe(inp.t, inp.dt, inp.com, r.heading, self.command, soles);
        Ok(())
    }

    /// The velocity-command timeline; a command beyond the step limits is clipped, with a warning.
    fn apply_commands(&mut self, t: f64) -> Result<(), ScenarioError> {
        while let Some(c) = self.spec.commands.get(self.next_command).copied() {
            if t + 1e-12 < c.at {
                break;
            }
            self.next_command += 1;
            let cmd = VelocityCommand { vx: c.vx, vy: c.vy, wz: c.wz };
            let clip = self.walker.set_command(cmd).map_err(|e| ScenarioError::Other(format!("walking command at {} s: {e}", c.at)))?;
            self.command = cmd;
            let detail = format!("vx {:.3} m/s, vy {:.3} m/s, wz {:.3} rad/s", c.vx, c.vy, c.wz);
            self.events.push((EventKind::Phase, "walking command".into(), detail));
            if let Some(cl) = clip {
                self.command = cl.applied;
                self.report.clipped += 1;
                let a = cl.applied;
                let detail = format!("command clipped to the step limits: vx {:.3} m/s, vy {:.3} m/s, wz {:.3} rad/s", a.vx, a.vy, a.wz);
                self.events.push((EventKind::Warning, "walking command".into(), detail));
            }
        }
        Ok(())
    }

    /// CoM x-y from the WPG (z held), waist height and tilt held, its yaw the heading.
    fn track(&mut self, ctrl: &mut Controller, r: &osid_walking::Reference, heading_rate: f64) -> Result<(), ScenarioError> {
        let com = ctrl.task_mut(&self.com_task)?;
        if let Some(c) = com.as_any_mut().and_then(|a| a.downcast_mut::<Com>())
            && let Reference::Constant(s) = &mut c.reference
        {
            let (p, v, a) = (r.com, r.com_vel, r.com_acc);
            for (dst, x) in [(&mut s.pos, [p[0], p[1], self.com_z]), (&mut s.vel, [v[0], v[1], 0.0]), (&mut s.acc, [a[0], a[1], 0.0])] {
                dst.as_mut_slice().copy_from_slice(&x);
            }
        }
        if let Some((name, target)) = &self.waist {
            let goal = SE3::new(rz(r.heading) * target.rotation, target.translation);
            let t = ctrl.task_mut(name)?;
            if let Some(se3) = t.as_any_mut().and_then(|a| a.downcast_mut::<Se3>()) {
                let w = heading_rate;
                se3.reference = Reference::Constant(Se3Sample {
                    pos: goal,
                    vel: osid_rbd::Motion::new(Vector3::zeros(), Vector3::new(0.0, 0.0, w)),
                    acc: osid_rbd::Motion::zero(),
                });
            }
        }
        Ok(())
    }

    /// Lift-offs start the swing; the walker's landings are where a foot that has not touched
    /// yet keeps descending (or, for a plant that senses nothing, lands on time).
    fn gait_events(&mut self, ctrl: &mut Controller, inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let mut lifts: [Option<(Side, f64)>; 2] = [None, None];
        let mut stopped = None;
        for ev in self.walker.drain_events() {
            match ev {
                Event::Lift { side, t } => lifts[side.index()] = Some((side, t)),
                Event::Stopped { t } => stopped = Some(t),
                Event::Land { .. } => {}
            }
        }
        if let Some(t) = stopped {
            self.report.stopped_at = Some(t);
            self.events.push((EventKind::Phase, "walking stopped".into(), format!("standing in double support at {t:.3} s")));
        }
        for (side, _) in lifts.into_iter().flatten() {
            self.lift(ctrl, side, inp)?;
        }
        Ok(())
    }

    /// Starts unloading the foot that lifts next, over the rest of the double support, once the
    /// other foot is down. A foot still landing [`MIN_UNLOAD`] before the lift-off holds the
    /// double support one more period (§4.4.1: the next step waits for a stable polygon).
    fn prepare_lift(&mut self, ctrl: &mut Controller, t: f64) -> Result<(), ScenarioError> {
        let Some(sw) = self.walker.reference().swing else { return Ok(()) };
        let k = sw.side.index();
        if !matches!(self.state[k], FootState::Support) || t >= sw.t_lift {
            return Ok(());
        }
        if !matches!(self.state[1 - k], FootState::Support) {
            if t + 1e-9 >= sw.t_lift - MIN_UNLOAD && self.walker.hold() {
                self.report.holds += 1;
                self.events.push((EventKind::Phase, "double support held".into(), format!("{} foot still landing", side_name(self.feet[1 - k].side))));
            }
            return Ok(());
        }
        let ramp = self.walker.params().double_support.max(1e-3);
        if t + 1e-9 >= sw.t_lift - ramp {
            let name = self.feet[k].contact.name.clone();
            ctrl.remove_contact(&name, (sw.t_lift - t).max(1e-3), t)?;
            self.state[k] = FootState::Unloading;
            self.events.push((EventKind::ContactRemoved, name, format!("unloading until lift-off at {:.3} s", sw.t_lift)));
        }
        Ok(())
    }

    /// Lift-off: the contact goes (if its ramp has not removed it yet), the swing tasks come.
    fn lift(&mut self, ctrl: &mut Controller, side: Side, inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let k = side.index();
        self.stance[k] = None;
        let name = self.feet[k].contact.name.clone();
        if ctrl.has_contact(&name) {
            ctrl.remove_contact(&name, 0.0, inp.t)?;
        }
        let Some(sw) = self.walker.reference().swing.filter(|s| s.side == side) else {
            return Err(ScenarioError::Other(format!("walking: {} foot lifted without a planned step", side_name(side))));
        };
        let m = osid_rbd::frame_placement(inp.model, &self.data, self.feet[k].frame_id);
        let step = swing::Step {
            from: m.translation,
            to: Vector3::new(sw.to.x, sw.to.y, self.landing_z(k, [sw.to.x, sw.to.y, sw.to.yaw])),
            yaw_from: crate::heading::yaw(&m.rotation),
            yaw_to: sw.to.yaw,
            t_lift: inp.t,
            t_land: sw.t_land,
            height: self.spec.step_height,
            lift: self.spec.swing_lift,
        };
        self.steps += 1;
        self.add_swing_tasks(ctrl, k, &step, inp.t)?;
        self.state[k] = FootState::Swing { step, index: self.steps, resteps: 0 };
        self.events.push((EventKind::Phase, format!("step {}", self.steps), format!("{} foot lifts, lands at {:.3} s", side_name(side), sw.t_land)));
        Ok(())
    }

    fn swing_names(&self, k: usize) -> (String, String) {
        let n = side_name(self.feet[k].side);
        (format!("{n}_swing"), format!("{n}_swing_orientation"))
    }

    fn add_swing_tasks(&mut self, ctrl: &mut Controller, k: usize, step: &swing::Step, t: f64) -> Result<(), ScenarioError> {
        let (pos, rot) = self.swing_names(k);
        let frame = ctrl.model().frames[self.feet[k].frame_id].name.clone();
        let names = swing::TaskNames { position: &pos, orientation: &rot };
        swing::add_tasks(ctrl, &names, &frame, step.target(t), step.orientation(t), self.spec.swing_kp, self.spec.swing_level)?;
        self.events.push((EventKind::TaskAdded, pos, "interpolation".into()));
        Ok(())
    }

    fn remove_swing_tasks(&mut self, ctrl: &mut Controller, k: usize) -> Result<(), ScenarioError> {
        let (pos, rot) = self.swing_names(k);
        for n in swing::remove_tasks(ctrl, &swing::TaskNames { position: &pos, orientation: &rot })? {
            self.events.push((EventKind::TaskRemoved, n.to_string(), String::new()));
        }
        Ok(())
    }

    /// The swing and landing feet: stage switch, touch detection, compliance.
    fn update_foot(&mut self, ctrl: &mut Controller, k: usize, inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        // Taken, not cloned (a landing's point and corner lists would be copied every tick):
        // every branch puts the foot's state back.
        match std::mem::replace(&mut self.state[k], FootState::Support) {
            FootState::Swing { mut step, index, resteps } => {
                self.replan_swing(k, &mut step, inp.t);
                self.state[k] = FootState::Swing { step, index, resteps };
                self.update_swing(ctrl, k, (step, index, resteps), inp)
            }
            FootState::Landing { step, index, case, held, corners, resteps } => self.update_landing(ctrl, k, (step, index, case, resteps), held, corners, inp),
            FootState::Support => {
                self.state[k] = FootState::Support;
                self.grow_stance(ctrl, k, inp)
            }
            other => {
                self.state[k] = other;
                Ok(())
            }
        }
    }

    /// A foot standing on part of its sole: the plant's points that touch at this tick (loaded,
    /// or within [`TOUCH_GAP`]) join the hull of what it has touched. A rigid sole on four
    /// coplanar points rests on any three of them (the load split is indeterminate), so the
    /// points loaded at the landing may be a triangle of a larger support; when the touched hull
    /// covers [`GROW_COVERAGE`] more of the sole than the held one, the contact and the walker's
    /// footprint take it (the whole sole from [`FULL_COVERAGE`]). A tick whose points all lie in
    /// the touched hull computes and allocates nothing.
    fn grow_stance(&mut self, ctrl: &mut Controller, k: usize, inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let (Some(mut st), Some(sensed)) = (self.stance[k].take(), inp.sensed) else { return Ok(()) };
        let m = osid_rbd::frame_placement(inp.model, &self.data, self.feet[k].frame_id);
        let n0 = st.touched.len();
        for c in sensed.iter().filter(|c| c.joint == self.feet[k].joint && c.normal.z >= 0.7) {
            let p = m.rotation.transpose() * (c.point - m.translation);
            let touches = c.force.dot(&c.normal) > POINT_FORCE || c.gap <= TOUCH_GAP;
            if touches && landing::outside(&st.touched[..n0], [p.x, p.y], POINT_TOL) && st.touched.len() < st.touched.capacity() {
                st.touched.push([p.x, p.y]);
            }
        }
        if st.touched.len() == n0 {
            self.stance[k] = Some(st);
            return Ok(());
        }
        let grown = landing::hull(&st.touched, POINT_TOL);
        let size = self.feet[k].size;
        let after = landing::coverage(&grown, size[0], size[1]);
        let held = st.held;
        self.stance[k] = Some(Stance::new(&grown, held));
        if after < held + GROW_COVERAGE {
            return Ok(());
        }
        let side = self.feet[k].side;
        let at = Footstep { side, x: m.translation.x, y: m.translation.y, yaw: crate::heading::yaw(&m.rotation) };
        self.events.push((EventKind::Phase, format!("{} foot's support grew", side_name(side)), format!("{:.0} % to {:.0} % of the sole", 100.0 * held, 100.0 * after)));
        if after >= FULL_COVERAGE {
            self.stance[k] = None;
            let c = self.feet[k].contact.clone();
            ctrl.remove_contact(&c.name, 0.0, inp.t)?;
            ctrl.add_contact(c, 0.0, inp.t)?;
            self.walker.set_footprint(side, at);
            return Ok(());
        }
        self.set_partial_contact(ctrl, k, &grown, 0.0, inp.t)?;
        self.walker.set_partial_footprint(side, at, &grown);
        self.stance[k] = Some(Stance::new(&grown, after));
        Ok(())
    }

    /// The sensed contact points on foot `k`'s body, in its sole's x-y coordinates, with the
    /// sole's world placement. `None` without sensing.
    fn touch_points(&mut self, k: usize, inp: &TickInput<'_>) -> (SE3, Option<f64>) {
        let m = osid_rbd::frame_placement(inp.model, &self.data, self.feet[k].frame_id);
        self.scratch.clear();
        let Some(sensed) = inp.sensed else { return (m, None) };
        let mut total = 0.0;
        self.side_hit = None;
        self.touch_top = f64::NEG_INFINITY;
        for c in sensed.iter().filter(|c| c.joint == self.feet[k].joint) {
            let fz = c.force.dot(&c.normal).max(0.0);
            if c.normal.z < 0.7 {
                // Not the sole on a surface it can stand on: the side of something.
                if fz > self.spec.touch_force {
                    self.side_hit = Some(c.point.z);
                }
                continue;
            }
            total += fz;
            // A point the plant reports without load is a candidate within its prediction
            // margin (a stone a few millimetres under the sole), not contact: only loaded
            // points make the contact area.
            if fz > POINT_FORCE {
                let p = m.rotation.transpose() * (c.point - m.translation);
                self.scratch.push([p.x, p.y]);
                self.touch_top = self.touch_top.max(c.point.z);
            }
        }
        // An unloaded sole touches nowhere.
        if total < self.spec.touch_force {
            self.scratch.clear();
        }
        if self.trace && sensed.iter().any(|c| c.joint == self.feet[k].joint && c.point.z > 0.005) {
            let pts: Vec<String> = sensed.iter().filter(|c| c.joint == self.feet[k].joint).map(|c| {
                let p = m.rotation.transpose() * (c.point - m.translation);
                format!("({:.3},{:.3} z{:.3} f{:.0})", p.x, p.y, c.point.z, c.force.dot(&c.normal))
            }).collect();
            eprintln!("[touch {:.3}] {} foot: {}", inp.t, side_name(self.feet[k].side), pts.join(" "));
        }
        (m, Some(total))
    }

    fn update_swing(&mut self, ctrl: &mut Controller, k: usize, (step, index, resteps): (swing::Step, usize, u8), inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let (m, force) = self.touch_points(k, inp);
        // The case a landing is logged with: a re-stepped one, or flat (the early touch's
        // own case in `touch_early`).
        let flat = if resteps > 0 { Case::ReStep } else { Case::Flat };
        // A touch counts in the descent (the second stage): at lift-off the sole still feels the
        // ground it leaves.
        let touched = inp.t >= step.t_mid() && force.is_some_and(|f| f >= self.spec.touch_force);
        let height = m.translation.z - step.to.z;
        let on_time = inp.t + 0.02 >= step.t_land;
        // The side of something at half the step height or above blocks the swing; lower, the
        // sole brushes a stone's side on its way down and goes on.
        if let Some(z) = self.side_hit.filter(|z| z - self.ground_z >= 0.5 * self.spec.step_height) {
            return self.fail(format!(
                "step {index} ({} foot): hit the side of an obstacle {:.3} m above the ground at t = {:.3} s: taller than the step height {} m",
                side_name(self.feet[k].side), z - self.ground_z, inp.t, self.spec.step_height
            ));
        }
        // What it touched is as tall as its highest loaded point (the sole frame sits higher
        // when the foot is tilted onto a corner).
        let top = self.touch_top - self.ground_z;
        if touched && top > self.spec.step_height - 0.005 {
            return self.fail(format!(
                "step {index} ({} foot): touched an obstacle {:.3} m above the ground at t = {:.3} s: taller than the step height {} m",
                side_name(self.feet[k].side), top, inp.t, self.spec.step_height
            ));
        }
        // At its target above the flat ground the sole has landed; above a mapped or seen stone
        // (foothold map, vision's target height) it waits for the touch (a sole at the stone's
        // height may be over its edge).
        let mapped = self.foothold_map().is_some() || self.vision.is_some();
        let at_target = height.abs() < LANDED_HEIGHT && (!mapped || self.near_ground(k, &m));
        let planned = on_time && (force.is_none() || at_target || touched);
        if planned && touched && self.spec.compliance && !self.near_ground(k, &m) {
            // A touch on time above the flat ground (on a stone): the loaded points are the
            // support.
            let hull = landing::hull(&self.scratch, POINT_TOL);
            if self.restep_poor(ctrl, k, (index, resteps), &hull, &m, inp.t)? {
                return Ok(());
            }
            return self.land(ctrl, k, index, (flat, true), Some(&hull), m, inp.t);
        }
        if planned || (touched && !self.spec.compliance && on_time) {
            return self.land(ctrl, k, index, (flat, true), None, m, inp.t);
        }
        if touched && self.near_ground(k, &m) {
            return self.land(ctrl, k, index, (flat, true), None, m, inp.t);
        }
        if touched && self.spec.compliance {
            return self.touch_early(ctrl, k, (step, index, resteps), m, inp.t);
        }
        if inp.t > step.t_land + LATE_LANDING {
            return self.fail(format!(
                "step {index} ({} foot): no ground under the footprint ({:.3}, {:.3}) {LATE_LANDING} s after the landing time; the sole is {:.3} m from it",
                side_name(self.feet[k].side), step.to.x, step.to.y, height
            ));
        }
        self.steer_swing(ctrl, k, &step, inp.t)
    }

    /// Whether every corner of sole `k` (placement `m`) is within [`LANDED_HEIGHT`] of the flat
    /// ground the footprints are planned on: a touch there is a flat landing, whichever corner
    /// the plant felt first.
    fn near_ground(&self, k: usize, m: &SE3) -> bool {
        self.feet[k].corners.iter().all(|e| (m.act_point(&Vector3::new(e[0], e[1], 0.0)).z - self.ground_z).abs() < 2.0 * LANDED_HEIGHT)
    }

    /// The pattern generator re-optimizes the footstep in progress every period: the swing
    /// follows it until [`FREEZE`] before the landing.
    fn replan_swing(&mut self, k: usize, step: &mut swing::Step, t: f64) {
        if let Some(sw) = self.walker.reference().swing.filter(|s| s.side == self.feet[k].side)
            && t + FREEZE < step.t_land
        {
            step.to.x = sw.to.x;
            step.to.y = sw.to.y;
            step.yaw_to = sw.to.yaw;
            if let Some(map) = self.foothold_map() {
                let p = map.foothold([sw.to.x, sw.to.y, sw.to.yaw], self.feet[k].size, self.feet[k].side.sign(), self.ground_z);
                if self.trace && t + FREEZE + 0.001 >= step.t_land {
                    let f = |x: f64, y: f64| map.level_fraction([x, y, sw.to.yaw], self.feet[k].size, self.ground_z);
                    eprintln!("[foothold {t:.3}] {} foot: planned ({:.3},{:.3}) level {:.2} -> ({:.3},{:.3}) level {:.2}", side_name(self.feet[k].side), sw.to.x, sw.to.y, f(sw.to.x, sw.to.y), p[0], p[1], f(p[0], p[1]));
                }
                // A moved footstep is pinned in the walker: its MPC re-plans the CoM and the
                // next footsteps with it.
                if (p[0] - sw.to.x).hypot(p[1] - sw.to.y) > 1e-9 {
                    let side = self.feet[k].side;
                    self.walker.set_footprint(side, Footstep { side, x: p[0], y: p[1], yaw: sw.to.yaw });
                    self.moved[k] = true;
                }
                step.to.x = p[0];
                step.to.y = p[1];
            }
            if self.vision.is_some() {
                step.to.z = self.landing_z(k, [step.to.x, step.to.y, step.yaw_to]);
            }
        }
    }

    /// The map the foothold selection reads (`[walking] foothold = true`): the reconstructed
    /// ground with vision on, else the scene's stones.
    fn foothold_map(&self) -> Option<&dyn foothold::Heights> {
        match (&self.terrain, &self.vision) {
            (Some(t), _) => Some(t),
            (None, Some(v)) if self.spec.foothold => Some(v),
            _ => None,
        }
    }

    /// The swing's final target height: the flat ground's, or with vision the reconstructed
    /// height under the footprint (§4.4.4, [`vision`]).
    fn landing_z(&self, k: usize, foot: [f64; 3]) -> f64 {
        match &self.vision {
            Some(v) => v.landing_z(foot, self.feet[k].size, self.ground_z),
            None => self.ground_z,
        }
    }

    /// The interpolation target of the current stage; past the landing time, on down.
    fn steer_swing(&mut self, ctrl: &mut Controller, k: usize, step: &swing::Step, t: f64) -> Result<(), ScenarioError> {
        let (pos, rot) = self.swing_names(k);
        let mut tg = step.target(t);
        if t + 0.02 >= step.t_land {
            tg.position.z = step.to.z - 0.05;
            tg.t_final = step.t_land + LATE_LANDING + 0.1;
        }
        swing::steer(ctrl, &swing::TaskNames { position: &pos, orientation: &rot }, tg, step.orientation(t))?;
        Ok(())
    }

    /// An early touch (§4.4.1): on a planar support the foot stops; on a point or an edge it
    /// holds that and drives its far corners down.
    fn touch_early(&mut self, ctrl: &mut Controller, k: usize, (step, index, resteps): (swing::Step, usize, u8), m: SE3, t: f64) -> Result<(), ScenarioError> {
        let hull = landing::hull(&self.scratch, POINT_TOL);
        let size = self.feet[k].size;
        let Some(held) = landing::support(&hull, size[0], size[1]) else { return Ok(()) };
        let restepped = if resteps > 0 { Some(Case::ReStep) } else { None };
        if let Support::Planar(h) = &held {
            if self.restep_poor(ctrl, k, (index, resteps), h, &m, t)? {
                return Ok(());
            }
            return self.land(ctrl, k, index, (restepped.unwrap_or(Case::Flat), true), Some(h), m, t);
        }
        if self.restep(ctrl, k, index, resteps, (&held, &hull), &m, t)? {
            return Ok(());
        }
        self.remove_swing_tasks(ctrl, k)?;
        let case = restepped.unwrap_or(held.case());
        let corners = self.hold_support(ctrl, k, &held, self.feet[k].ramp.min(0.05), t)?;
        self.report.first_touch(index, side_name(self.feet[k].side), case, t, m.translation, self.ground_z);
        self.events.push((EventKind::Phase, format!("step {index} touches"), format!("{} foot, {}", side_name(self.feet[k].side), case.name())));
        self.state[k] = FootState::Landing { step, index, case, held, corners, resteps };
        Ok(())
    }

    /// The foot's contact on `held` (ramped in over `ramp`), z tasks on its far corners (4.7)–(4.9)
    /// replacing the previous ones.
    fn hold_support(&mut self, ctrl: &mut Controller, k: usize, held: &Support, ramp: f64, t: f64) -> Result<Vec<usize>, ScenarioError> {
        let corners = held.far_corners(&self.feet[k].corners, POINT_TOL);
        self.set_partial_contact(ctrl, k, held.points(), ramp, t)?;
        self.remove_corner_tasks_except(ctrl, k, &corners)?;
        for &c in &corners {
            if ctrl.task_mut(&self.corner_task_name(k, c)).is_err() {
                self.add_corner_task(ctrl, k, c)?;
            }
        }
        Ok(corners)
    }

    /// The foot's contact holding only `points` (sole coordinates).
    fn set_partial_contact(&mut self, ctrl: &mut Controller, k: usize, points: &[[f64; 2]], ramp: f64, t: f64) -> Result<(), ScenarioError> {
        let mut c = self.feet[k].contact.clone();
        c.geometry = ContactGeometry::Planar { points: points.iter().map(|p| Vector3::new(p[0], p[1], 0.0)).collect() };
        if ctrl.has_contact(&c.name) {
            ctrl.remove_contact(&c.name, 0.0, t)?;
        }
        self.events.push((EventKind::ContactAdded, c.name.clone(), format!("{} points", points.len())));
        ctrl.add_contact(c, ramp, t)?;
        Ok(())
    }

    fn corner_task_name(&self, k: usize, c: usize) -> String {
        format!("{}_corner{c}_down", side_name(self.feet[k].side))
    }

    /// A z-only task driving corner `c` to just below the ground.
    fn add_corner_task(&mut self, ctrl: &mut Controller, k: usize, c: usize) -> Result<(), ScenarioError> {
        let name = self.corner_task_name(k, c);
        let target = SE3::new(nalgebra::Matrix3::identity(), Vector3::new(0.0, 0.0, self.ground_z - 0.01));
        let task = Se3::new(&name, &self.feet[k].corner_frames[c], target, Gains::critical(100.0)).with_mask([false, false, true, false, false, false]);
        ctrl.push_task(Box::new(task), self.spec.swing_level)?;
        self.events.push((EventKind::TaskAdded, name, "landing corner".into()));
        Ok(())
    }

    /// A landing foot on a point or an edge: when what touches now holds the foot differently
    /// (a new point, a longer edge) it becomes the contact and its far corners get the tasks;
    /// a planar support and the sole is down. Past [`LATE_LANDING`], the foot lands on what it
    /// holds (best effort).
    fn update_landing(&mut self, ctrl: &mut Controller, k: usize, (step, index, case, resteps): (swing::Step, usize, Case, u8), held: Support, corners: Vec<usize>, inp: &TickInput<'_>) -> Result<(), ScenarioError> {
        let (m, _) = self.touch_points(k, inp);
        // The sole is down when the points loaded at this tick make a plane: a sole rocking
        // about an edge loads its ends in turn, and their union is no support.
        let size = self.feet[k].size;
        let loaded = landing::support_rotated(&landing::hull(&self.scratch, POINT_TOL), size[0], size[1]);
        // Otherwise what the foot holds stays held (its far corners are driven down about it):
        // the support grows from a point to an edge, and a sole rocking between two stones does
        // not trade one point for the other every tick.
        self.scratch.extend_from_slice(held.points());
        let now = match loaded {
            Some(Support::Planar(h)) => Some(Support::Planar(h)),
            _ => landing::support_rotated(&landing::hull(&self.scratch, POINT_TOL), size[0], size[1]).filter(|s| !matches!(s, Support::Planar(_))),
        };
        match now {
            Some(Support::Planar(h)) => self.end_landing(ctrl, k, (index, case, resteps), &h, m, inp.t),
            _ if inp.t > step.t_land + LATE_LANDING => self.end_landing(ctrl, k, (index, case, resteps), held.points(), m, inp.t),
            Some(s) if s.differs(&held, HOLD_TOL) => {
                let corners = self.hold_support(ctrl, k, &s, 0.0, inp.t)?;
                self.state[k] = FootState::Landing { step, index, case, held: s, corners, resteps };
                Ok(())
            }
            _ => {
                self.state[k] = FootState::Landing { step, index, case, held, corners, resteps };
                Ok(())
            }
        }
    }

    /// The end of a compliant landing on `hull`: the sole lands on it, or re-steps off it when
    /// it is too small to stand on ([`restep::MIN_COVERAGE`]).
    fn end_landing(&mut self, ctrl: &mut Controller, k: usize, (index, case, resteps): (usize, Case, u8), hull: &[[f64; 2]], m: SE3, t: f64) -> Result<(), ScenarioError> {
        if self.restep_poor(ctrl, k, (index, resteps), hull, &m, t)? {
            return Ok(());
        }
        self.remove_corner_tasks_except(ctrl, k, &[])?;
        self.land(ctrl, k, index, (case, false), Some(hull), m, t)
    }

    fn remove_corner_tasks_except(&mut self, ctrl: &mut Controller, k: usize, keep: &[usize]) -> Result<(), ScenarioError> {
        for c in 0..4 {
            let name = self.corner_task_name(k, c);
            if !keep.contains(&c) && ctrl.task_mut(&name).is_ok() {
                ctrl.remove_task(&name)?;
                self.events.push((EventKind::TaskRemoved, name, String::new()));
            }
        }
        Ok(())
    }

    /// The sole is down: the contact on the whole sole (or, when the sensed points cover less
    /// than [`FULL_COVERAGE`] of it, on their hull), the walker told where the foot is. `first`: the sole
    /// touches for the first time (not the end of a compliant landing).
    #[allow(clippy::too_many_arguments)]
    fn land(&mut self, ctrl: &mut Controller, k: usize, index: usize, (case, first): (Case, bool), hull: Option<&[[f64; 2]]>, m: SE3, t: f64) -> Result<(), ScenarioError> {
        self.remove_swing_tasks(ctrl, k)?;
        let foot = &self.feet[k];
        let partial = hull.filter(|h| h.len() < 3 || landing::coverage(h, foot.size[0], foot.size[1]) < FULL_COVERAGE);
        let ramp = if first { foot.ramp.min(self.walker.params().double_support.max(0.02)) } else { 0.0 };
        self.stance[k] = partial.filter(|_| self.spec.grow_support).map(|h| Stance::new(h, landing::coverage(h, foot.size[0], foot.size[1])));
        match partial {
            Some(h) => self.set_partial_contact(ctrl, k, h, ramp, t)?,
            None => {
                let c = self.feet[k].contact.clone();
                if ctrl.has_contact(&c.name) {
                    ctrl.remove_contact(&c.name, 0.0, t)?;
                }
                self.events.push((EventKind::ContactAdded, c.name.clone(), format!("sole, ramp {ramp} s")));
                ctrl.add_contact(c, ramp, t)?;
            }
        }
        let side = self.feet[k].side;
        if first {
            self.report.first_touch(index, side_name(side), case, t, m.translation, self.ground_z);
        }
        self.report.landed(index, t, m.translation);
        // A sole down on its whole area within ON_TIME of the walker's landing lands on the plan
        // (it is there within the swing's tracking error); one down earlier (on an obstacle) or
        // later, or on part of itself, is where the plant put it.
        let due = self.walker.reference().swing.filter(|s| s.side == side).map(|s| s.t_land - t);
        let on_plan = first && partial.is_none() && !self.moved[k] && due.is_some_and(|d| (0.0..=ON_TIME).contains(&d));
        self.moved[k] = false;
        let at = Footstep { side, x: m.translation.x, y: m.translation.y, yaw: crate::heading::yaw(&m.rotation) };
        match partial {
            _ if on_plan => {}
            Some(h) => self.walker.set_partial_footprint(side, at, h),
            None => self.walker.set_footprint(side, at),
        }
        self.state[k] = FootState::Support;
        self.events.push((EventKind::Phase, format!("step {index} landed"), format!("{} foot, {}", side_name(side), case.name())));
        Ok(())
    }

    fn fail(&mut self, msg: String) -> Result<(), ScenarioError> {
        if self.failure.is_none() {
            self.failure = Some(msg);
        }
        Ok(())
    }
}
