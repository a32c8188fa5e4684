//! The closed loop: each tick reads the state from the plant (the native simulator, rapier, or
//! the kinematic double integrator), advances the timeline, solves the controller, applies the
//! torques (or integrates q̈), and hands a frame to the MCAP recorder (writer thread).
use crate::build;
use crate::error::ScenarioError;
use crate::metrics;
use crate::plant::{Command, ExternalPlant, KinematicPlant, NativePlant, Plant, RapierPlant};
use crate::spec::{FinalFrameCheck, Scenario, StepSpec, TaskSpec};
use nalgebra::Vector3;
use osid_capture as cap;
use osid_rbd::{FrameKind, Model, Shape};
use osid_sim::{EnvShape, RapierOptions, RapierSim, Scene, SimOptions, Simulator};
use osid_tasks::{Controller, ControllerOptions, DampingAnchor, Formulation, SolveStatus, Task};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Options of a run that are not part of the scenario file.
#[derive(Clone, Debug, Default)]
pub struct SessionOptions {
    /// MCAP output; `None` = no log.
    pub out: Option<PathBuf>,
    /// Overwrite an existing output file.
    pub force: bool,
    /// Override the scenario's backend (`native`, `rapier`) or mode (`torque`, `kinematic`).
    pub backend: Option<String>,
    pub mode: Option<String>,
    /// Override the duration (s), e.g. for CI-sized runs.
    pub duration: Option<f64>,
    /// Override the formulation.
    pub formulation: Option<String>,
    /// Keep per-tick arrays in memory ([`Session::history`]).
    pub keep_history: bool,
}

/// Per-tick arrays kept when [`SessionOptions::keep_history`] is set.
#[derive(Clone, Debug, Default)]
pub struct History {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
    pub com: Vec<[f64; 3]>,
    pub base_height: Vec<f64>,
    pub total_us: Vec<f64>,
    /// Error norm per task name (NaN while the task is absent).
    pub task_error: BTreeMap<String, Vec<f64>>,
    /// Controller vertical force per contact name (NaN while absent).
    pub contact_fz: BTreeMap<String, Vec<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct CheckResult {
    pub name: String,
    pub passed: bool,
    pub detail: String,
}

/// What a run achieved.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    pub scenario: String,
    pub ticks: usize,
    pub t_end: f64,
    pub steps_fired: usize,
    pub steps_total: usize,
    /// Why the run ended early (fall, timeout with the infeasible task, solver error).
    pub failure: Option<String>,
    /// Task still infeasible when a timed-out step gave up: (task, level, slack norm).
    pub infeasible: Vec<(String, i32, f64)>,
    pub checks: Vec<CheckResult>,
    pub median_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
    pub final_task_error: BTreeMap<String, f64>,
    pub min_base_height: f64,
    /// Horizontal displacement of the slip frames from their initial position, max over the run.
    pub max_slip: BTreeMap<String, f64>,
    /// Smallest controller normal force over the run (N).
    pub min_normal_force: f64,
    /// Largest tick-to-tick change of a contact's total normal force (controller, N), and which
    /// contact and when.
    pub max_force_jump: f64,
    pub force_jump_at: Option<(String, f64)>,
    /// Largest joint-limit violation (rad, 0 = none).
    pub max_limit_violation: f64,
    /// The HQP solver's active-set iterations: the most in one tick, and the ticks that ended
    /// at its iteration cap (best-effort solutions, status `IterationLimit`).
    pub max_iterations: usize,
    pub iteration_limit_ticks: usize,
    /// Simulator contacts by frame on the last tick (vertical force, N).
    pub final_contact_fz: BTreeMap<String, f64>,
    /// Controller vertical force per active contact on the last tick (N).
    pub final_controller_fz: BTreeMap<String, f64>,
    /// With `[checks.load_sharing]`: each considered contact's share of the weight at the end
    /// (simulator vertical force on its body, averaged over the check's window, / m·g).
    pub load_share: BTreeMap<String, f64>,
    /// With `[checks.com_in_support]`: the smallest margin of the CoM's ground projection inside
    /// the support polygon over the run (m, negative = outside), and when it first went below the
    /// check's margin.
    pub min_com_support_margin: Option<f64>,
    pub com_left_support_at: Option<f64>,
    /// With `[[checks.final_frame]]`: each frame's final world position and the simulator's
    /// vertical contact force on its body (N).
    pub final_frames: BTreeMap<String, ([f64; 3], f64)>,
    /// Largest simulator contact force on a body that is no declared contact's body (N), with
    /// that body's joint name and the time (`max_unplanned_force` check).
    pub max_unplanned_force: f64,
    pub unplanned_contact: Option<(String, f64)>,
    pub log: Option<cap::RecordStats>,
    pub dropped_frames: u64,
}

impl RunSummary {
    pub fn passed(&self) -> bool {
        self.failure.is_none() && self.checks.iter().all(|c| c.passed)
    }

    /// A human-readable report.
    pub fn report(&self) -> String {
        let mut s = format!(
            "{}: {} ticks, t = {:.3} s, timeline {}/{} steps, tick median {:.0} µs, p99 {:.0} µs, max {:.0} µs\n",
            self.scenario, self.ticks, self.t_end, self.steps_fired, self.steps_total, self.median_us, self.p99_us, self.max_us
        );
        s += &format!(
            "  min base height {:.4} m, min normal force {:.3} N, max force jump {:.2} N/tick, max limit violation {:.2e} rad\n",
            self.min_base_height, self.min_normal_force, self.max_force_jump, self.max_limit_violation
        );
        s += &format!("  solver: max {} iterations in a tick, {} ticks at the iteration cap\n", self.max_iterations, self.iteration_limit_ticks);
        for (k, v) in &self.final_task_error {
            s += &format!("  task {k}: final error {v:.3e}\n");
        }
        for (k, v) in &self.max_slip {
            s += &format!("  slip {k}: {:.2} mm\n", v * 1e3);
        }
        if !self.final_contact_fz.is_empty() {
            let parts: Vec<_> = self.final_contact_fz.iter().map(|(k, v)| format!("{k} {v:.1} N")).collect();
            s += &format!("  final contact forces (simulator): {}\n", parts.join(", "));
        }
        if !self.final_controller_fz.is_empty() {
            let parts: Vec<_> = self.final_controller_fz.iter().map(|(k, v)| format!("{k} {v:.1} N")).collect();
            s += &format!("  final contact forces (controller): {}\n", parts.join(", "));
        }
        if !self.load_share.is_empty() {
            let parts: Vec<_> = self.load_share.iter().map(|(k, v)| format!("{k} {:.1} %", v * 100.0)).collect();
            s += &format!("  final weight shares (simulator): {}\n", parts.join(", "));
        }
        for (k, (p, fz)) in &self.final_frames {
            s += &format!("  final {k}: ({:.4}, {:.4}, {:.4}) m, contact force {fz:.1} N\n", p[0], p[1], p[2]);
        }
        if let Some((b, t)) = &self.unplanned_contact {
            s += &format!("  largest unplanned contact: {:.1} N on {b} at t = {t:.3} s\n", self.max_unplanned_force);
        }
        if let Some(m) = self.min_com_support_margin {
            s += &format!("  CoM support margin: min {:.1} mm", m * 1e3);
            match self.com_left_support_at {
                Some(t) => s += &format!(", left the support polygon at t = {t:.3} s\n"),
                None => s += "\n",
            }
        }
        for c in &self.checks {
            s += &format!("  check {:<28} {}  {}\n", c.name, if c.passed { "ok  " } else { "FAIL" }, c.detail);
        }
        if let Some(l) = &self.log {
            s += &format!("  log: {} ticks, {} messages, {} bytes, {} dropped\n", l.ticks, l.messages, l.bytes, l.dropped);
        }
        if let Some(f) = &self.failure {
            s += &format!("  FAILED: {f}\n");
        }
        s
    }
}

/// Progress of a run, handed to the progress callback about 100 times per run.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub tick: usize,
    pub ticks: usize,
    pub t: f64,
}

