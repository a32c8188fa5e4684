//! The controller: contacts and a stack of prioritized tasks in, `(q̈, τ, f)` out, each tick.
//!
//! Hierarchy handed to osid-hqp: level 0 holds the dynamics and contact conditions of the chosen
//! [`Formulation`]; then one level per distinct task priority (lower number = higher priority),
//! the tasks of a priority stacked; the solver's final regularization `min ‖x‖²` resolves what
//! is left (end the stack with a posture / force-regularization task to make it explicit).
//!
//! A tick ([`Controller::solve`]) runs as phases, timed by one clock into [`Timings`]: the
//! rigid-body terms; each contact's rows, stacked (module `stacked`); the formulation's maps
//! `x → (q̈, τ, f)`; the task rows; the assembly of the hierarchy (module `levels`), whose top level
//! the formulation writes (full (3.34), reduced (3.44), explicit force (3.40)); the solve; the
//! decoding of `x` by the formulation; the reports (module `report`).
pub(crate) mod levels;
pub(crate) mod report;
mod stacked;

use crate::contact::{Contact, Ramp};
use crate::contact_rows::ContactRows;
use crate::error::TaskError;
use crate::formulation::{Formulation, Formulator, Maps};
use crate::task::{Space, Task, TaskContext, TaskRows};
use levels::Levels;
use nalgebra::{DMatrix, DVector, Vector3};
use osid_hqp::{ActiveSetSolver, Hierarchy, Solution};
use report::{bound_scale, set_infeasible, status, task_reports};
use stacked::Stacked;
use osid_rbd::{Data, Model};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Controller settings.
#[derive(Clone, Debug)]
pub struct ControllerOptions {
    pub formulation: Formulation,
    /// Control period (s): the joint-limit previews and ramps use it.
    pub dt: f64,
    /// Relative rank tolerance of the kernel decompositions.
    pub rank_tol: f64,
    /// A level counts as infeasible when its slack norm exceeds this (scaled by 1 + ‖rhs‖).
    pub infeasibility_tol: f64,
    /// Warm-start each solve from the last tick's `(q̈, τ, f)` mapped into this tick's variables
    /// ([`Formulator::coordinates`](crate::formulation): the reduced variables are coordinates in
    /// kernels recomputed each tick), the forces carried over by contact name, instead of from
    /// the last tick's raw `x`. Default on; off reproduces the plain warm start.
    pub map_warm_start: bool,
    pub hqp: osid_hqp::Options,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        ControllerOptions {
            formulation: Formulation::Reduced,
            dt: 1e-3,
            rank_tol: 1e-10,
            infeasibility_tol: 1e-7,
            map_warm_start: true,
            hqp: osid_hqp::Options::default(),
        }
    }
}

struct ContactEntry {
    contact: Contact,
    frame_id: usize,
    ramp: Ramp,
    rows: ContactRows,
}

pub(crate) struct TaskEntry {
    pub(crate) priority: i32,
    pub(crate) task: Box<dyn Task>,
    pub(crate) rows: TaskRows,
}

/// Per-task outcome of a solve.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskReport {
    pub name: String,
    pub priority: i32,
    /// The slack of the task's rows (`clip(A x, lo, hi) − A x`) and its norm.
    pub slack: Vec<f64>,
    pub slack_norm: f64,
    /// Number of rows at a bound (inequality tasks) or all rows (equality tasks).
    pub active_rows: usize,
    /// The task error `e` after the solve (from `Task::error`).
    pub error: Vec<f64>,
}

/// One contact's force solution.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactForce {
    pub name: String,
    /// World positions and forces of its points.
    pub points: Vec<Vector3<f64>>,
    pub forces: Vec<Vector3<f64>>,
    /// Normal components.
    pub normal_forces: Vec<f64>,
    /// Resultant force and moment about the contact frame origin (world axes).
    pub force: Vector3<f64>,
    pub moment: Vector3<f64>,
    /// The current ramp cap (None = none).
    pub cap: Option<f64>,
}

