//! The kinematic (velocity-level) mode of the stack: inverse kinematics with the same tasks,
//! frames, axes and masks as the dynamic formulations, the mode PlaCo, OpenSoT and the SoT offer.
//!
//! The decision vector is `q̇` (nv). Each motion task places its first-order rows
//! `J q̇ = ṡ* − k e` ([`Task::compute_velocity`]: the same `J` as its acceleration rows (3.37),
//! the reference velocity in place of the PD (3.50)), with `k = λ / dt` for the task's gain
//! fraction `λ` (1: the step closes the linearized error). The top priority holds the joint
//! position bounds as velocity bounds `(q_min − q)/dt ≤ q̇ ≤ (q_max − q)/dt`, the first-order
//! counterpart of (3.57), and optionally the velocity limits `s q̇_min ≤ q̇ ≤ s q̇_max` (3.59).
//! osid-hqp solves the strict hierarchy, one level per priority, and the final `min ‖q̇‖²`
//! picks the least motion among what the levels leave free. [`Kinematic::step`] integrates
//! `q ⊕ q̇ dt` with rbd's [`osid_rbd::integrate`] (on SE(3) for the free-flyer).
//!
//! A solve allocates nothing once the stack and its row counts are those of the last solve.
use crate::controller::levels::Levels;
use crate::controller::report::{status, task_reports};
use crate::controller::{damping_of, has_nan, SolveStatus, TaskEntry, TaskReport};
use crate::error::TaskError;
use crate::formulation::RowMap;
use crate::task::{ContactLayout, Space, Task, TaskContext, TaskRows};
use crate::tasks::{JointPositionLimits, JointVelocityLimits};
use nalgebra::DVector;
use osid_hqp::ActiveSetSolver;
use osid_rbd::{Data, Model};
use std::sync::Arc;

/// Name of the position-bounds task the mode pushes at the top priority.
pub const POSITION_BOUNDS: &str = "position bounds";
/// Name of the velocity-limits task (pushed when [`KinematicOptions::velocity_limits`] is set).
pub const VELOCITY_LIMITS: &str = "velocity limits";

/// Settings of the kinematic mode.
#[derive(Clone, Debug)]
pub struct KinematicOptions {
    /// The step `dt` (s) of `q ⊕ q̇ dt`: the bounds are met at the end of it.
    pub dt: f64,
    /// Joint position bounds at the top priority (default on).
    pub position_bounds: bool,
    /// The bounds are shrunk by this margin (rad or m) on each side (at most a quarter of the range).
    pub bound_margin: f64,
    /// Velocity limits at the top priority, as this fraction of the URDF limits (default none).
    pub velocity_limits: Option<f64>,
    /// A level counts as infeasible when its slack norm exceeds this (scaled by 1 + its largest bound).
    pub infeasibility_tol: f64,
    pub hqp: osid_hqp::Options,
}

impl Default for KinematicOptions {
    fn default() -> Self {
        KinematicOptions { dt: 1e-2, position_bounds: true, bound_margin: 0.0, velocity_limits: None, infeasibility_tol: 1e-7, hqp: osid_hqp::Options::default() }
    }
}

/// Result of [`Kinematic::solve`].
#[derive(Clone, Debug, Default)]
pub struct KinematicOutput {
    pub qdot: DVector<f64>,
    pub tasks: Vec<TaskReport>,
    pub status: Option<SolveStatus>,
    pub iterations: usize,
}

/// How a task's rows are scaled: its gain fraction `λ` (`k = λ/dt`) and its weight within its level.
#[derive(Clone, Copy, Debug)]
struct Scaling {
    gain: f64,
    weight: f64,
}

/// The kinematic stack of tasks (see the module doc).
pub struct Kinematic {
    model: Arc<Model>,
    data: Data,
    options: KinematicOptions,
    tasks: Vec<TaskEntry>,
    scaling: Vec<Scaling>,
    levels: Levels,
    solver: Option<ActiveSetSolver>,
    /// `v = 0` handed to the tasks, the empty contact layout, and `q̇ dt`.
    zero_v: Vec<f64>,
    layout: ContactLayout,
    step_v: Vec<f64>,
    q_next: Vec<f64>,
    out: KinematicOutput,
    infeasible_spare: Vec<(i32, Vec<String>, f64)>,
    level_damping: Vec<(i32, f64)>,
}