/// A closed-loop run.
pub struct Session {
    pub scenario: Scenario,
    model: Arc<Model>,
    ctrl: Controller,
    plant: Box<dyn Plant>,
    /// A tick whose command the plant took but whose outcome is still to be observed (a plant
    /// the caller advances: observed once its next state is pushed).
    pending: bool,
    recorder: Option<cap::Recorder>,
    data: osid_rbd::Data,
    dt: f64,
    duration: f64,
    tick: usize,
    t: f64,
    step_idx: usize,
    step_armed_at: f64,
    last_fired_at: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
    body_frames: Vec<usize>,
    actuated: Vec<(usize, usize, bool)>, // (idx_q, idx_v, continuous)
    mass: f64,
    summary: RunSummary,
    timings: Vec<f64>,
    slip_frames: Vec<(String, usize, Vector3<f64>)>,
    contact_frames: Vec<(String, usize)>,
    always_frames: Vec<(String, usize)>,
    in_contact_everywhere: BTreeMap<String, usize>,
    last_fz: BTreeMap<String, f64>,
    history: Option<History>,
    ended: bool,
    base_height0: f64,
    /// For `when = { contact = ... }`: frames currently touching (simulator).
    touching: Vec<(usize, f64)>, // (joint, fz)
    /// Per actuated joint: −1 at its lower limit, +1 at its upper, 0 inside (for `limit` events).
    at_limit: Vec<i8>,
    /// Gaze targets moving along minimum-jerk lines.
    gaze_lines: Vec<GazeLine>,
    /// `[[checks.final_frame]]` with resolved frame ids.
    final_frames: Vec<(FinalFrameCheck, usize)>,
    /// `[checks.load_sharing]`: (contact name, frame id) and a ring buffer of the last ticks'
    /// simulator vertical forces (row-major, one row per tick).
    share_contacts: Vec<(String, usize)>,
    share_ring: Vec<f64>,
    share_rows: usize,
    share_next: usize,
    share_filled: usize,
    /// `[checks.com_in_support]`: contact names (empty = all active) and a reused polygon.
    support_contacts: Option<(Vec<String>, f64)>,
    support_poly: Vec<[f64; 3]>,
    support_pts: Vec<Vector3<f64>>,
    /// Joints (bodies) of the declared contact frames, and a reused per-body force sum.
    declared_joints: Vec<usize>,
    body_force: Vec<(usize, Vector3<f64>)>,
}

/// A gaze target turning about the camera position `eye`, from the optical axis `axis` by the
/// rotation vector `turn` (minimum-jerk over `[t0, t0 + d]`), at distance `dist`; at the end it
/// is the requested point.
struct GazeLine {
    task: String,
    eye: Vector3<f64>,
    axis: Vector3<f64>,
    turn: Vector3<f64>,
    dist: f64,
    t0: f64,
    d: f64,
}

impl Session {
    pub fn new(scenario: Scenario, options: SessionOptions) -> Result<Session, ScenarioError> {
        Session::build(scenario, options, None)
    }

    /// A session driving `plant` instead of the one the scenario (or `options`) names, e.g. an
    /// [`ExternalPlant`] or another simulator behind the [`Plant`] trait. The plant must start at
    /// the scenario's initial state ([`build::initial_q`], zero velocity).
    pub fn with_plant(scenario: Scenario, options: SessionOptions, plant: Box<dyn Plant>) -> Result<Session, ScenarioError> {
        Session::build(scenario, options, Some(plant))
    }