/// What the solve achieved.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveStatus {
    /// Every level met exactly.
    Optimal,
    /// Some levels were infeasible and met in least squares: (priority, task names, slack norm).
    /// `priority = i32::MIN` is the contact/dynamics level.
    Infeasible(Vec<(i32, Vec<String>, f64)>),
    /// The active-set iteration cap was hit.
    IterationLimit,
}

/// Timings of the phases of a tick (µs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    pub rbd_us: f64,
    /// Parts of `formulation_us`: contact rows, the x → (q̈, τ, f) maps, task rows, assembly.
    pub contacts_us: f64,
    pub maps_us: f64,
    pub tasks_us: f64,
    pub assembly_us: f64,
    pub formulation_us: f64,
    pub solve_us: f64,
    pub total_us: f64,
}

/// Result of [`Controller::solve`].
#[derive(Clone, Debug, Default)]
pub struct ControlOutput {
    pub qdd: DVector<f64>,
    pub tau: DVector<f64>,
    /// Stacked contact forces (3 per point, world axes, in contact order).
    pub f: DVector<f64>,
    pub contacts: Vec<ContactForce>,
    pub tasks: Vec<TaskReport>,
    /// Slack norm of the contact/dynamics level.
    pub contact_slack: f64,
    pub status: Option<SolveStatus>,
    pub iterations: usize,
    pub n_variables: usize,
    pub timings: Timings,
}

/// The warm start: last tick's forces in this tick's contact layout, and its coordinates.
#[derive(Default)]
struct WarmStart {
    f_prev: Vec<f64>,
    x: Vec<f64>,
}

/// The phases of a tick that [`Timings`] names, in order.
#[derive(Clone, Copy)]
enum Phase {
    Rbd,
    Contacts,
    Maps,
    Tasks,
    Assembly,
    Solve,
}

/// One clock for a tick: the end of each phase, read off a single start instant.
struct PhaseClock {
    start: Instant,
    ends: [Duration; 6],
}

impl PhaseClock {
    fn start() -> PhaseClock {
        PhaseClock { start: Instant::now(), ends: [Duration::ZERO; 6] }
    }
    fn end(&mut self, phase: Phase) {
        self.ends[phase as usize] = self.start.elapsed();
    }
    /// The phases' durations; the total runs until now (decoding and reports included).
    fn timings(&self) -> Timings {
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        let [rbd, contacts, maps, tasks, assembly, solve] = self.ends;
        Timings {
            rbd_us: us(rbd),
            contacts_us: us(contacts.saturating_sub(rbd)),
            maps_us: us(maps.saturating_sub(contacts)),
            tasks_us: us(tasks.saturating_sub(maps)),
            assembly_us: us(assembly.saturating_sub(tasks)),
            formulation_us: us(assembly.saturating_sub(rbd)),
            solve_us: us(solve.saturating_sub(assembly)),
            total_us: us(self.start.elapsed()),
        }
    }
}

/// The inverse-dynamics stack-of-tasks controller.
///
/// A tick allocates nothing once the contact set and the stack are the same as in the previous
/// tick (the hierarchy handed to osid-hqp is then updated in place); a change of the contact set,
/// of the stack or of a task's row count rebuilds the hierarchy.
pub struct Controller {
    model: Arc<Model>,
    data: Data,
    pub options: ControllerOptions,
    contacts: Vec<ContactEntry>,
    tasks: Vec<TaskEntry>,
    form: Formulator,
    stacked: Stacked,
    levels: Levels,
    solver: Option<ActiveSetSolver>,
    warm: WarmStart,
    /// The decision vector of the last solve.
    x: Vec<f64>,
    out: ControlOutput,
    infeasible_spare: Vec<(i32, Vec<String>, f64)>,
    /// Damped least squares per priority (see [`Controller::set_level_damping`]).
    level_damping: Vec<(i32, f64)>,
}