impl Kinematic {
    /// The mode with its top priority (`i32::MIN`): the position bounds, and the velocity limits
    /// when asked for.
    pub fn new(model: Arc<Model>, options: KinematicOptions) -> Result<Kinematic, TaskError> {
        if !(options.dt > 0.0 && options.dt.is_finite()) {
            return Err(TaskError::InvalidTask { task: "kinematic mode".into(), reason: format!("dt must be finite and > 0, got {}", options.dt) });
        }
        let (nq, nv) = (model.nq, model.nv);
        let mut k = Kinematic {
            data: model.create_data(),
            model,
            tasks: vec![],
            scaling: vec![],
            levels: Levels::new(),
            solver: None,
            zero_v: vec![0.0; nv],
            layout: ContactLayout::default(),
            step_v: vec![0.0; nv],
            q_next: vec![0.0; nq],
            out: KinematicOutput::default(),
            infeasible_spare: vec![],
            level_damping: vec![],
            options,
        };
        if k.options.position_bounds {
            let mut b = JointPositionLimits::new(POSITION_BOUNDS);
            b.margin = k.options.bound_margin;
            k.push_task(Box::new(b), i32::MIN)?;
        }
        if let Some(s) = k.options.velocity_limits {
            let mut v = JointVelocityLimits::new(VELOCITY_LIMITS);
            v.scale = s;
            k.push_task(Box::new(v), i32::MIN)?;
        }
        Ok(k)
    }

    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }
    pub fn options(&self) -> &KinematicOptions {
        &self.options
    }
    /// The rbd workspace at the last solved configuration (placements, CoM and its Jacobian).
    pub fn data(&self) -> &Data {
        &self.data
    }
    pub fn output(&self) -> &KinematicOutput {
        &self.out
    }

    /// Pushes a motion task at `priority` (lower number = higher priority) with gain fraction 1
    /// and weight 1. Torque and force tasks have no kinematic form and are refused.
    pub fn push_task(&mut self, mut task: Box<dyn Task>, priority: i32) -> Result<(), TaskError> {
        if self.tasks.iter().any(|t| t.task.name() == task.name()) {
            return Err(TaskError::DuplicateTask(task.name().to_string()));
        }
        if task.space() != Space::Motion {
            return Err(TaskError::InvalidTask { task: task.name().to_string(), reason: "the kinematic mode takes motion tasks only".into() });
        }
        task.check(&self.model)?;
        self.tasks.push(TaskEntry { priority, task, rows: TaskRows::default() });
        self.scaling.push(Scaling { gain: 1.0, weight: 1.0 });
        Ok(())
    }
    /// Removes a task by name and returns it.
    pub fn remove_task(&mut self, name: &str) -> Result<Box<dyn Task>, TaskError> {
        let i = self.index(name)?;
        self.scaling.remove(i);
        Ok(self.tasks.remove(i).task)
    }
    pub fn task_mut(&mut self, name: &str) -> Result<&mut Box<dyn Task>, TaskError> {
        let i = self.index(name)?;
        Ok(&mut self.tasks[i].task)
    }
    pub fn task_names(&self) -> Vec<(String, i32)> {
        self.tasks.iter().map(|t| (t.task.name().to_string(), t.priority)).collect()
    }
    /// The task's gain fraction `λ > 0`: its rows ask `ė* = ṡ* − (λ/dt) e`.
    pub fn set_gain(&mut self, name: &str, gain: f64) -> Result<(), TaskError> {
        self.set_scaling(name, "gain", gain, |s, v| s.gain = v)
    }
    /// The task's weight `w > 0` within its level: its rows (and their slack) are scaled by `w`,
    /// so a level minimizes `Σ w_i² ‖J_i q̇ − ė*_i‖²` over its tasks (a weighted sum as in (4.1)).
    pub fn set_weight(&mut self, name: &str, weight: f64) -> Result<(), TaskError> {
        self.set_scaling(name, "weight", weight, |s, v| s.weight = v)
    }
    fn set_scaling(&mut self, name: &str, what: &str, value: f64, set: fn(&mut Scaling, f64)) -> Result<(), TaskError> {
        let i = self.index(name)?;
        if !(value > 0.0 && value.is_finite()) {
            return Err(TaskError::InvalidTask { task: name.into(), reason: format!("{what} must be finite and > 0, got {value}") });
        }
        set(&mut self.scaling[i], value);
        Ok(())
    }
    /// Solves the level of `priority` in damped least squares (as
    /// [`Controller::set_level_damping`](crate::Controller::set_level_damping)): near a
    /// singular configuration (a stretched arm) the strict least-squares `q̇` grows without bound.
    pub fn set_level_damping(&mut self, priority: i32, d: f64) -> Result<(), TaskError> {
        if !(d.is_finite() && d >= 0.0) {
            return Err(TaskError::InvalidTask { task: format!("priority {priority}"), reason: format!("level damping must be finite and ≥ 0, got {d}") });
        }
        self.level_damping.retain(|(p, _)| *p != priority);
        if d > 0.0 {
            self.level_damping.push((priority, d));
        }
        Ok(())
    }
    fn index(&self, name: &str) -> Result<usize, TaskError> {
        self.tasks.iter().position(|t| t.task.name() == name).ok_or_else(|| TaskError::UnknownTask(name.into()))
    }

    /// `q̇` at configuration `q` and time `t`: the kinematics, each task's velocity rows, the
    /// hierarchy, its solve (warm-started from the last one) and the reports.
    pub fn solve(&mut self, q: &[f64], t: f64) -> Result<&KinematicOutput, TaskError> {
        self.model.check_q(q)?;
        if !t.is_finite() {
            return Err(TaskError::NonFinite("t"));
        }
        self.kinematics(q)?;
        self.task_rows(q, t)?;
        self.assemble()?;
        let mut solver = match self.solver.take() {
            Some(s) => s,
            None => ActiveSetSolver::new(&self.levels.hier, self.options.hqp),
        };
        let solved = solver.solve(&self.levels.hier).map(|sol| self.report(sol));
        self.solver = Some(solver);
        solved?;
        Ok(&self.out)
    }

    /// [`solve`](Self::solve) at `q`, then `q ← q ⊕ q̇ dt`.
    pub fn step(&mut self, q: &mut [f64], t: f64) -> Result<&KinematicOutput, TaskError> {
        self.solve(q, t)?;
        let dt = self.options.dt;
        for (s, v) in self.step_v.iter_mut().zip(self.out.qdot.iter()) {
            *s = v * dt;
        }
        osid_rbd::integrate(&self.model, q, &self.step_v, &mut self.q_next)?;
        q.copy_from_slice(&self.q_next);
        Ok(&self.out)
    }

    /// Placements (velocities zero), subtree CoMs and the CoM Jacobian.
    fn kinematics(&mut self, q: &[f64]) -> Result<(), TaskError> {
        osid_rbd::forward_kinematics_v(&self.model, &mut self.data, q, &self.zero_v)?;
        osid_rbd::jacobian_com_from_placements(&self.model, &mut self.data);
        Ok(())
    }

    /// Each task's rows over `q̇`, scaled by its weight, checked for shape and NaN bounds.
    fn task_rows(&mut self, q: &[f64], t: f64) -> Result<(), TaskError> {
        let m = &*self.model;
        let dt = self.options.dt;
        let ctx = TaskContext { model: m, data: &self.data, q, v: &self.zero_v, t, dt, contacts: &self.layout, previous: &[] };
        for (te, sc) in self.tasks.iter_mut().zip(&self.scaling) {
            te.task.compute_velocity(&ctx, sc.gain / dt, &mut te.rows)?;
            if te.rows.a.ncols() != m.nv {
                return Err(TaskError::WrongDimension { task: te.task.name().into(), what: "task rows (columns)", expected: m.nv, got: te.rows.a.ncols() });
            }
            if has_nan(te.rows.lo.as_slice()) || has_nan(te.rows.hi.as_slice()) {
                return Err(TaskError::NonFinite("task rows"));
            }
            if sc.weight != 1.0 {
                te.rows.a *= sc.weight;
                te.rows.lo *= sc.weight;
                te.rows.hi *= sc.weight;
            }
        }
        Ok(())
    }

    /// One level per priority over `q̇ = x` (an empty level 0: the bounds are the top priority's tasks).
    fn assemble(&mut self) -> Result<(), TaskError> {
        let lv = &mut self.levels;
        lv.shape(&self.tasks, self.model.nv, 0);
        lv.write_task_levels(&self.tasks, |_| RowMap::Select(0))?;
        for (li, &p) in lv.prios.iter().enumerate() {
            lv.hier.set_damping(li + 1, damping_of(&self.level_damping, p))?;
        }
        Ok(())
    }

    fn report(&mut self, sol: &osid_hqp::Solution) {
        let out = &mut self.out;
        if out.qdot.len() != sol.x.len() {
            out.qdot = DVector::zeros(sol.x.len());
        }
        out.qdot.as_mut_slice().copy_from_slice(&sol.x);
        out.iterations = sol.iterations;
        let mut infeasible = match out.status.take() {
            Some(SolveStatus::Infeasible(v)) => v,
            _ => std::mem::take(&mut self.infeasible_spare),
        };
        let mut ninf = 0;
        task_reports(&self.levels, &self.tasks, sol, self.options.infeasibility_tol, &mut out.tasks, &mut infeasible, &mut ninf);
        out.status = Some(status(sol, infeasible, ninf, &mut self.infeasible_spare));
    }
}