    fn build(scenario: Scenario, options: SessionOptions, plant: Option<Box<dyn Plant>>) -> Result<Session, ScenarioError> {
        let sc = scenario;
        let model = build::load_model(&sc)?;
        let scene = build::load_scene(&sc)?;
        let q0 = build::initial_q(&sc, &model)?;
        let dt = *sc.spec.dt.get_ref();
        let duration = options.duration.unwrap_or(*sc.spec.duration.get_ref());
        let formulation = options.formulation.clone().unwrap_or_else(|| sc.spec.controller.formulation.get_ref().clone());
        let formulation = match formulation.as_str() {
            "full" => Formulation::Full,
            "reduced_explicit_force" => Formulation::ReducedExplicitForce,
            "reduced" => Formulation::Reduced,
            f => return Err(ScenarioError::Other(format!("unknown formulation `{f}`"))),
        };
        let amodel = Arc::new(model.clone());
        let mut copts = ControllerOptions { formulation, dt, ..Default::default() };
        for (spec, what, dst) in [(&sc.spec.controller.hqp_tol_feas, "hqp_tol_feas", &mut copts.hqp.tol_feas), (&sc.spec.controller.hqp_tol_mult, "hqp_tol_mult", &mut copts.hqp.tol_mult)] {
            if let Some(v) = spec {
                let x = *v.get_ref();
                if !(x.is_finite() && x > 0.0) {
                    return Err(sc.err_at(v, format!("{what}: must be finite and > 0, got {x}")));
                }
                *dst = x;
            }
        }
        if let Some(v) = &sc.spec.controller.damping_anchor {
            copts.hqp.damping_anchor = match v.get_ref().as_str() {
                "start" => DampingAnchor::Start,
                "reference" => DampingAnchor::Reference,
                a => return Err(sc.err_at(v, format!("damping_anchor: `{a}` is not one of `start`, `reference`"))),
            };
        }
        if let Some(b) = sc.spec.controller.map_warm_start {
            copts.map_warm_start = b;
        }
        let mut ctrl = Controller::new(amodel.clone(), copts);
        let ld = &sc.spec.controller.level_damping;
        for (p, &d) in ld.get_ref() {
            let prio: i32 = p.trim().parse().map_err(|_| sc.err_at(ld, format!("level_damping: `{p}` is not a priority (an integer)")))?;
            ctrl.set_level_damping(prio, d).map_err(|e| sc.err_at(ld, format!("level_damping: {e}")))?;
        }
        let mut data = model.create_data();
        for c in sc.spec.contacts.iter().filter(|c| c.active) {
            ctrl.add_contact(build::contact(&sc, &model, c)?, 0.0, 0.0)?;
        }
        for t in &sc.spec.tasks {
            push(&sc, &model, &mut data, &mut ctrl, &q0, t, 0.0)?;
        }
        // Check the frames named by later steps now, so a typo fails before the run starts.
        for st in &sc.spec.timeline {
            for t in &st.add_task {
                build::task(&sc, &model, &mut data, &q0, t, 0.0)?;
            }
            for tg in &st.set_target {
                if let Some(f) = &tg.follow {
                    build::frame_id(&sc, &model, f)?;
                }
            }
            if let Some(w) = &st.when
                && let Some(f) = &w.get_ref().contact
            {
                build::frame_id(&sc, &model, f)?;
            }
        }
        let v0 = vec![0.0; model.nv];
        let plant = match plant {
            Some(p) => p,
            None => make_plant(&sc, &options, &model, &scene, &q0)?,
        };
        let body_frames: Vec<usize> =
            model.frames.iter().enumerate().filter(|(_, f)| f.kind == FrameKind::Body).map(|(k, _)| k).collect();
        let mut actuated = vec![];
        for j in 1..model.njoints {
            if model.has_free_flyer && j == 1 {
                continue;
            }
            if model.nvs[j] == 1 {
                actuated.push((model.idx_q[j], model.idx_v[j], model.nqs[j] == 2));
            }
        }
        let frame_pos = |data: &mut osid_rbd::Data, f: usize| -> Vector3<f64> {
            osid_rbd::forward_kinematics(&model, data, &q0).ok();
            osid_rbd::frame_placement(&model, data, f).translation
        };
        let checks = &sc.spec.checks;
        let mut slip_frames = vec![];
        for n in &checks.slip_frames {
            let f = model.frame_id(n).map_err(|_| ScenarioError::Other(format!("[checks] slip_frames: unknown frame `{n}`")))?;
            slip_frames.push((n.clone(), f, frame_pos(&mut data, f)));
        }
        let mut always_frames = vec![];
        for n in &checks.always_in_contact {
            let f = model.frame_id(n).map_err(|_| ScenarioError::Other(format!("[checks] always_in_contact: unknown frame `{n}`")))?;
            always_frames.push((n.clone(), f));
        }
        let contact_frames: Vec<(String, usize)> =
            sc.spec.contacts.iter().map(|c| (c.frame.get_ref().clone(), model.frame_id(c.frame.get_ref()).unwrap_or(0))).collect();
        let mut final_frames = vec![];
        for f in &checks.final_frame {
            final_frames.push((f.clone(), build::frame_id(&sc, &model, &f.frame)?));
        }
        let mut share_contacts = vec![];
        let mut share_rows = 0;
        if let Some(ls) = &checks.load_sharing {
            let ls = ls.get_ref();
            for c in &sc.spec.contacts {
                if ls.contacts.is_empty() || ls.contacts.iter().any(|n| n.get_ref() == c.name.get_ref()) {
                    share_contacts.push((c.name.get_ref().clone(), build::frame_id(&sc, &model, &c.frame)?));
                }
            }
            share_rows = ((ls.window / dt).round() as usize).max(1);
        }
        let mut declared_joints: Vec<usize> = vec![];
        for c in &sc.spec.contacts {
            let j = model.frames[build::frame_id(&sc, &model, &c.frame)?].parent_joint;
            if !declared_joints.contains(&j) {
                declared_joints.push(j);
            }
        }
        let support_contacts = checks
            .com_in_support
            .as_ref()
            .map(|cs| (cs.get_ref().contacts.iter().map(|n| n.get_ref().clone()).collect::<Vec<_>>(), cs.get_ref().margin));
        let recorder = match &options.out {
            Some(path) => {
                let layout = layout(&sc, &model, &scene, &body_frames, dt);
                let opts = cap::RecorderOptions { overwrite: options.force, ..Default::default() };
                Some(cap::Recorder::create(path, layout, opts)?)
            }
            None => None,
        };
        let na = model.n_actuated();
        let mass = model.total_mass();
        let base_height0 = if model.has_free_flyer { q0[2] } else { 0.0 };
        let steps_total = sc.spec.timeline.len();
        let name = sc.name();
        let mut s = Session {
            scenario: sc,
            model: amodel,
            ctrl,
            plant,
            pending: false,
            recorder,
            data,
            dt,
            duration,
            tick: 0,
            t: 0.0,
            step_idx: 0,
            step_armed_at: 0.0,
            last_fired_at: 0.0,
            q: q0,
            v: v0,
            tau: vec![0.0; na],
            body_frames,
            actuated,
            mass,
            summary: RunSummary {
                scenario: name,
                steps_total,
                min_base_height: f64::INFINITY,
                min_normal_force: f64::INFINITY,
                ..Default::default()
            },
            timings: Vec::with_capacity((duration / dt) as usize + 2),
            slip_frames,
            contact_frames,
            always_frames,
            in_contact_everywhere: BTreeMap::new(),
            last_fz: BTreeMap::new(),
            history: if options.keep_history { Some(History::default()) } else { None },
            ended: false,
            base_height0,
            touching: vec![],
            at_limit: vec![],
            gaze_lines: vec![],
            final_frames,
            share_ring: vec![0.0; share_rows * share_contacts.len()],
            share_contacts,
            share_rows,
            share_next: 0,
            share_filled: 0,
            support_contacts,
            support_poly: Vec::with_capacity(64),
            support_pts: Vec::with_capacity(64),
            declared_joints,
            body_force: Vec::with_capacity(16),
        };
        s.at_limit = vec![0; s.actuated.len()];
        for (n, _) in s.always_frames.clone() {
            s.in_contact_everywhere.insert(n, 0);
        }
        s.event(cap::EventKind::Phase, "start", &format!("scenario {}", s.summary.scenario))?;
        Ok(s)
    }

    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }
    pub fn controller(&self) -> &Controller {
        &self.ctrl
    }
    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.ctrl
    }
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }
    /// The plant as its concrete type, e.g. `plant_mut::<ExternalPlant>()` to push its state.
    pub fn plant_mut<P: Plant>(&mut self) -> Option<&mut P> {
        self.plant.as_any_mut().downcast_mut::<P>()
    }
    /// The external plant, if the session drives one.
    pub fn external(&mut self) -> Option<&mut ExternalPlant> {
        self.plant_mut::<ExternalPlant>()
    }
    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn q(&self) -> &[f64] {
        &self.q
    }
    pub fn v(&self) -> &[f64] {
        &self.v
    }
    pub fn history(&self) -> Option<&History> {
        self.history.as_ref()
    }
    pub fn ticks(&self) -> usize {
        ((self.duration / self.dt) + 1e-9).floor() as usize
    }
    pub fn ended(&self) -> bool {
        self.ended
    }

    fn event(&mut self, kind: cap::EventKind, name: &str, detail: &str) -> Result<(), ScenarioError> {
        if let Some(r) = &mut self.recorder {
            r.event(cap::Event { t: self.t, kind, name: name.into(), detail: detail.into() })?;
        }
        Ok(())
    }

    /// Runs to the end (duration, a `stop` step, a failure). `progress` is called about 100 times.
    pub fn run(mut self, mut progress: impl FnMut(Progress)) -> Result<RunSummary, ScenarioError> {
        let n = self.ticks();
        let every = (n / 100).max(1);
        while !self.ended && self.tick < n {
            self.step()?;
            if self.tick % every == 0 || self.ended {
                progress(Progress { tick: self.tick, ticks: n, t: self.t });
            }
        }
        self.finish()
    }

    /// One control tick. Returns `Ok(false)` once the run has ended.
    ///
    /// With a plant the caller advances ([`Plant::advances`] false, e.g. an [`ExternalPlant`]),
    /// push the measured state first; the command is then in the plant, and the tick is
    /// observed (checks, log) on the next call (or at [`Session::finish`]), once its outcome has
    /// been pushed.
    pub fn step(&mut self) -> Result<bool, ScenarioError> {
        self.observe_pending()?;
        if self.tick >= self.ticks() {
            self.ended = true;
        }
        if self.ended {
            return Ok(false);
        }
        self.read_state();
        self.timeline()?;
        if self.ended {
            return Ok(false);
        }
        self.update_gaze_lines()?;
        let t = self.t;
        let out = match self.ctrl.solve(&self.q, &self.v, t) {
            Ok(o) => o,
            Err(e) => {
                let msg = format!("controller failed at t = {t:.3} s (tick {}): {e}", self.tick);
                self.fail(msg.clone())?;
                return Err(ScenarioError::Other(msg));
            }
        };
        self.tau.copy_from_slice(out.tau.as_slice());
        let total_us = out.timings.total_us;
        self.timings.push(total_us);
        let res = self.plant.step(Command { tau: &self.tau, qdd: out.qdd.as_slice() });
        if let Err(e) = res {
            let msg = format!("simulation failed at t = {t:.3} s (tick {}): {e}", self.tick);
            self.fail(msg.clone())?;
            return Err(ScenarioError::Other(msg));
        }
        if self.plant.advances() {
            self.end_tick()?;
        } else {
            self.pending = true;
        }
        Ok(!self.ended)
    }

    /// Observes the tick whose outcome is now known and moves the clock on.
    fn end_tick(&mut self) -> Result<(), ScenarioError> {
        self.observe()?;
        self.tick += 1;
        self.t = self.tick as f64 * self.dt;
        Ok(())
    }

    fn observe_pending(&mut self) -> Result<(), ScenarioError> {
        if std::mem::take(&mut self.pending) {
            self.end_tick()?;
        }
        Ok(())
    }

    fn read_state(&mut self) {
        self.q.copy_from_slice(self.plant.q());
        self.v.copy_from_slice(self.plant.v());
        self.refresh_touching();
    }

    /// Contacts by robot joint: the plant's, or for a plant that senses none (kinematic) the
    /// controller's own (which hold exactly by construction).
    fn refresh_touching(&mut self) {
        self.touching.clear();
        match self.plant.contacts() {
            Some(cs) => self.touching.extend(cs.iter().map(|c| (c.joint, c.force.z))),
            None => {
                for c in &self.ctrl.output().contacts {
                    if let Some(spec) = self.scenario.spec.contacts.iter().find(|s| s.name.get_ref() == &c.name)
                        && let Ok(f) = self.model.frame_id(spec.frame.get_ref())
                    {
                        self.touching.push((self.model.frames[f].parent_joint, c.force.z));
                    }
                }
            }
        }
    }

    fn frame_fz(&self, frame: usize) -> f64 {
        let j = self.model.frames[frame].parent_joint;
        self.touching.iter().filter(|(jj, _)| *jj == j).map(|(_, f)| f).sum()
    }

    fn timeline(&mut self) -> Result<(), ScenarioError> {
        let steps = self.scenario.spec.timeline.clone();
        while self.step_idx < steps.len() {
            let st = &steps[self.step_idx];
            let fire = if let Some(at) = &st.at {
                self.t + 1e-12 >= *at.get_ref()
            } else if let Some(a) = &st.after {
                self.t + 1e-12 >= self.last_fired_at + *a.get_ref()
            } else if let Some(w) = &st.when {
                let c = w.get_ref();
                if let (Some(task), Some(eps)) = (&c.task, c.error_below) {
                    let e = self.ctrl.output().tasks.iter().find(|r| &r.name == task.get_ref()).map(|r| norm(&r.error));
                    self.tick > 0 && e.is_some_and(|e| e < eps)
                } else if let Some(f) = &c.contact {
                    let fid = self.model.frame_id(f.get_ref()).unwrap_or(0);
                    self.frame_fz(fid) >= c.min_force.unwrap_or(1.0)
                } else {
                    false
                }
            } else {
                true
            };
            if !fire {
                if let (Some(_), Some(to)) = (&st.when, st.timeout)
                    && self.t > self.step_armed_at + to
                {
                    self.timeout(st, to)?;
                }
                return Ok(());
            }
            self.fire(st)?;
            self.step_idx += 1;
            self.summary.steps_fired = self.step_idx;
            self.last_fired_at = self.t;
            self.step_armed_at = self.t;
            if self.ended {
                return Ok(());
            }
        }
        Ok(())
    }

    fn timeout(&mut self, st: &StepSpec, to: f64) -> Result<(), ScenarioError> {
        let out = self.ctrl.output();
        let worst = infeasible_tasks(out);
        let what = st.when.as_ref().map(|w| {
            let c = w.get_ref();
            match (&c.task, &c.contact) {
                (Some(t), _) => format!("task `{}` error below {}", t.get_ref(), c.error_below.unwrap_or(0.0)),
                (_, Some(f)) => format!("contact at `{}`", f.get_ref()),
                _ => String::new(),
            }
        });
        let line = st.when.as_ref().map(|w| self.scenario.source.line_col(w.span().start).0).unwrap_or(0);
        let cond_task = st.when.as_ref().and_then(|w| w.get_ref().task.as_ref().map(|t| t.get_ref().clone()));
        // The task the condition waits for, if infeasible, else the highest infeasible task that
        // is not the lowest (posture-like) level.
        let min_prio = worst.iter().map(|w| w.1).max();
        let blame = cond_task
            .as_ref()
            .and_then(|ct| worst.iter().find(|w| &w.0 == ct).cloned())
            .or_else(|| worst.iter().find(|w| Some(w.1) != min_prio || worst.len() == 1).cloned());
        let detail = match &blame {
            Some((n, p, s)) => format!("task `{n}` (level {p}) stayed infeasible, slack norm {s:.4}"),
            None => "no task reported infeasible".into(),
        };
        let msg = format!(
            "{}:{line}: timeline step {} timed out after {to} s waiting for {}: {detail}",
            self.scenario.source.path.display(),
            self.step_idx + 1,
            what.unwrap_or_default()
        );
        self.summary.infeasible = worst;
        self.fail(msg)
    }

    /// What the controller was doing when the robot fell: the timeline step it waited for (a
    /// task's error, with its current value) and the tasks infeasible on that tick (also kept
    /// in [`RunSummary::infeasible`]), so that a fall is never a silent failure.
    fn fall_context(&mut self) -> String {
        let out = self.ctrl.output();
        let worst = infeasible_tasks(out);
        let mut ctx = String::new();
        if let Some(st) = self.scenario.spec.timeline.get(self.step_idx)
            && let Some(w) = &st.when
            && let Some(task) = &w.get_ref().task
        {
            let name = task.get_ref();
            let err = out.tasks.iter().find(|r| &r.name == name).map(|r| norm(&r.error));
            let line = self.scenario.source.line_col(w.span().start).0;
            ctx += &format!(
                "; timeline step {} ({}:{line}) was waiting for task `{name}` error below {}{}",
                self.step_idx + 1,
                self.scenario.source.path.display(),
                w.get_ref().error_below.unwrap_or(0.0),
                err.map(|e| format!(" (error {e:.4})")).unwrap_or_default()
            );
        }
        if !worst.is_empty() {
            let min_prio = worst.iter().map(|w| w.1).max();
            let parts: Vec<String> = worst
                .iter()
                .filter(|w| Some(w.1) != min_prio || worst.len() == 1)
                .map(|(n, p, sl)| format!("`{n}` (level {p}) slack {sl:.4}"))
                .collect();
            if !parts.is_empty() {
                ctx += &format!("; infeasible: {}", parts.join(", "));
            }
        }
        self.summary.infeasible = worst;
        ctx
    }

    fn fail(&mut self, msg: String) -> Result<(), ScenarioError> {
        self.summary.failure = Some(msg.clone());
        self.ended = true;
        self.event(cap::EventKind::Error, "failure", &msg)
    }

    fn fire(&mut self, st: &StepSpec) -> Result<(), ScenarioError> {
        if let Some(p) = &st.phase {
            self.event(cap::EventKind::Phase, p, "")?;
        }
        let sc = self.scenario.clone();
        for r in &st.remove_task {
            self.ctrl.remove_task(r.get_ref())?;
            self.gaze_lines.retain(|g| &g.task != r.get_ref());
            self.event(cap::EventKind::TaskRemoved, r.get_ref(), "")?;
        }
        for t in &st.add_task {
            push(&sc, &self.model.clone(), &mut self.data, &mut self.ctrl, &self.q.clone(), t, self.t)?;
            if t.kind.get_ref() == "gaze"
                && let (Some(p), Some(d)) = (t.point, t.duration)
            {
                let cam = t.frame.as_ref().map(|f| f.get_ref().clone()).unwrap_or_default();
                self.start_gaze_line(t.name.get_ref(), &cam, Vector3::from(p), d)?;
            }
            self.event(cap::EventKind::TaskAdded, t.name.get_ref(), t.kind.get_ref())?;
        }
        for tg in &st.set_target {
            self.set_target(&sc, tg)?;
        }
        for c in &st.remove_contact {
            let spec = sc.spec.contacts.iter().find(|x| x.name.get_ref() == c.get_ref()).cloned();
            let ramp = spec.map(|s| s.ramp).unwrap_or(0.1);
            self.ctrl.remove_contact(c.get_ref(), ramp, self.t)?;
            self.event(cap::EventKind::ContactRemoved, c.get_ref(), &format!("ramp {ramp} s"))?;
        }
        for c in &st.add_contact {
            let spec = sc.spec.contacts.iter().find(|x| x.name.get_ref() == c.get_ref()).cloned();
            if let Some(spec) = spec {
                let ct = build::contact(&sc, &self.model, &spec)?;
                self.ctrl.add_contact(ct, spec.ramp, self.t)?;
                self.event(cap::EventKind::ContactAdded, c.get_ref(), &format!("ramp {} s", spec.ramp))?;
            }
        }
        if st.stop {
            self.ended = true;
            self.event(cap::EventKind::End, "stop", "timeline stop")?;
        }
        Ok(())
    }

    fn set_target(&mut self, sc: &Scenario, tg: &crate::spec::TargetSpec) -> Result<(), ScenarioError> {
        let name = tg.task.get_ref().clone();
        let model = self.model.clone();
        osid_rbd::forward_kinematics(&model, &mut self.data, &self.q)?;
        osid_rbd::update_frame_placements(&model, &mut self.data);
        self.gaze_lines.retain(|g| g.task != name);
        let duration = tg.duration.as_ref().map(|d| *d.get_ref());
        let now = self.t;
        let mut gaze_line: Option<(String, Vector3<f64>, f64)> = None;
        let task = self.ctrl.task_mut(&name)?;
        let any = task.as_any_mut().ok_or_else(|| sc.err_at(&tg.task, format!("task `{name}` has no settable target")))?;
        use osid_tasks::tasks::*;
        if duration.is_some() && any.downcast_mut::<Se3>().is_none() && any.downcast_mut::<Gaze>().is_none() && any.downcast_mut::<Com>().is_none() {
            return Err(sc.err_at(&tg.task, format!("set_target: `duration` applies to se3, gaze and com tasks, not to `{name}`")));
        }
        if let Some(se3) = any.downcast_mut::<Se3>() {
            let f = model.frame_id(se3.frame())?;
            let omf = osid_rbd::frame_placement(&model, &self.data, f);
            let cur = se3.target();
            let pos = match (tg.position, tg.offset) {
                (Some(p), _) => Vector3::from(p),
                (None, Some(o)) => omf.translation + Vector3::from(o),
                _ => cur.translation,
            };
            let rot = tg.rpy.map(build::rpy_matrix).unwrap_or(cur.rotation);
            let goal = osid_rbd::SE3::new(rot, pos);
            se3.set_target(goal);
            if let Some(d) = duration {
                se3.reference = build::min_jerk_pose(omf, goal, now, d);
            }
        } else if let Some(g) = any.downcast_mut::<Gaze>() {
            if let Some(p) = tg.point {
                match duration {
                    Some(d) => gaze_line = Some((g.camera_frame().to_string(), Vector3::from(p), d)),
                    None => g.set_target_point(Vector3::from(p)),
                }
            } else if let Some(f) = &tg.follow {
                let gains = g.gains;
                let cam = g.camera_frame().to_string();
                *g = Gaze::following(&name, &cam, f.get_ref(), gains);
                g.check(&model)?;
            }
        } else if let Some(c) = any.downcast_mut::<Com>() {
            let c0 = osid_rbd::center_of_mass(&model, &mut self.data, &self.q, None, None)?;
            let p = match (tg.position, tg.offset) {
                (Some(p), _) => Vector3::from(p),
                (None, Some(o)) => c0 + Vector3::from(o),
                _ => c0,
            };
            match duration {
                Some(d) => c.reference = build::min_jerk_point(c0, p, now, d),
                None => c.set_target(p),
            }
        } else {
            return Err(sc.err_at(&tg.task, format!("task `{name}` has no settable target")));
        }
        if let Some((cam, p, d)) = gaze_line {
            self.start_gaze_line(&name, &cam, p, d)?;
        }
        self.event(cap::EventKind::Phase, &format!("target {name}"), "")
    }

    /// Starts turning gaze `task` towards `to`: the target point starts on the optical axis (at
    /// the distance of `to`), so the image error starts at zero, and its viewing direction from
    /// the camera's current position turns along the great circle to the direction of `to`
    /// (minimum-jerk in time, at a constant distance), so it never passes behind the camera.
    fn start_gaze_line(&mut self, task: &str, camera: &str, to: Vector3<f64>, d: f64) -> Result<(), ScenarioError> {
        let model = self.model.clone();
        osid_rbd::forward_kinematics(&model, &mut self.data, &self.q)?;
        let cam = osid_rbd::frame_placement(&model, &self.data, model.frame_id(camera)?);
        let axis = cam.rotation.column(2).into_owned();
        let rel = to - cam.translation;
        let dist = rel.norm().max(0.05);
        let dir = rel / dist;
        // Rotation vector turning `axis` onto `dir` (an arbitrary perpendicular for opposite ones).
        let c = axis.cross(&dir);
        let ang = c.norm().atan2(axis.dot(&dir));
        let turn = if c.norm() > 1e-9 {
            c / c.norm() * ang
        } else if ang > 1.0 {
            let p = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            p.cross(&axis).normalize() * ang
        } else {
            Vector3::zeros()
        };
        self.gaze_lines.retain(|g| g.task != task);
        self.gaze_lines.push(GazeLine { task: task.into(), eye: cam.translation, axis, turn, dist, t0: self.t, d });
        self.update_gaze_lines()
    }

    /// Moves the gaze targets along their lines (before the solve of each tick).
    fn update_gaze_lines(&mut self) -> Result<(), ScenarioError> {
        let t = self.t;
        for g in &self.gaze_lines {
            let (s, _, _) = osid_tasks::min_jerk(t, g.t0, g.d);
            let p = g.eye + osid_rbd::spatial::exp3(&(g.turn * s)) * g.axis * g.dist;
            let task = self.ctrl.task_mut(&g.task)?;
            if let Some(gz) = task.as_any_mut().and_then(|a| a.downcast_mut::<osid_tasks::tasks::Gaze>()) {
                gz.set_target_point(p);
            }
        }
        self.gaze_lines.retain(|g| t < g.t0 + g.d);
        Ok(())
    }

    /// After the plant stepped: metrics, summary accumulators, log frame.
    fn observe(&mut self) -> Result<(), ScenarioError> {
        self.refresh_touching();
        self.unplanned_contacts();
        let model = self.model.clone();
        let out = self.ctrl.output();
        // The state the controller saw this tick (its data holds FK at that state).
        let cdata = self.ctrl.data();
        let base_h = if model.has_free_flyer { self.q[2] } else { 0.0 };
        let s = &mut self.summary;
        s.ticks = self.tick + 1;
        s.t_end = self.t + self.dt;
        s.min_base_height = s.min_base_height.min(base_h);
        s.max_iterations = s.max_iterations.max(out.iterations);
        s.iteration_limit_ticks += matches!(out.status, Some(SolveStatus::IterationLimit)) as usize;
        for c in &out.contacts {
            for &fnrm in &c.normal_forces {
                s.min_normal_force = s.min_normal_force.min(fnrm);
            }
            let fz: f64 = c.normal_forces.iter().sum();
            match self.last_fz.get_mut(&c.name) {
                Some(prev) => {
                    let jump = (fz - *prev).abs();
                    if jump > s.max_force_jump {
                        s.max_force_jump = jump;
                        s.force_jump_at = Some((c.name.clone(), self.t));
                    }
                    *prev = fz;
                }
                None => {
                    // A contact added by the timeline starts from zero force; the initial
                    // contacts at tick 0 do not jump.
                    if self.tick > 0 && fz.abs() > s.max_force_jump {
                        s.max_force_jump = fz.abs();
                        s.force_jump_at = Some((c.name.clone(), self.t));
                    }
                    self.last_fz.insert(c.name.clone(), fz);
                }
            }
        }
        // A contact that left the set drops to zero force.
        for (k, prev) in &self.last_fz {
            if !out.contacts.iter().any(|c| &c.name == k) && prev.abs() > s.max_force_jump {
                s.max_force_jump = prev.abs();
                s.force_jump_at = Some((k.clone(), self.t));
            }
        }
        self.last_fz.retain(|k, _| out.contacts.iter().any(|c| &c.name == k));
        let mut limit_events: [(usize, i8); 8] = [(0, 0); 8];
        let mut n_limit_events = 0;
        for (k, &(iq, _, cont)) in self.actuated.iter().enumerate() {
            if cont {
                continue;
            }
            let (lo, hi) = (model.lower_position_limit[iq], model.upper_position_limit[iq]);
            let x = self.q[iq];
            s.max_limit_violation = s.max_limit_violation.max(lo - x).max(x - hi);
            // A joint "at its limit" is within 1 mrad of it; an event marks each arrival.
            let band = 1e-3;
            let state = if x <= lo + band { -1 } else if x >= hi - band { 1 } else { 0 };
            if state != 0 && state != self.at_limit[k] && n_limit_events < limit_events.len() {
                limit_events[n_limit_events] = (k, state);
                n_limit_events += 1;
            }
            self.at_limit[k] = state;
        }
        for (n, f, p0) in &self.slip_frames {
            let p = osid_rbd::frame_placement(&model, cdata, *f).translation;
            let d = ((p.x - p0.x).powi(2) + (p.y - p0.y).powi(2)).sqrt();
            let e = s.max_slip.entry(n.clone()).or_insert(0.0);
            *e = e.max(d);
        }
        for (n, f) in self.always_frames.clone() {
            if self.frame_fz(f) < 1.0 {
                *self.in_contact_everywhere.entry(n).or_insert(0) += 1;
            }
        }
        if self.share_rows > 0 {
            let n = self.share_contacts.len();
            let row = self.share_next;
            for k in 0..n {
                self.share_ring[row * n + k] = self.frame_fz(self.share_contacts[k].1);
            }
            self.share_next = (row + 1) % self.share_rows;
            self.share_filled = (self.share_filled + 1).min(self.share_rows);
        }
        if let Some((names, margin)) = &self.support_contacts {
            self.support_pts.clear();
            for c in out.contacts.iter().filter(|c| names.is_empty() || names.contains(&c.name)) {
                self.support_pts.extend(c.points.iter().copied());
            }
            metrics::support_polygon_into(self.support_pts.iter(), &mut self.support_poly);
            let com = cdata.com[0];
            let mut m = metrics::signed_margin(&self.support_poly, [com.x, com.y]);
            if m.is_nan() {
                m = f64::NEG_INFINITY; // a non-finite state is not "inside"
            }
            let s = &mut self.summary;
            s.min_com_support_margin = Some(s.min_com_support_margin.map_or(m, |x| x.min(m)));
            if m < *margin && s.com_left_support_at.is_none() {
                s.com_left_support_at = Some(self.t);
            }
        }
        // Fall: base below half its initial height.
        let fell = model.has_free_flyer && base_h < 0.5 * self.base_height0 && !self.ended;
        // A state that has left any physical range (after a fall, an impact the controller
        // fights, or a diverging plant) ends the run at once, before it reaches 1e30.
        let vmax = self.v.iter().fold(0.0f64, |m, x| if x.is_finite() { m.max(x.abs()) } else { f64::INFINITY });
        let diverged = !fell && !self.ended && vmax > 100.0;
        let com = cdata.com[0];
        if let Some(h) = &mut self.history {
            let k = h.t.len();
            h.t.push(self.t);
            h.q.push(self.q.clone());
            h.v.push(self.v.clone());
            h.tau.push(self.tau.clone());
            h.com.push([com.x, com.y, com.z]);
            h.base_height.push(base_h);
            h.total_us.push(out.timings.total_us);
            for r in &out.tasks {
                h.task_error.entry(r.name.clone()).or_insert_with(|| vec![f64::NAN; k]).push(norm(&r.error));
            }
            for c in &out.contacts {
                h.contact_fz.entry(c.name.clone()).or_insert_with(|| vec![f64::NAN; k]).push(c.force.z);
            }
            for v in h.task_error.values_mut().chain(h.contact_fz.values_mut()) {
                if v.len() < k + 1 {
                    v.push(f64::NAN);
                }
            }
        }
        if let Some(rec) = &mut self.recorder {
            let mut fr = rec.frame();
            fill_frame(&mut fr, &model, cdata, out, &self.q, &self.v, &self.tau, &self.actuated, &self.body_frames, self.t, self.mass);
            for c in self.plant.contacts().unwrap_or(&[]) {
                fr.push_sim_contact(&model.names[c.joint], c.point.into(), c.normal.into(), c.force.into());
            }
            fr.zmp = metrics::zmp(&fr.sim_contacts).or_else(|| metrics::zmp_from_controller(&out.contacts));
            if !rec.submit(fr)? {
                self.summary.dropped_frames += 1;
            }
        }
        for &(k, state) in &limit_events[..n_limit_events] {
            let (iq, _, _) = self.actuated[k];
            let j = model.idx_q.iter().position(|&x| x == iq).unwrap_or(0);
            let name = model.names[j].clone();
            self.event(cap::EventKind::Limit, &name, if state < 0 { "lower" } else { "upper" })?;
        }
        if fell {
            let mut msg = format!("the robot fell: base height {base_h:.3} m at t = {:.3} s", self.t);
            msg += &self.fall_context();
            self.fail(msg)?;
        } else if diverged {
            let mut msg = format!("the motion diverged: a joint or base velocity reached {vmax:.3e} (> 100 rad/s or m/s) at t = {:.3} s, base height {base_h:.3} m", self.t);
            msg += &self.fall_context();
            self.fail(msg)?;
        }
        Ok(())
    }

    /// Tracks the largest simulator force on a body that is no declared contact's body.
    fn unplanned_contacts(&mut self) {
        self.body_force.clear();
        let add = |j: usize, f: Vector3<f64>, declared: &[usize], acc: &mut Vec<(usize, Vector3<f64>)>| {
            if declared.contains(&j) {
                return;
            }
            match acc.iter_mut().find(|(k, _)| *k == j) {
                Some((_, s)) => *s += f,
                None => acc.push((j, f)),
            }
        };
        for c in self.plant.contacts().unwrap_or(&[]) {
            add(c.joint, c.force, &self.declared_joints, &mut self.body_force);
        }
        for (j, f) in &self.body_force {
            let n = f.norm();
            let n = if n.is_finite() { n } else { f64::INFINITY };
            if n > self.summary.max_unplanned_force {
                self.summary.max_unplanned_force = n;
                self.summary.unplanned_contact = Some((self.model.names[*j].clone(), self.t));
            }
        }
    }

    /// Ends the run: final checks, closes the log.
    pub fn finish(mut self) -> Result<RunSummary, ScenarioError> {
        self.observe_pending()?;
        let out = self.ctrl.output().clone();
        for r in &out.tasks {
            if !r.error.is_empty() {
                self.summary.final_task_error.insert(r.name.clone(), norm(&r.error));
            }
        }
        for (n, f) in self.contact_frames.clone() {
            let fz = self.frame_fz(f);
            if fz.abs() > 1e-9 {
                self.summary.final_contact_fz.insert(n, fz);
            }
        }
        for c in &out.contacts {
            self.summary.final_controller_fz.insert(c.name.clone(), c.force.z);
        }
        if self.share_filled > 0 {
            let n = self.share_contacts.len();
            let w = self.model.total_mass() * self.model.gravity.linear.z.abs();
            for k in 0..n {
                let mut sum = 0.0;
                for r in 0..self.share_filled {
                    sum += self.share_ring[r * n + k];
                }
                self.summary.load_share.insert(self.share_contacts[k].0.clone(), sum / self.share_filled as f64 / w);
            }
        }
        if !self.final_frames.is_empty() {
            let model = self.model.clone();
            osid_rbd::forward_kinematics(&model, &mut self.data, &self.q)?;
            for (f, id) in self.final_frames.clone() {
                let p = osid_rbd::frame_placement(&model, &self.data, id).translation;
                self.summary.final_frames.insert(f.frame.get_ref().clone(), ([p.x, p.y, p.z], self.frame_fz(id)));
            }
        }
        let mut tt = self.timings.clone();
        tt.sort_by(|a, b| a.total_cmp(b));
        if !tt.is_empty() {
            self.summary.median_us = tt[tt.len() / 2];
            self.summary.p99_us = tt[(tt.len() * 99 / 100).min(tt.len() - 1)];
            self.summary.max_us = tt[tt.len() - 1];
        }
        if !self.summary.min_normal_force.is_finite() {
            self.summary.min_normal_force = 0.0;
        }
        self.checks();
        let detail = if self.summary.passed() { "passed".to_string() } else { "failed".to_string() };
        self.event(cap::EventKind::End, "end", &detail)?;
        if let Some(rec) = self.recorder.take() {
            self.summary.log = Some(rec.finish()?);
        }
        Ok(self.summary)
    }

    fn checks(&mut self) {
        let c = self.scenario.spec.checks.clone();
        let s = &mut self.summary;
        for (task, eps) in &c.final_task_error {
            let e = s.final_task_error.get(task).copied();
            s.checks.push(CheckResult {
                name: format!("final error of {task}"),
                passed: e.is_some_and(|e| e <= *eps),
                detail: match e {
                    Some(e) => format!("{e:.3e} (≤ {eps})"),
                    None => "task absent at the end".into(),
                },
            });
        }
        if let Some(h) = c.min_base_height {
            s.checks.push(CheckResult {
                name: "did not fall".into(),
                passed: s.min_base_height >= h,
                detail: format!("min base height {:.4} m (≥ {h})", s.min_base_height),
            });
        }
        for (n, missed) in &self.in_contact_everywhere {
            s.checks.push(CheckResult {
                name: format!("{n} always in contact"),
                passed: *missed == 0,
                detail: format!("{missed} ticks without contact"),
            });
        }
        if let Some(m) = c.max_slip {
            for (n, d) in &s.max_slip {
                s.checks.push(CheckResult { name: format!("slip of {n}"), passed: *d <= m, detail: format!("{:.2} mm (≤ {} mm)", d * 1e3, m * 1e3) });
            }
        }
        if c.timeline_completed {
            s.checks.push(CheckResult {
                name: "timeline completed".into(),
                passed: s.steps_fired == s.steps_total,
                detail: format!("{}/{} steps", s.steps_fired, s.steps_total),
            });
        }
        if c.joint_limits {
            s.checks.push(CheckResult {
                name: "joint limits respected".into(),
                passed: s.max_limit_violation <= 1e-6,
                detail: format!("max violation {:.2e} rad", s.max_limit_violation.max(0.0)),
            });
        }
        for (f, _) in &self.final_frames {
            let name = f.frame.get_ref();
            let Some((p, fz)) = s.final_frames.get(name).copied() else { continue };
            let (z, tol) = (*f.z.get_ref(), *f.tol.get_ref());
            let mut ok = (p[2] - z).abs() <= tol;
            let mut detail = format!("z = {:.4} m, {:+.1} mm from {z} (tol {:.0} mm)", p[2], (p[2] - z) * 1e3, tol * 1e3);
            if let (Some(lo), Some(hi)) = (f.xy_lo, f.xy_hi) {
                let inside = p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1];
                ok &= inside;
                detail += &format!(", (x, y) = ({:.3}, {:.3}) {} [{lo:?}, {hi:?}]", p[0], p[1], if inside { "in" } else { "NOT in" });
            }
            if let Some(mf) = &f.min_force {
                ok &= fz >= *mf.get_ref();
                detail += &format!(", contact force {fz:.1} N (≥ {})", mf.get_ref());
            }
            s.checks.push(CheckResult { name: format!("{name} at the end"), passed: ok, detail });
        }
        if let Some(ls) = &c.load_sharing {
            let ls = ls.get_ref();
            // A share above 1.5 m·g is no static sharing (a diverged or impacting run).
            let carrying = s.load_share.values().filter(|v| **v >= ls.min_share && **v <= 1.5).count();
            let parts: Vec<_> = s.load_share.iter().map(|(k, v)| format!("{k} {:.1} %", v * 100.0)).collect();
            s.checks.push(CheckResult {
                name: "weight shared at the end".into(),
                passed: carrying >= ls.min_contacts,
                detail: format!("{carrying} contacts carry ≥ {:.0} % (need {}): {}", ls.min_share * 100.0, ls.min_contacts, parts.join(", ")),
            });
        }
        if let Some(f) = &c.max_unplanned_force {
            let lim = *f.get_ref();
            s.checks.push(CheckResult {
                name: "no unplanned contact".into(),
                passed: s.max_unplanned_force <= lim,
                detail: match &s.unplanned_contact {
                    Some((b, t)) => format!("max {:.1} N on {b} at t = {t:.3} s (≤ {lim} N)", s.max_unplanned_force),
                    None => format!("none (≤ {lim} N)"),
                },
            });
        }
        if let Some(f) = &c.max_force_jump {
            let lim = *f.get_ref();
            s.checks.push(CheckResult {
                name: "no contact force jump".into(),
                passed: s.max_force_jump <= lim,
                detail: match &s.force_jump_at {
                    Some((n, t)) => format!("max {:.2} N/tick on {n} at t = {t:.3} s (≤ {lim} N)", s.max_force_jump),
                    None => format!("none (≤ {lim} N)"),
                },
            });
        }
        if let Some(cs) = &c.com_in_support {
            let margin = cs.get_ref().margin;
            let m = s.min_com_support_margin.unwrap_or(f64::NEG_INFINITY);
            s.checks.push(CheckResult {
                name: "CoM in the support polygon".into(),
                passed: m >= margin,
                detail: match s.com_left_support_at {
                    Some(t) => format!("min margin {:.1} mm (≥ {:.1} mm), lost at t = {t:.3} s", m * 1e3, margin * 1e3),
                    None => format!("min margin {:.1} mm (≥ {:.1} mm)", m * 1e3, margin * 1e3),
                },
            });
        }
        s.checks.push(CheckResult {
            name: "normal forces ≥ 0".into(),
            passed: s.min_normal_force >= -1e-9,
            detail: format!("min {:.3e} N", s.min_normal_force),
        });
    }
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|a| a * a).sum::<f64>().sqrt()
}