impl Controller {
    pub fn new(model: Arc<Model>, options: ControllerOptions) -> Controller {
        let data = model.create_data();
        Controller {
            model,
            data,
            options,
            contacts: vec![],
            tasks: vec![],
            form: Formulator::default(),
            stacked: Stacked::default(),
            levels: Levels::new(),
            solver: None,
            warm: WarmStart::default(),
            x: vec![],
            out: ControlOutput::default(),
            infeasible_spare: vec![],
            level_damping: vec![],
        }
    }

    /// Solves the level of `priority` in damped least squares: it minimizes
    /// `‖w_k‖² + d²‖x − x_k‖²` over the freedom the higher levels leave, where `x_k` is the
    /// solution of the levels above (osid-hqp's level damping, in the formulation's variables:
    /// (u, ψ) for the reduced one). `d = 0` (the default) is the strict least-squares level.
    ///
    /// Why: when the tasks of a level nearly use up the freedom left to it (e.g. four limbs in
    /// contact plus CoM and trunk tasks), its least-squares solution reaches for directions the
    /// higher levels leave almost singular. The strict solution is then exact at that level but
    /// very sensitive to the data, and the levels below it (posture, force regularization) can
    /// change by a large amount from one tick to the next. Those changes are force jumps in the
    /// closed loop. A small damping (1e-2 on the ladder's CoM level: a level slack of 2e-2)
    /// keeps the solution continuous. The level keeps the damping while it is empty, and
    /// priorities with no task are ignored.
    pub fn set_level_damping(&mut self, priority: i32, d: f64) -> Result<(), TaskError> {
        if !(d.is_finite() && d >= 0.0) {
            return Err(TaskError::InvalidTask {
                task: format!("priority {priority}"),
                reason: format!("level damping must be finite and ≥ 0, got {d}"),
            });
        }
        self.level_damping.retain(|(p, _)| *p != priority);
        if d > 0.0 {
            self.level_damping.push((priority, d));
        }
        Ok(())
    }

