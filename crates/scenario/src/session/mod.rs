//! The closed loop: each tick reads the state from the plant (the native simulator, rapier, or
//! the kinematic double integrator), advances the timeline, solves the controller, applies the
//! torques (or integrates q̈), and hands a frame to the MCAP recorder (writer thread). The
//! scenario's checks are [`crate::checks::Monitor`]s observing each tick.
mod imitation;
mod log;
mod stepping;
pub(crate) mod pushes;
mod summary;
mod timeline;
mod walk;

pub use log::layout;
pub use pushes::PushSpec;
pub use summary::{CheckResult, History, Progress, RunSummary};

use crate::build;
use crate::choice;
use crate::checks::{self, Monitor, RunEnd, TickView, Touching};
use crate::error::ScenarioError;
use crate::plant::{Command, ExternalPlant, Plant};
use crate::spec::{Scenario, TaskEntry};
use osid_capture as cap;
use osid_rbd::{FrameKind, Model};
use osid_tasks::{Controller, ControllerOptions, SolveStatus};
use std::path::PathBuf;
use std::sync::Arc;

/// Options of a run that are not part of the scenario file.
#[derive(Clone, Debug, Default)]
pub struct SessionOptions {
    /// MCAP output; `None` = no log.
    pub out: Option<PathBuf>,
    /// Overwrite an existing output file.
    pub force: bool,
    /// Override the scenario's backend (`native`, `rapier`, `external`) or mode (`torque`,
    /// `kinematic`); parsed by [`crate::choice`], an unknown name is an error.
    pub backend: Option<String>,
    pub mode: Option<String>,
    /// Override the duration (s), e.g. for CI-sized runs.
    pub duration: Option<f64>,
    /// Override the formulation (`reduced`, `full`, `reduced_explicit_force`).
    pub formulation: Option<String>,
    /// Keep per-tick arrays in memory ([`Session::history`]).
    pub keep_history: bool,
    /// Override `[scene] seed` (reseeds the scene's random generators).
    pub seed: Option<u64>,
    /// Log every topic at every tick with numbers in full ([`cap::RecorderOptions::exact`]);
    /// default: the 3D topics at 100 Hz, plot numbers with 6 significant digits.
    pub exact_log: bool,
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
    summary: RunSummary,
    timings: Vec<f64>,
    /// The declared contacts: (frame name, frame id), for the final sensed forces.
    contact_frames: Vec<(String, usize)>,
    monitors: Vec<Box<dyn Monitor>>,
    history: Option<History>,
    ended: bool,
    base_height0: f64,
    /// Vertical force by body (sensed, or the controller's for a plant that senses none), for
    /// `when = { contact = ... }` and the monitors.
    touching: Touching,
    /// Per actuated joint: −1 at its lower limit, +1 at its upper, 0 inside (for `limit` events).
    at_limit: Vec<i8>,
    /// The walking stack of a `[walking]` scenario.
    walking: Option<crate::walk::WalkingStack>,
    /// The capture-point stepping of a `[stepping]` scenario.
    stepping: Option<crate::stepping::SteppingStack>,
    /// The scenario's `[[pushes]]`.
    pushes: pushes::Pushes,
    /// The dynamic retargeting of an `[imitation]` scenario.
    imitation: Option<crate::imitation::ImitationStack>,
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