fn push(sc: &Scenario, model: &Model, data: &mut osid_rbd::Data, ctrl: &mut Controller, q: &[f64], t: &TaskSpec, now: f64) -> Result<(), ScenarioError> {
    let task = build::task(sc, model, data, q, t, now)?;
    ctrl.push_task(task, t.level).map_err(|e| sc.err_at(&t.name, format!("{e}")))
}

#[allow(clippy::too_many_arguments)]
fn fill_frame(
    fr: &mut cap::TickFrame,
    model: &Model,
    data: &osid_rbd::Data,
    out: &osid_tasks::ControlOutput,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    actuated: &[(usize, usize, bool)],
    body_frames: &[usize],
    t: f64,
    mass: f64,
) {
    let _ = mass;
    fr.t = t;
    fr.q.extend_from_slice(q);
    fr.v.extend_from_slice(v);
    for (k, &(iq, iv, cont)) in actuated.iter().enumerate() {
        fr.joint_position.push(if cont { q[iq + 1].atan2(q[iq]) } else { q[iq] });
        fr.joint_velocity.push(v[iv]);
        fr.joint_effort.push(tau.get(k).copied().unwrap_or(0.0));
    }
    for &f in body_frames {
        let m = osid_rbd::frame_placement(model, data, f);
        fr.link_poses.push(pose(&m));
    }
    fr.base_height = if model.has_free_flyer { q[2] } else { 0.0 };
    let com = data.com[0];
    fr.com = com.into();
    fr.com_vel = data.vcom.into();
    fr.cp = metrics::capture_point(&com, &data.vcom, model.gravity.linear.z.abs());
    for c in &out.contacts {
        let r = fr.push_contact(&c.name);
        r.points.extend(c.points.iter().map(|p| <[f64; 3]>::from(*p)));
        r.forces.extend(c.forces.iter().map(|p| <[f64; 3]>::from(*p)));
        r.normal_forces.extend_from_slice(&c.normal_forces);
        r.force = c.force.into();
        r.moment = c.moment.into();
        r.cap = c.cap;
    }
    metrics::support_polygon_into(out.contacts.iter().flat_map(|c| c.points.iter()), &mut fr.support_polygon);
    let mut active = 0;
    for r in &out.tasks {
        fr.push_task(&r.name, r.priority, &r.error, r.slack_norm, r.active_rows);
        active += r.active_rows;
    }
    // Levels: tasks sorted by priority in the report; one record per distinct priority.
    let mut k = 0;
    while k < out.tasks.len() {
        let p = out.tasks[k].priority;
        let mut e = k;
        let mut s2 = 0.0;
        while e < out.tasks.len() && out.tasks[e].priority == p {
            s2 += out.tasks[e].slack_norm * out.tasks[e].slack_norm;
            e += 1;
        }
        fr.push_level(p, s2.sqrt(), out.tasks[k..e].iter().map(|t| t.name.as_str()));
        k = e;
    }
    fr.set_status(match &out.status {
        Some(SolveStatus::Optimal) => "optimal",
        Some(SolveStatus::Infeasible(_)) => "infeasible",
        Some(SolveStatus::IterationLimit) => "iteration_limit",
        None => "none",
    });
    fr.iterations = out.iterations;
    fr.n_variables = out.n_variables;
    fr.active_inequalities = active;
    fr.contact_slack = out.contact_slack;
    fr.timings = cap::Timings {
        rbd_us: out.timings.rbd_us,
        formulation_us: out.timings.formulation_us,
        solve_us: out.timings.solve_us,
        total_us: out.timings.total_us,
    };
}