    /// The level damping of `priority` (0 when none was set).
    pub fn level_damping(&self, priority: i32) -> f64 {
        damping_of(&self.level_damping, priority)
    }

    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }
    /// The rbd workspace after the last solve (placements, M, b, CoM, …).
    pub fn data(&self) -> &Data {
        &self.data
    }
    pub fn output(&self) -> &ControlOutput {
        &self.out
    }

    // ---------------------------------------------------------------- contacts

    /// Adds a contact, effective at once (`ramp = 0`) or with its normal-force bound ramped up
    /// from 0 over `ramp` seconds starting at time `t` (force-continuous addition).
    pub fn add_contact(&mut self, contact: Contact, ramp: f64, t: f64) -> Result<(), TaskError> {
        contact.validate()?;
        if self.contacts.iter().any(|c| c.contact.name == contact.name) {
            return Err(TaskError::DuplicateContact(contact.name.clone()));
        }
        let frame_id = self.model.frame_id(&contact.frame).map_err(|_| TaskError::UnknownFrame(contact.frame.clone()))?;
        // Each point's normal-force cap grows from 0 to m·g / N_points over the ramp (so the
        // contact's total capacity reaches the robot's weight), then the cap is released.
        let peak = self.model.total_mass() * 9.81 / contact.num_points() as f64;
        let ramp = if ramp > 0.0 { Ramp::Up { t0: t, duration: ramp, peak } } else { Ramp::None };
        self.contacts.push(ContactEntry { contact, frame_id, ramp, rows: ContactRows::default() });
        Ok(())
    }

    /// Removes a contact at once (`ramp = 0`) or after ramping its normal-force bound from its
    /// current largest point force down to 0 over `ramp` seconds from time `t`.
    pub fn remove_contact(&mut self, name: &str, ramp: f64, t: f64) -> Result<(), TaskError> {
        let i = self.contacts.iter().position(|c| c.contact.name == name).ok_or_else(|| TaskError::UnknownContact(name.into()))?;
        if ramp <= 0.0 {
            self.contacts.remove(i);
            return Ok(());
        }
        let start = self
            .out
            .contacts
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.normal_forces.iter().copied().fold(0.0, f64::max))
            .unwrap_or(0.0)
            .max(1e-6);
        let start = match self.contacts[i].ramp.cap(t) {
            Some(c) => start.min(c),
            None => start,
        };
        self.contacts[i].ramp = Ramp::Down { t0: t, duration: ramp, start };
        Ok(())
    }

    pub fn has_contact(&self, name: &str) -> bool {
        self.contacts.iter().any(|c| c.contact.name == name)
    }
    pub fn contact_names(&self) -> Vec<String> {
        self.contacts.iter().map(|c| c.contact.name.clone()).collect()
    }

    // ---------------------------------------------------------------- tasks

    /// Pushes a task at `priority` (lower number = higher priority; any number of tasks may share
    /// a priority).
    pub fn push_task(&mut self, mut task: Box<dyn Task>, priority: i32) -> Result<(), TaskError> {
        if self.tasks.iter().any(|t| t.task.name() == task.name()) {
            return Err(TaskError::DuplicateTask(task.name().to_string()));
        }
        task.check(&self.model)?;
        self.tasks.push(TaskEntry { priority, task, rows: TaskRows::default() });
        Ok(())
    }
    /// Removes a task by name and returns it.
    pub fn remove_task(&mut self, name: &str) -> Result<Box<dyn Task>, TaskError> {
        let i = self.tasks.iter().position(|t| t.task.name() == name).ok_or_else(|| TaskError::UnknownTask(name.into()))?;
        Ok(self.tasks.remove(i).task)
    }
    /// Moves a task to another priority.
    pub fn set_priority(&mut self, name: &str, priority: i32) -> Result<(), TaskError> {
        let t = self.tasks.iter_mut().find(|t| t.task.name() == name).ok_or_else(|| TaskError::UnknownTask(name.into()))?;
        t.priority = priority;
        Ok(())
    }
    pub fn task_mut(&mut self, name: &str) -> Result<&mut Box<dyn Task>, TaskError> {
        self.tasks.iter_mut().find(|t| t.task.name() == name).map(|t| &mut t.task).ok_or_else(|| TaskError::UnknownTask(name.into()))
    }
    pub fn task_names(&self) -> Vec<(String, i32)> {
        self.tasks.iter().map(|t| (t.task.name().to_string(), t.priority)).collect()
    }

    // ---------------------------------------------------------------- solve

    /// One control tick at state `(q, v)` and time `t`: rigid-body terms, contact rows, maps,
    /// task rows, assembly of the hierarchy, solve, decoding and reports, timed by one clock.
    pub fn solve(&mut self, q: &[f64], v: &[f64], t: f64) -> Result<&ControlOutput, TaskError> {
        let mut clock = PhaseClock::start();
        self.check_state(q, v, t)?;
        // Finished removal ramps drop their contact.
        self.contacts.retain(|c| !c.ramp.finished_removal(t));
        self.rigid_body_terms(q, v)?;
        clock.end(Phase::Rbd);
        self.contact_rows(t);
        clock.end(Phase::Contacts);
        self.build_maps()?;
        clock.end(Phase::Maps);
        self.task_rows(q, v, t)?;
        clock.end(Phase::Tasks);
        self.assemble()?;
        clock.end(Phase::Assembly);
        // The solver holds its solution: it is taken out while the solution is decoded.
        let mut solver = match self.solver.take() {
            Some(s) => s,
            None => ActiveSetSolver::new(&self.levels.hier, self.options.hqp),
        };
        let decoded = self.solve_levels(&mut solver).and_then(|sol| {
            clock.end(Phase::Solve);
            self.decode(sol, t)?;
            self.report(sol);
            Ok(())
        });
        self.solver = Some(solver);
        decoded?;
        self.out.timings = clock.timings();
        Ok(&self.out)
    }

    fn check_state(&self, q: &[f64], v: &[f64], t: f64) -> Result<(), TaskError> {
        self.model.check_q(q)?;
        self.model.check_v("v", v)?;
        if !t.is_finite() {
            return Err(TaskError::NonFinite("t"));
        }
        Ok(())
    }

    /// `M`, `b`, placements, velocities, bias accelerations, CoM drift and Jacobian (one pass),
    /// and for the reduced formulations the LTDL factors of `M⁻¹ = B Bᵀ`.
    fn rigid_body_terms(&mut self, q: &[f64], v: &[f64]) -> Result<(), TaskError> {
        let m = &*self.model;
        osid_rbd::compute_all_terms(m, &mut self.data, q, v)?;
        let b = &mut self.stacked.b;
        if b.len() != m.nv {
            *b = DVector::zeros(m.nv);
        }
        b.as_mut_slice().copy_from_slice(self.data.nle.as_slice());
        if self.options.formulation != Formulation::Full {
            osid_rbd::ltdl_factorize(m, &mut self.data)?;
        }
        Ok(())
    }

    /// Each contact's rows for this state and ramp cap, stacked in contact order.
    fn contact_rows(&mut self, t: f64) {
        let m = &*self.model;
        let (mut mc, mut nf) = (0, 0);
        for ce in self.contacts.iter_mut() {
            let cap = ce.ramp.cap(t);
            ce.rows.update(m, &self.data, &ce.contact, ce.frame_id, cap, nf);
            mc += ce.rows.c.nrows();
            nf += ce.rows.jf.nrows();
        }
        self.stacked.stack(&self.contacts, mc, nf, m.nv);
    }

    /// The formulation's maps `x → (q̈, τ, f)`; the dense torque map only when a task needs it.
    fn build_maps(&mut self) -> Result<(), TaskError> {
        let form = self.options.formulation;
        let needs_torque_map = self.tasks.iter().any(|t| t.task.space() == Space::Torque);
        let inp = self.stacked.inputs(&self.model, &self.data, self.options.rank_tol);
        self.form.build(form, &inp)?;
        if needs_torque_map {
            self.form.ensure_torque_map(&inp)?;
        }
        Ok(())
    }

    /// Each task's rows over its own space, checked for shape and NaN bounds.
    fn task_rows(&mut self, q: &[f64], v: &[f64], t: f64) -> Result<(), TaskError> {
        let m = &*self.model;
        let (nv, na, nf) = (m.nv, m.n_actuated(), self.stacked.jf.nrows());
        let ctx = TaskContext { model: m, data: &self.data, q, v, t, dt: self.options.dt, contacts: &self.stacked.layout, previous: &self.out.contacts };
        for te in self.tasks.iter_mut() {
            te.task.compute(&ctx, &mut te.rows)?;
            let cols = match te.task.space() {
                Space::Motion => nv,
                Space::Torque => na,
                Space::Force => nf,
            };
            if te.rows.a.ncols() != cols {
                return Err(TaskError::WrongDimension { task: te.task.name().into(), what: "task rows (columns)", expected: cols, got: te.rows.a.ncols() });
            }
            // (NaN in the rows' coefficients is caught by the assembly's nonzero scan.)
            if has_nan(te.rows.lo.as_slice()) || has_nan(te.rows.hi.as_slice()) {
                return Err(TaskError::NonFinite("task rows"));
            }
        }
        Ok(())
    }

    /// The hierarchy: level 0 is the formulation's top level, then one level per priority, the
    /// task rows through the maps. Same shape as the last tick: the levels are rewritten in place.
    fn assemble(&mut self) -> Result<(), TaskError> {
        let force_rows = self.contacts.iter().map(|c| c.rows.af.nrows()).sum::<usize>();
        let m0 = self.form.top_level_rows(self.stacked.c.nrows(), force_rows);
        let lv = &mut self.levels;
        lv.shape(&self.tasks, self.form.n, m0);
        let inp = self.stacked.inputs(&self.model, &self.data, self.options.rank_tol);
        let mut top = lv.hier.level_mut(0)?;
        let written = self.form.write_top_level(&inp, self.contacts.iter().map(|c| &c.rows), &mut lv.nz, &mut top);
        debug_assert_eq!(written, m0);
        let form = &self.form;
        lv.write_task_levels(&self.tasks, |space| form.row_map(space))?;
        for (li, &p) in lv.prios.iter().enumerate() {
            lv.hier.set_damping(li + 1, damping_of(&self.level_damping, p))?;
        }
        Ok(())
    }

    /// Solves the hierarchy: warm-started from last tick's `(q̈, τ, f)` mapped into this tick's
    /// variables (see [`ControllerOptions::map_warm_start`]), else from the solver's last `x`.
    fn solve_levels<'s>(&mut self, solver: &'s mut ActiveSetSolver) -> Result<&'s Solution, TaskError> {
        // `out` holds an earlier tick's solution once its q̈ is sized.
        if self.options.map_warm_start && self.out.qdd.len() == self.model.nv {
            self.map_warm_start()?;
            Ok(solver.solve_from(&self.levels.hier, &self.warm.x)?)
        } else {
            Ok(solver.solve(&self.levels.hier)?)
        }
    }

    /// Last tick's forces by contact (a new contact starts at zero, a removed one is dropped),
    /// then `(q̈, τ, f) → x` in this tick's variables.
    fn map_warm_start(&mut self) -> Result<(), TaskError> {
        let w = &mut self.warm;
        w.f_prev.clear();
        w.f_prev.resize(self.stacked.jf.nrows(), 0.0);
        let mut off = 0;
        for ce in &self.contacts {
            let k3 = ce.rows.jf.nrows();
            if let Some(cf) = self.out.contacts.iter().find(|c| c.name == ce.contact.name && 3 * c.forces.len() == k3) {
                for (k, fk) in cf.forces.iter().enumerate() {
                    w.f_prev[off + 3 * k..off + 3 * k + 3].copy_from_slice(fk.as_slice());
                }
            }
            off += k3;
        }
        w.x.resize(self.form.n, 0.0);
        let inp = self.stacked.inputs(&self.model, &self.data, self.options.rank_tol);
        self.form.coordinates(&inp, self.out.qdd.as_slice(), self.out.tau.as_slice(), &w.f_prev, &mut w.x)
    }

    /// The solution decoded by the formulation into `(q̈, τ, f)`, and each contact's forces.
    fn decode(&mut self, sol: &Solution, t: f64) -> Result<(), TaskError> {
        let m = &*self.model;
        let (nv, na, nf) = (m.nv, m.n_actuated(), self.stacked.jf.nrows());
        self.x.clear();
        self.x.extend_from_slice(&sol.x);
        let out = &mut self.out;
        for (vec, len) in [(&mut out.qdd, nv), (&mut out.tau, na), (&mut out.f, nf)] {
            if vec.len() != len {
                *vec = DVector::zeros(len);
            }
        }
        let inp = self.stacked.inputs(m, &self.data, self.options.rank_tol);
        self.form.evaluate(&inp, &self.x, out.qdd.as_mut_slice(), out.tau.as_mut_slice(), out.f.as_mut_slice())?;
        out.iterations = sol.iterations;
        out.n_variables = self.form.n;
        out.contact_slack = sol.slack_norms[0];
        out.contacts.truncate(self.contacts.len());
        let mut off = 0;
        for (k, ce) in self.contacts.iter().enumerate() {
            if k == out.contacts.len() {
                out.contacts.push(ContactForce::empty());
            }
            let origin = osid_rbd::frame_placement(m, &self.data, ce.frame_id).translation;
            out.contacts[k].write(&ce.rows.slot, &out.f.as_slice()[off..], origin, ce.ramp.cap(t));
            off += 3 * ce.rows.slot.num_points;
        }
        Ok(())
    }

    /// Per-task reports and the status, in place (the infeasible list reuses last tick's storage).
    fn report(&mut self, sol: &Solution) {
        let out = &mut self.out;
        let mut infeasible = match out.status.take() {
            Some(SolveStatus::Infeasible(v)) => v,
            _ => std::mem::take(&mut self.infeasible_spare),
        };
        let mut ninf = 0;
        let tol = self.options.infeasibility_tol;
        let hier = &self.levels.hier;
        if sol.slack_norms[0] > tol * (1.0 + bound_scale(hier.level(0))) {
            set_infeasible(&mut infeasible, &mut ninf, i32::MIN, self.contacts.iter().map(|c| c.contact.name.as_str()), sol.slack_norms[0]);
        }
        task_reports(&self.levels, &self.tasks, sol, tol, &mut out.tasks, &mut infeasible, &mut ninf);
        out.status = Some(status(sol, infeasible, ninf, &mut self.infeasible_spare));
    }

    /// The stacked contact Jacobian `J_f` and `b` of the last solve (for residual checks).
    pub fn last_jf(&self) -> &DMatrix<f64> {
        &self.stacked.jf
    }
    pub fn last_b(&self) -> &DVector<f64> {
        &self.stacked.b
    }
    /// Contact motion rows `C` and drifts `d` of the last solve (`C q̈ + d = 0`).
    pub fn last_contact_rows(&self) -> (&DMatrix<f64>, &DVector<f64>) {
        (&self.stacked.c, &self.stacked.d)
    }
    /// The hierarchy of the last solve (e.g. to check it with the Clarabel cascade).
    pub fn last_hierarchy(&self) -> &Hierarchy {
        &self.levels.hier
    }
    /// The dense maps `x → (q̈, τ, f)` of the last solve (formed on request, allocates: for
    /// inspection and tests; the controller works on their structured factors).
    pub fn last_maps(&self) -> Maps {
        let mut f = self.form.clone();
        f.dense_maps(&self.stacked.inputs(&self.model, &self.data, self.options.rank_tol)).unwrap_or_default()
    }
    /// The decision vector `x` of the last solve (in the formulation's variables).
    pub fn last_x(&self) -> &[f64] {
        &self.x
    }
    /// The coordinates `x` of a physical `(q̈, τ, f)` in the last solve's variables: the inverse
    /// of the maps on their range (a least-squares projection off it), as the warm start uses
    /// it (see [`ControllerOptions::map_warm_start`]). Allocates: for inspection and tests.
    pub fn coordinates(&self, qdd: &[f64], tau: &[f64], f: &[f64]) -> Result<Vec<f64>, TaskError> {
        let (nv, na, nf) = (self.model.nv, self.model.n_actuated(), self.stacked.jf.nrows());
        for (what, got, expected) in [("q̈", qdd.len(), nv), ("τ", tau.len(), na), ("f", f.len(), nf)] {
            if got != expected {
                return Err(TaskError::WrongDimension { task: "coordinates".into(), what, expected, got });
            }
        }
        if ![qdd, tau, f].iter().all(|v| v.iter().all(|x| x.is_finite())) {
            return Err(TaskError::NonFinite("coordinates: (q̈, τ, f)"));
        }
        if self.x.len() != self.form.n {
            return Err(TaskError::InvalidTask { task: "coordinates".into(), reason: "no solve yet".into() });
        }
        let mut form = self.form.clone();
        let mut x = vec![0.0; form.n];
        form.coordinates(&self.stacked.inputs(&self.model, &self.data, self.options.rank_tol), qdd, tau, f, &mut x)?;
        Ok(x)
    }
}

/// The damping of `priority` in a per-priority list (0 when absent).
pub(crate) fn damping_of(list: &[(i32, f64)], priority: i32) -> f64 {
    list.iter().find(|(p, _)| *p == priority).map_or(0.0, |(_, d)| *d)
}

pub(crate) fn has_nan(x: &[f64]) -> bool {
    x.iter().fold(false, |a, v| a | v.is_nan())
}

