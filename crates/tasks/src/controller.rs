//! The controller: contacts and a stack of prioritized tasks in, `(q̈, τ, f)` out, each tick.
//!
//! Hierarchy handed to osid-hqp: level 0 holds the dynamics and contact conditions of the chosen
//! [`Formulation`]; then one level per distinct task priority (lower number = higher priority),
//! the tasks of a priority stacked; the solver's final regularization `min ‖x‖²` resolves what
//! is left (end the stack with a posture / force-regularization task to make it explicit).
use crate::contact::{Contact, Ramp};
use crate::contact_rows::ContactRows;
use crate::error::TaskError;
use crate::formulation::{Formulation, MapInputs, Maps};
use crate::task::{ContactLayout, Space, Task, TaskContext, TaskRows};
use nalgebra::{DMatrix, DVector, Vector3};
use osid_hqp::{ActiveSetSolver, Hierarchy};
use osid_rbd::{Data, Model};
use std::sync::Arc;
use std::time::Instant;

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
    pub hqp: osid_hqp::Options,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        ControllerOptions {
            formulation: Formulation::Reduced,
            dt: 1e-3,
            rank_tol: 1e-10,
            infeasibility_tol: 1e-7,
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

struct TaskEntry {
    priority: i32,
    task: Box<dyn Task>,
    rows: TaskRows,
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

/// The inverse-dynamics stack-of-tasks controller.
pub struct Controller {
    model: Arc<Model>,
    data: Data,
    pub options: ControllerOptions,
    contacts: Vec<ContactEntry>,
    tasks: Vec<TaskEntry>,
    maps: Maps,
    hier: Hierarchy,
    solver: Option<ActiveSetSolver>,
    out: ControlOutput,
    // workspace
    c: DMatrix<f64>,
    d: DVector<f64>,
    jf: DMatrix<f64>,
    b: DVector<f64>,
    ne_a: DMatrix<f64>,
    ne_b: DVector<f64>,
    layout: ContactLayout,
    buf_a: Vec<f64>,
    buf_lo: Vec<f64>,
    buf_hi: Vec<f64>,
    level_tasks: Vec<(i32, Vec<(usize, usize, usize)>)>, // priority, (task index, row offset, rows)
    last_t: f64,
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
            maps: Maps::default(),
            hier: Hierarchy::new(0),
            solver: None,
            out: ControlOutput::default(),
            c: DMatrix::zeros(0, 0),
            d: DVector::zeros(0),
            jf: DMatrix::zeros(0, 0),
            b: DVector::zeros(0),
            ne_a: DMatrix::zeros(0, 0),
            ne_b: DVector::zeros(0),
            layout: ContactLayout::default(),
            buf_a: vec![],
            buf_lo: vec![],
            buf_hi: vec![],
            level_tasks: vec![],
            last_t: 0.0,
        }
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

    /// One control tick at state `(q, v)` and time `t`.
    pub fn solve(&mut self, q: &[f64], v: &[f64], t: f64) -> Result<&ControlOutput, TaskError> {
        let t_start = Instant::now();
        let model = self.model.clone();
        let m = &*model;
        m.check_q(q)?;
        m.check_v("v", v)?;
        if !t.is_finite() {
            return Err(TaskError::NonFinite("t"));
        }
        self.last_t = t;
        // Finished removal ramps drop their contact.
        self.contacts.retain(|c| !c.ramp.finished_removal(t));
        let nv = m.nv;
        let na = m.n_actuated();
        // --- rigid-body quantities
        osid_rbd::crba(m, &mut self.data, q)?;
        let b = osid_rbd::nonlinear_effects(m, &mut self.data, q, v)?;
        self.b = DVector::from_column_slice(b);
        let reduced = self.options.formulation != Formulation::Full;
        if reduced {
            osid_rbd::ltdl_factorize(m, &mut self.data)?;
        }
        osid_rbd::center_of_mass_drift(m, &mut self.data, q, v)?;
        osid_rbd::jacobian_com_from_placements(m, &mut self.data);
        let t_rbd = t_start.elapsed();
        // --- contacts
        let mut mc = 0;
        let mut nf = 0;
        for ce in self.contacts.iter_mut() {
            let cap = ce.ramp.cap(t);
            ce.rows.update(m, &self.data, &ce.contact, ce.frame_id, cap, nf);
            mc += ce.rows.c.nrows();
            nf += ce.rows.jf.nrows();
        }
        self.c = DMatrix::zeros(mc, nv);
        self.d = DVector::zeros(mc);
        self.jf = DMatrix::zeros(nf, nv);
        self.layout.slots.clear();
        self.layout.nf = nf;
        let (mut rc, mut rf) = (0, 0);
        for ce in &self.contacts {
            let r = &ce.rows;
            self.c.rows_mut(rc, r.c.nrows()).copy_from(&r.c);
            for (i, x) in r.d.iter().enumerate() {
                self.d[rc + i] = *x;
            }
            self.jf.rows_mut(rf, r.jf.nrows()).copy_from(&r.jf);
            rc += r.c.nrows();
            rf += r.jf.nrows();
            self.layout.slots.push(r.slot.clone());
        }
        let t_contacts = t_start.elapsed();
        // --- maps x → (q̈, τ, f)
        match self.options.formulation {
            Formulation::Full => self.maps.build_full(nv, na, nf),
            f => {
                let inp = MapInputs { model: m, data: &self.data, c: &self.c, d: &self.d, jf: &self.jf, b: &self.b, rank_tol: self.options.rank_tol };
                self.maps.build_reduced(&inp, f == Formulation::ReducedExplicitForce, &mut self.ne_a, &mut self.ne_b)?;
            }
        }
        let n = self.maps.n;
        let t_maps = t_start.elapsed();
        // --- task rows
        {
            let ctx = TaskContext { model: m, data: &self.data, q, v, t, dt: self.options.dt, contacts: &self.layout };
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
                if te.rows.a.iter().chain(te.rows.lo.iter()).chain(te.rows.hi.iter()).any(|x| x.is_nan()) {
                    return Err(TaskError::NonFinite("task rows"));
                }
            }
        }
        let t_tasks = t_start.elapsed();
        // --- hierarchy
        self.hier = Hierarchy::new(n);
        // Level 0: dynamics and contacts.
        let maps = &self.maps;
        // Row-major copies of the maps (rows of Q, T, F as contiguous slices) for the assembly.
        let (qt, tt, ft) = (maps.q.transpose(), maps.t.transpose(), maps.f.transpose());
        {
            let (a, lo, hi) = (&mut self.buf_a, &mut self.buf_lo, &mut self.buf_hi);
            a.clear();
            lo.clear();
            hi.clear();
            let mut push_row = |row: &[f64], l: f64, h: f64| {
                a.extend_from_slice(row);
                lo.push(l);
                hi.push(h);
            };
            let mut row = vec![0.0; n];
            match self.options.formulation {
                Formulation::Full => {
                    // M q̈ − Sᵀτ − J_fᵀ f = −b
                    for i in 0..nv {
                        row.fill(0.0);
                        for j in 0..nv {
                            row[j] = self.data.M[(i, j)];
                        }
                        if i >= nv - na {
                            row[nv + i - (nv - na)] = -1.0;
                        }
                        for k in 0..nf {
                            row[nv + na + k] = -self.jf[(k, i)];
                        }
                        push_row(&row, -self.b[i], -self.b[i]);
                    }
                    // C q̈ = −d
                    for i in 0..mc {
                        row.fill(0.0);
                        for j in 0..nv {
                            row[j] = self.c[(i, j)];
                        }
                        push_row(&row, -self.d[i], -self.d[i]);
                    }
                }
                Formulation::ReducedExplicitForce => {
                    for i in 0..6 {
                        for j in 0..n {
                            row[j] = self.ne_a[(i, j)];
                        }
                        push_row(&row, self.ne_b[i], self.ne_b[i]);
                    }
                }
                Formulation::Reduced => {}
            }
            // Force rows: A_f,c f ∈ [lo, hi] with f = F x + f0.
            let mut off = 0;
            for ce in &self.contacts {
                let r = &ce.rows;
                let k3 = r.jf.nrows();
                for i in 0..r.af.nrows() {
                    row.fill(0.0);
                    let mut shift = 0.0;
                    for c in 0..k3 {
                        let w = r.af[(i, c)];
                        if w == 0.0 {
                            continue;
                        }
                        let src = &ft.as_slice()[(off + c) * n..(off + c + 1) * n];
                        for (x, y) in row.iter_mut().zip(src) {
                            *x += w * y;
                        }
                        shift += w * maps.f0[off + c];
                    }
                    let fscale = maps.f.amax().max(1e-300);
                    if row.iter().map(|x| x * x).sum::<f64>().sqrt() <= 1e-10 * fscale {
                        row.fill(0.0);
                    }
                    push_row(&row, r.lo[i] - shift, r.hi[i] - shift);
                }
                off += k3;
            }
            let m0 = lo.len();
            self.hier.push_level_row_major(m0, a, lo, hi, "contacts")?;
        }
        // Task levels.
        let mut prios: Vec<i32> = self.tasks.iter().map(|t| t.priority).collect();
        prios.sort_unstable();
        prios.dedup();
        self.level_tasks.clear();
        for &p in &prios {
            let (a, lo, hi) = (&mut self.buf_a, &mut self.buf_lo, &mut self.buf_hi);
            a.clear();
            lo.clear();
            hi.clear();
            let mut members = vec![];
            for (ti, te) in self.tasks.iter().enumerate() {
                if te.priority != p {
                    continue;
                }
                let (map, map0) = match te.task.space() {
                    Space::Motion => (&qt, &maps.q0),
                    Space::Torque => (&tt, &maps.t0),
                    Space::Force => (&ft, &maps.f0),
                };
                members.push((ti, lo.len(), te.rows.rows()));
                let map_scale = map.amax().max(1e-300);
                let ra = &te.rows.a;
                for i in 0..te.rows.rows() {
                    // Row i of A·map, skipping A's zeros (joint-space rows have a single one).
                    let start = a.len();
                    a.resize(start + n, 0.0);
                    let mut shift = 0.0;
                    let mut rn2 = 0.0;
                    for c in 0..ra.ncols() {
                        let w = ra[(i, c)];
                        if w == 0.0 {
                            continue;
                        }
                        rn2 += w * w;
                        shift += w * map0[c];
                        let src = &map.as_slice()[c * n..(c + 1) * n];
                        for (x, y) in a[start..start + n].iter_mut().zip(src) {
                            *x += w * y;
                        }
                    }
                    // A row that the map sends to (numerically) zero — e.g. a task direction fixed
                    // by a contact, which the reduced variables cannot move — is exactly zero:
                    // rounding noise must not become a constraint direction when frozen.
                    let xn = a[start..].iter().map(|x| x * x).sum::<f64>().sqrt();
                    if xn <= 1e-10 * rn2.sqrt() * map_scale {
                        a[start..].fill(0.0);
                    }
                    lo.push(te.rows.lo[i] - shift);
                    hi.push(te.rows.hi[i] - shift);
                }
            }
            let name = format!("priority {p}");
            self.hier.push_level_row_major(lo.len(), a, lo, hi, &name)?;
            self.level_tasks.push((p, members));
        }
        let t_form = t_start.elapsed();
        // --- solve
        let solver = match &mut self.solver {
            Some(s) => s,
            None => self.solver.insert(ActiveSetSolver::new(&self.hier, self.options.hqp)),
        };
        let sol = solver.solve(&self.hier)?;
        let t_solve = t_start.elapsed();
        let x = DVector::from_column_slice(&sol.x);
        // --- outputs
        let out = &mut self.out;
        out.qdd = &maps.q * &x + &maps.q0;
        out.tau = &maps.t * &x + &maps.t0;
        out.f = &maps.f * &x + &maps.f0;
        out.iterations = sol.iterations;
        out.n_variables = n;
        out.contact_slack = sol.slack_norms[0];
        out.contacts.clear();
        let mut off = 0;
        for ce in &self.contacts {
            let s = &ce.rows.slot;
            let np = s.num_points;
            let forces: Vec<Vector3<f64>> = (0..np).map(|k| Vector3::new(out.f[off + 3 * k], out.f[off + 3 * k + 1], out.f[off + 3 * k + 2])).collect();
            let origin = osid_rbd::frame_placement(m, &self.data, ce.frame_id).translation;
            let force = forces.iter().sum::<Vector3<f64>>();
            let moment = s.points.iter().zip(&forces).map(|(p, f)| (p - origin).cross(f)).sum::<Vector3<f64>>();
            out.contacts.push(ContactForce {
                name: s.name.clone(),
                normal_forces: forces.iter().map(|f| f.dot(&s.normal)).collect(),
                points: s.points.clone(),
                forces,
                force,
                moment,
                cap: ce.ramp.cap(t),
            });
            off += 3 * np;
        }
        out.tasks.clear();
        let mut infeasible = vec![];
        let tol = self.options.infeasibility_tol;
        let lvl0_scale = 1.0 + self.hier.level(0).lo().iter().chain(self.hier.level(0).hi()).filter(|v| v.is_finite()).fold(0.0f64, |a, b| a.max(b.abs()));
        if sol.slack_norms[0] > tol * lvl0_scale {
            infeasible.push((i32::MIN, self.contacts.iter().map(|c| c.contact.name.clone()).collect(), sol.slack_norms[0]));
        }
        for (li, (p, members)) in self.level_tasks.iter().enumerate() {
            let slack = &sol.slacks[li + 1];
            let lvl = self.hier.level(li + 1);
            let scale = 1.0 + lvl.lo().iter().chain(lvl.hi()).filter(|v| v.is_finite()).fold(0.0f64, |a, b| a.max(b.abs()));
            let mut names = vec![];
            for &(ti, r0, nr) in members {
                let te = &self.tasks[ti];
                let s: Vec<f64> = slack[r0..r0 + nr].to_vec();
                let sn = s.iter().map(|x| x * x).sum::<f64>().sqrt();
                let active = sol.active[li + 1].iter().filter(|a| a.row >= r0 && a.row < r0 + nr).count();
                if sn > tol * scale {
                    names.push(te.task.name().to_string());
                }
                out.tasks.push(TaskReport { name: te.task.name().into(), priority: *p, slack: s, slack_norm: sn, active_rows: active, error: te.task.error().to_vec() });
            }
            if !names.is_empty() {
                infeasible.push((*p, names, sol.slack_norms[li + 1]));
            }
        }
        out.status = Some(if sol.status == osid_hqp::Status::IterationLimit {
            SolveStatus::IterationLimit
        } else if infeasible.is_empty() {
            SolveStatus::Optimal
        } else {
            SolveStatus::Infeasible(infeasible)
        });
        let total = t_start.elapsed();
        out.timings = Timings {
            rbd_us: t_rbd.as_secs_f64() * 1e6,
            contacts_us: (t_contacts - t_rbd).as_secs_f64() * 1e6,
            maps_us: (t_maps - t_contacts).as_secs_f64() * 1e6,
            tasks_us: (t_tasks - t_maps).as_secs_f64() * 1e6,
            assembly_us: (t_form - t_tasks).as_secs_f64() * 1e6,
            formulation_us: (t_form - t_rbd).as_secs_f64() * 1e6,
            solve_us: (t_solve - t_form).as_secs_f64() * 1e6,
            total_us: total.as_secs_f64() * 1e6,
        };
        Ok(&self.out)
    }

    /// The stacked contact Jacobian `J_f` and `b` of the last solve (for residual checks).
    pub fn last_jf(&self) -> &DMatrix<f64> {
        &self.jf
    }
    pub fn last_b(&self) -> &DVector<f64> {
        &self.b
    }
    /// Contact motion rows `C` and drifts `d` of the last solve (`C q̈ + d = 0`).
    pub fn last_contact_rows(&self) -> (&DMatrix<f64>, &DVector<f64>) {
        (&self.c, &self.d)
    }
    /// The hierarchy of the last solve (e.g. to check it with the Clarabel cascade).
    pub fn last_hierarchy(&self) -> &Hierarchy {
        &self.hier
    }
    pub fn last_maps(&self) -> &Maps {
        &self.maps
    }
}