pub(crate) fn pose(m: &osid_rbd::SE3) -> cap::Pose {
    let r = nalgebra::Rotation3::from_matrix_unchecked(m.rotation);
    let uq = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
    cap::Pose { translation: m.translation.into(), rotation: [uq.i, uq.j, uq.k, uq.w] }
}

/// The static description of a run for the log: joints, links, geometry, environment.
pub fn layout(sc: &Scenario, model: &Model, scene: &Scene, body_frames: &[usize], dt: f64) -> cap::RunLayout {
    let mut joints = vec![];
    for j in 1..model.njoints {
        if (model.has_free_flyer && j == 1) || model.nvs[j] != 1 {
            continue;
        }
        let iq = model.idx_q[j];
        let iv = model.idx_v[j];
        let cont = model.nqs[j] == 2;
        joints.push(cap::JointLimits {
            name: model.names[j].clone(),
            lower: if cont { -std::f64::consts::PI } else { model.lower_position_limit[iq] },
            upper: if cont { std::f64::consts::PI } else { model.upper_position_limit[iq] },
            velocity: model.velocity_limit[iv],
            effort: model.effort_limit[iv],
        });
    }
    let links: Vec<String> = body_frames.iter().map(|&f| model.frames[f].name.clone()).collect();
    let mut robot_geometry = vec![];
    let has_collision = model.geometries.iter().any(|g| g.role == osid_rbd::GeometryRole::Collision);
    for g in &model.geometries {
        if has_collision && g.role != osid_rbd::GeometryRole::Collision {
            continue;
        }
        let Ok(lf) = model.frame_id(&g.link) else { continue };
        let link_m_geom = model.frames[lf].placement.inverse() * g.placement;
        let shape = match &g.shape {
            Shape::Box { size } => cap::Shape::Box { size: (*size).into() },
            Shape::Sphere { radius } => cap::Shape::Sphere { radius: *radius },
            Shape::Cylinder { radius, length } => cap::Shape::Cylinder { radius: *radius, length: *length },
            Shape::Capsule { radius, length } => cap::Shape::Capsule { radius: *radius, length: *length },
            Shape::Mesh { uri, path, scale } => {
                let url = path.as_ref().map(|p| format!("file://{}", p.display())).unwrap_or_else(|| uri.clone());
                cap::Shape::Mesh { url, scale: (*scale).into() }
            }
        };
        let c = g.rgba.unwrap_or([0.7, 0.7, 0.75, 1.0]);
        robot_geometry.push(cap::Geometry {
            frame: g.link.clone(),
            name: g.name.clone(),
            shape,
            pose: pose(&link_m_geom),
            color: [c[0] as f32, c[1] as f32, c[2] as f32, c[3] as f32],
        });
    }
    let mut environment = vec![];
    for o in &scene.objects {
        let (shape, pose_) = match &o.shape {
            EnvShape::Plane { normal, offset } => {
                let z = Vector3::z();
                let n = normal.normalize();
                let rot = nalgebra::Rotation3::rotation_between(&z, &n).unwrap_or_else(nalgebra::Rotation3::identity);
                (cap::Shape::Plane { half_extent: 3.0 }, osid_rbd::SE3::new(rot.into_inner(), n * *offset))
            }
            EnvShape::Box { size } => (cap::Shape::Box { size: (*size).into() }, o.pose),
            EnvShape::Sphere { radius } => (cap::Shape::Sphere { radius: *radius }, o.pose),
            EnvShape::Heightfield { heights, size } => (metrics::heightfield_triangles(heights, *size), o.pose),
            EnvShape::TriMesh { vertices, triangles } => (
                cap::Shape::Triangles { vertices: vertices.iter().map(|v| (*v).into()).collect(), triangles: triangles.clone() },
                o.pose,
            ),
            EnvShape::Convex { points } => (metrics::convex_triangles(points), o.pose),
        };
        environment.push(cap::Geometry { frame: "world".into(), name: o.name.clone(), shape, pose: pose(&pose_), color: [0.55, 0.45, 0.35, 1.0] });
    }
    cap::RunLayout {
        robot: model.name.clone(),
        scene: scene.name.clone(),
        nq: model.nq,
        nv: model.nv,
        mass: model.total_mass(),
        dt,
        joints,
        links,
        contact_frames: sc.spec.contacts.iter().map(|c| c.frame.get_ref().clone()).collect(),
        robot_geometry,
        environment,
        force_scale: 1.0 / 500.0,
        extra: serde_json::json!({
            "contacts": sc.spec.contacts.iter().map(|c| {
                let body = model.frame_id(c.frame.get_ref()).map(|f| model.names[model.frames[f].parent_joint].clone()).unwrap_or_default();
                serde_json::json!({ "name": c.name.get_ref(), "frame": c.frame.get_ref(), "body": body })
            }).collect::<Vec<_>>(),
            "scenario": sc.name(),
            "description": sc.spec.description,
            "formulation": sc.spec.controller.formulation.get_ref(),
            "backend": sc.spec.sim.backend.get_ref(),
            "mode": sc.spec.sim.mode.get_ref(),
        }),
    }
}