    /// Model, controller with the initial contacts and tasks, plant, monitors, log.
    fn build(mut sc: Scenario, options: SessionOptions, plant: Option<Box<dyn Plant>>) -> Result<Session, ScenarioError> {
        if options.seed.is_some() {
            sc.spec.scene.seed = options.seed;
        }
        let mut model = build::load_model(&sc)?;
        crate::walk::add_corner_frames(&sc, &mut model)?;
        let scene = build::load_scene(&sc)?;
        let q0 = build::initial_q(&sc, &model)?;
        let dt = *sc.spec.dt.get_ref();
        let duration = options.duration.unwrap_or(*sc.spec.duration.get_ref());
        let amodel = Arc::new(model.clone());
        let mut data = model.create_data();
        let mut ctrl = controller(&sc, &options, &amodel, &q0)?;
        let mut imitation = crate::imitation::ImitationStack::new(&sc, &amodel, &q0, &mut ctrl)?;
        crate::imitation::walk_from_recording(&mut sc, imitation.as_mut(), duration)?;
        let walking = walk::stack(&sc, &model, &mut data, &q0, &mut ctrl)?;
        let stepping = crate::stepping::SteppingStack::new(&sc, &model, &mut ctrl, &q0)?;
        check_timeline_frames(&sc, &model, &q0)?;
        let mut plant = match plant {
            Some(p) => p,
            None => crate::plant::make(&sc, &options, &model, &scene, &q0)?,
        };
        pushes::check_plant(&sc, plant.as_mut())?;
        let pushes = pushes::Pushes::new(&sc, &model, dt)?;
        let body_frames: Vec<usize> =
            model.frames.iter().enumerate().filter(|(_, f)| f.kind == FrameKind::Body).map(|(k, _)| k).collect();
        let actuated = actuated(&model);
        let monitors = checks::monitors(&sc, &model, &mut data, &q0, dt)?;
        let contact_frames: Vec<(String, usize)> =
            sc.spec.contacts.iter().map(|c| (c.frame.get_ref().clone(), model.frame_id(c.frame.get_ref()).unwrap_or(0))).collect();
        let recorder = match &options.out {
            Some(path) => {
                let layout = layout(&sc, &model, &scene, &body_frames, dt);
                let base = if options.exact_log { cap::RecorderOptions::exact() } else { cap::RecorderOptions::default() };
                let opts = cap::RecorderOptions { overwrite: options.force, ..base };
                Some(cap::Recorder::create(path, layout, opts)?)
            }
            None => None,
        };
        let summary = RunSummary { scenario: sc.name(), steps_total: sc.spec.timeline.len(), ..Default::default() };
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
            base_height0: if model.has_free_flyer { q0[2] } else { 0.0 },
            q: q0,
            v: vec![0.0; model.nv],
            tau: vec![0.0; model.n_actuated()],
            body_frames,
            at_limit: vec![0; actuated.len()],
            actuated,
            summary,
            timings: Vec::with_capacity((duration / dt) as usize + 2),
            contact_frames,
            monitors,
            history: if options.keep_history { Some(History::default()) } else { None },
            ended: false,
            touching: Touching(Vec::with_capacity(64)),
            walking,
            stepping,
            pushes,
            imitation,
        };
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
    pub fn plant_mut<P: Plant + 'static>(&mut self) -> Option<&mut P> {
        self.plant.as_mut().as_any_mut().downcast_mut::<P>()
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
    /// The imitation stack of an `[imitation]` scenario.
    pub fn imitation(&self) -> Option<&crate::imitation::ImitationStack> {
        self.imitation.as_ref()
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
        self.walk()?;
        self.step_on_capture_point()?;
        self.imitate()?;
        if self.ended {
            return Ok(false);
        }
        self.apply_pushes()?;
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
        // `[imitation] servo`: the kinematic replay's joint servo replaces the controller's τ.
        if let Some(s) = &mut self.imitation {
            s.servo(&self.q, &self.v, &mut self.tau);
        }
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
        let state = self.plant.state();
        self.q.copy_from_slice(state.q);
        self.v.copy_from_slice(state.v);
        self.refresh_touching();
    }

    /// Contacts by robot joint: the plant's, or for a plant that senses none (kinematic) the
    /// controller's own (which hold exactly by construction).
    fn refresh_touching(&mut self) {
        self.touching.0.clear();
        match self.plant.contacts() {
            Some(cs) => self.touching.0.extend(cs.iter().map(|c| (c.joint, c.force.z))),
            None => {
                for c in &self.ctrl.output().contacts {
                    if let Some(spec) = self.scenario.spec.contacts.iter().find(|s| s.name.get_ref() == &c.name)
                        && let Ok(f) = self.model.frame_id(spec.frame.get_ref())
                    {
                        self.touching.0.push((self.model.frames[f].parent_joint, c.force.z));
                    }
                }
            }
        }
    }

    /// After the plant stepped: monitors, summary, history, log frame, limit events, fall.
    fn observe(&mut self) -> Result<(), ScenarioError> {
        self.refresh_touching();
        let out = self.ctrl.output();
        self.summary.ticks = self.tick + 1;
        self.summary.t_end = self.t + self.dt;
        self.summary.max_iterations = self.summary.max_iterations.max(out.iterations);
        self.summary.iteration_limit_ticks += matches!(out.status, Some(SolveStatus::IterationLimit)) as usize;
        self.watch();
        self.keep_history();
        self.record()?;
        self.limit_events()?;
        self.detect_fall()
    }