/// The tasks of the levels the last solve left infeasible: (task, level, slack norm).
fn infeasible_tasks(out: &osid_tasks::ControlOutput) -> Vec<(String, i32, f64)> {
    match &out.status {
        Some(SolveStatus::Infeasible(levels)) => {
            levels.iter().flat_map(|(p, names, slack)| names.iter().map(move |n| (n.clone(), *p, *slack))).collect()
        }
        _ => vec![],
    }
}

/// The plant the scenario's `[sim]` (or the options' overrides) names, at the initial state.
fn make_plant(sc: &Scenario, options: &SessionOptions, model: &Model, scene: &Scene, q0: &[f64]) -> Result<Box<dyn Plant>, ScenarioError> {
    let dt = *sc.spec.dt.get_ref();
    let substeps = sc.spec.sim.substeps.max(1);
    let backend = options.backend.clone().unwrap_or_else(|| sc.spec.sim.backend.get_ref().clone());
    let mode = options.mode.clone().unwrap_or_else(|| sc.spec.sim.mode.get_ref().clone());
    let v0 = vec![0.0; model.nv];
    Ok(match (mode.as_str(), backend.as_str()) {
        (_, "external") => Box::new(ExternalPlant::new(q0, &v0, model.n_actuated())),
        ("kinematic", _) => Box::new(KinematicPlant::new(Arc::new(model.clone()), dt, q0, &v0)),
        ("torque", "native") => {
            let mut sim = Simulator::new(model.clone(), scene, SimOptions { dt, substeps, ..Default::default() })?;
            sim.set_state(q0, &v0)?;
            Box::new(NativePlant::new(sim))
        }
        ("torque", "rapier") => {
            let mut sim = RapierSim::new(model.clone(), scene, RapierOptions { dt, substeps, ..Default::default() })?;
            sim.set_state(q0, &v0)?;
            Box::new(RapierPlant::new(sim))
        }
        (m, b) => return Err(ScenarioError::Other(format!("unsupported plant: mode `{m}`, backend `{b}`"))),
    })
}