    /// Hands the tick to the monitors.
    fn watch(&mut self) {
        let view = TickView {
            tick: self.tick,
            t: self.t,
            model: &self.model,
            q: &self.q,
            v: &self.v,
            out: self.ctrl.output(),
            // The state the controller saw this tick (its data holds FK at that state).
            data: self.ctrl.data(),
            touching: &self.touching,
            sensed: self.plant.contacts().unwrap_or(&[]),
        };
        for m in &mut self.monitors {
            m.observe(&view);
        }
    }

    fn base_height(&self) -> f64 {
        if self.model.has_free_flyer { self.q[2] } else { 0.0 }
    }

    fn keep_history(&mut self) {
        let base_h = self.base_height();
        let Some(h) = &mut self.history else { return };
        let out = self.ctrl.output();
        let com = self.ctrl.data().com[0];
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

    /// The tick's frame to the MCAP recorder.
    fn record(&mut self) -> Result<(), ScenarioError> {
        let Some(rec) = &mut self.recorder else { return Ok(()) };
        let (model, out) = (&self.model, self.ctrl.output());
        let mut fr = rec.frame();
        log::fill_frame(&mut fr, model, self.ctrl.data(), out, &self.q, &self.v, &self.tau, &self.actuated, &self.body_frames, self.t);
        for c in self.plant.contacts().unwrap_or(&[]) {
            fr.push_sim_contact(&model.names[c.joint], c.point.into(), c.normal.into(), c.force.into());
        }
        fr.zmp = crate::metrics::zmp(&fr.sim_contacts).or_else(|| crate::metrics::zmp_from_controller(&out.contacts));
        if let Some(w) = &self.walking {
            w.fill_log(model, &mut fr.walking, self.t);
        }
        if !rec.submit(fr)? {
            self.summary.dropped_frames += 1;
        }
        if let Some(cloud) = self.walking.as_mut().and_then(|w| w.surface_cloud(self.t)) {
            rec.point_cloud(crate::walk::vision::SURFACE_TOPIC, self.t, cloud)?;
        }
        Ok(())
    }

    /// A `limit` event for each arrival of an actuated joint within 1 mrad of a position limit
    /// (at most 8 a tick).
    fn limit_events(&mut self) -> Result<(), ScenarioError> {
        let mut events: [(usize, i8); 8] = [(0, 0); 8];
        let mut n = 0;
        for (k, &(iq, _, cont)) in self.actuated.iter().enumerate() {
            if cont {
                continue;
            }
            let (lo, hi) = (self.model.lower_position_limit[iq], self.model.upper_position_limit[iq]);
            let x = self.q[iq];
            let band = 1e-3;
            let state = if x <= lo + band { -1 } else if x >= hi - band { 1 } else { 0 };
            if state != 0 && state != self.at_limit[k] && n < events.len() {
                events[n] = (k, state);
                n += 1;
            }
            self.at_limit[k] = state;
        }
        for &(k, state) in &events[..n] {
            let (iq, _, _) = self.actuated[k];
            let j = self.model.idx_q.iter().position(|&x| x == iq).unwrap_or(0);
            let name = self.model.names[j].clone();
            self.event(cap::EventKind::Limit, &name, if state < 0 { "lower" } else { "upper" })?;
        }
        Ok(())
    }

    /// Ends the run on a fall (base below half its initial height) or on a state that has left
    /// any physical range (after a fall, an impact the controller fights, or a diverging plant),
    /// before it reaches 1e30.
    fn detect_fall(&mut self) -> Result<(), ScenarioError> {
        let base_h = self.base_height();
        let fell = self.model.has_free_flyer && base_h < 0.5 * self.base_height0 && !self.ended;
        let vmax = self.v.iter().fold(0.0f64, |m, x| if x.is_finite() { m.max(x.abs()) } else { f64::INFINITY });
        let diverged = !fell && !self.ended && vmax > 100.0;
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

    /// Ends the run: final measures, the monitors' checks, closes the log.
    pub fn finish(mut self) -> Result<RunSummary, ScenarioError> {
        self.observe_pending()?;
        self.final_forces();
        self.timing_stats();
        self.walking_checks();
        self.summary.stepping = self.stepping.as_ref().map(|s| s.report().clone());
        self.summary.imitation = self.imitation.as_ref().map(|s| s.report());
        let end = RunEnd { model: &self.model, q: &self.q, out: self.ctrl.output(), touching: &self.touching };
        for m in &mut self.monitors {
            m.report(&end, &mut self.summary)?;
        }
        let detail = if self.summary.passed() { "passed".to_string() } else { "failed".to_string() };
        self.event(cap::EventKind::End, "end", &detail)?;
        if let Some(rec) = self.recorder.take() {
            self.summary.log = Some(rec.finish()?);
        }
        Ok(self.summary)
    }

    /// Sensed vertical force on each declared contact's body, and the controller's per active
    /// contact, on the last tick.
    fn final_forces(&mut self) {
        for (n, f) in &self.contact_frames {
            let fz = self.touching.frame_fz(&self.model, *f);
            if fz.abs() > 1e-9 {
                self.summary.final_contact_fz.insert(n.clone(), fz);
            }
        }
        for c in &self.ctrl.output().contacts {
            self.summary.final_controller_fz.insert(c.name.clone(), c.force.z);
        }
    }

    /// Median, 99th percentile and largest controller time of a tick (µs).
    fn timing_stats(&mut self) {
        let mut tt = self.timings.clone();
        tt.sort_by(|a, b| a.total_cmp(b));
        if !tt.is_empty() {
            self.summary.median_us = tt[tt.len() / 2];
            self.summary.p99_us = tt[(tt.len() * 99 / 100).min(tt.len() - 1)];
            self.summary.max_us = tt[tt.len() - 1];
        }
    }
}

pub(crate) fn norm(x: &[f64]) -> f64 {
    x.iter().map(|a| a * a).sum::<f64>().sqrt()
}

fn push(sc: &Scenario, model: &Model, ctrl: &mut Controller, q: &[f64], t: &TaskEntry, now: f64) -> Result<(), ScenarioError> {
    let task = build::task(sc, model, q, t, now)?;
    ctrl.push_task(task, t.level).map_err(|e| sc.err_at(&t.name, format!("{e}")))
}


/// The controller of `sc`: formulation, solver options, level damping, the initial contacts
/// and tasks (built at `q0`).
fn controller(sc: &Scenario, options: &SessionOptions, model: &Arc<Model>, q0: &[f64]) -> Result<Controller, ScenarioError> {
    let dt = *sc.spec.dt.get_ref();
    let formulation = choice::overridden(options.formulation.as_deref(), &sc.spec.controller.formulation)?;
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
        copts.hqp.damping_anchor = *v.get_ref();
    }
    if let Some(b) = sc.spec.controller.map_warm_start {
        copts.map_warm_start = b;
    }
    let mut ctrl = Controller::new(model.clone(), copts);
    let ld = &sc.spec.controller.level_damping;
    for (p, &d) in ld.get_ref() {
        let prio: i32 = p.trim().parse().map_err(|_| sc.err_at(ld, format!("level_damping: `{p}` is not a priority (an integer)")))?;
        ctrl.set_level_damping(prio, d).map_err(|e| sc.err_at(ld, format!("level_damping: {e}")))?;
    }
    for c in sc.spec.contacts.iter().filter(|c| c.active) {
        ctrl.add_contact(build::contact(sc, model, c)?, 0.0, 0.0)?;
    }
    for t in &sc.spec.tasks {
        push(sc, model, &mut ctrl, q0, t, 0.0)?;
    }
    Ok(ctrl)
}

/// Builds the tasks and resolves the frames later timeline steps name, so that a typo fails
/// before the run starts.
fn check_timeline_frames(sc: &Scenario, model: &Model, q0: &[f64]) -> Result<(), ScenarioError> {
    for st in &sc.spec.timeline {
        for t in &st.add_task {
            build::task(sc, model, q0, t, 0.0)?;
        }
        for tg in &st.set_target {
            if let Some(f) = &tg.follow {
                build::frame_id(sc, model, f)?;
            }
        }
        if let Some(w) = &st.when
            && let Some(f) = &w.get_ref().contact
        {
            build::frame_id(sc, model, f)?;
        }
    }
    Ok(())
}

/// The one-coordinate actuated joints: (idx_q, idx_v, continuous).
fn actuated(model: &Model) -> Vec<(usize, usize, bool)> {
    let first = if model.has_free_flyer { 2 } else { 1 };
    (first..model.njoints).filter(|&j| model.nvs[j] == 1).map(|j| (model.idx_q[j], model.idx_v[j], model.nqs[j] == 2)).collect()
}
