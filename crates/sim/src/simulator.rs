//! The native time stepper: [`Simulator`].
//!
//! One call of [`Simulator::step`] advances `dt` in `substeps` equal substeps of `h = dt/substeps`.
//! Each substep:
//! 1. forward kinematics, collision detection (contact candidates within the margin `δ`);
//! 2. `M = crba(q)` (+ `h K_d + h² K_p` on the actuated diagonal in PD-servo mode), `M = LᵀDL`,
//!    `b = rnea(q, v, 0)`;
//! 3. free velocity `v_free = v + h M⁻¹ (τ − b)`, `τ` including `J_pᵀ F` of the external forces
//!    ([`Simulator::set_external_forces`], [`crate::external`]);
//! 4. contacts: `Jᵀ` (nv × 3m), `c₀ = J v_free`, `Gᵀ = Bᵀ Jᵀ`, `W = G Gᵀ`, PGS
//!    ([`crate::contact_solver`]) with the normal targets
//!    `bₙ = −φ/h` for a gap `φ > 0` (speculative: may close the gap, never cross it) and
//!    `bₙ = erp · max(−φ − slop, 0) / h` for a penetration (Baumgarte-style position correction);
//!    then `v⁺ = v_free + B Gᵀ λ`;
//! 5. `q⁺ = q ⊕ h v⁺` (semi-implicit / symplectic Euler), and a finiteness check.
//!
//! With [`Integrator::Rk4WhenContactFree`], a torque-mode substep without any contact candidate is
//! instead one RKMK4 step ([`crate::dynamics::rkmk4_step`]); substeps with contacts are unchanged.
//!
//! Control modes ([`ControlMode`]): the input of [`Simulator::step`] (length = number of
//! actuated dofs) is a joint torque (`Torque`), a feed-forward torque added to an implicit joint
//! PD servo (`PdServo`: `τ = τ_ff + K_p (q_ref − q⁺) + K_d (v_ref − v⁺)`, solved implicitly in
//! `v⁺`), or a commanded joint acceleration that is double-integrated while the free-flyer obeys
//! the dynamics and the contacts (`Kinematic`, HRP-2-like high-gain position control).
use crate::collision::{CollisionWorld, ContactPoint, RobotShape, Vec3};
use crate::contact_solver::{PgsOptions, PgsResult, PgsWork, solve_pgs};
use crate::dynamics::{Rk4Work, SupportDofs, contact_jacobian_t, delassus, rkmk4_step, tangent_basis};
use crate::error::{Result, SimError};
use crate::external::{self, ExternalForce};
use crate::scene::Scene;
use crate::sensors::{self, Contact};
use nalgebra::{DMatrix, Matrix6, Vector6};
use osid_rbd::{Data, Force, Model, Motion};

/// Time integration scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Semi-implicit (symplectic) Euler: `v⁺ = v + h M⁻¹(τ − b) + M⁻¹Jᵀλ`, `q⁺ = q ⊕ h v⁺`.
    #[default]
    SemiImplicitEuler,
    /// RKMK4 on contact-free torque-mode substeps, semi-implicit Euler otherwise.
    Rk4WhenContactFree,
}

/// What the input vector of [`Simulator::step`] means.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum ControlMode {
    /// Joint torques.
    #[default]
    Torque,
    /// Implicit joint PD servo around [`Simulator::set_pd_target`] plus the input as feed-forward.
    PdServo { kp: Vec<f64>, kd: Vec<f64> },
    /// The input is a commanded joint acceleration, double-integrated exactly (kinematic joints);
    /// the free-flyer follows the dynamics with contacts.
    Kinematic,
}

/// Contact model parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactOptions {
    /// Prediction margin δ (m): candidates with gap ≤ δ enter the solver (speculative contacts).
    pub margin: f64,
    /// Baumgarte position-correction factor per substep (0 = none, 1 = full correction).
    pub erp: f64,
    /// Penetration allowed without correction (m).
    pub slop: f64,
    /// Warm-start the solver with last substep's impulses of matched contacts.
    pub warm_start: bool,
    pub pgs: PgsOptions,
}

impl Default for ContactOptions {
    fn default() -> Self {
        ContactOptions { margin: 0.005, erp: 0.2, slop: 0.0, warm_start: true, pgs: PgsOptions::default() }
    }
}

/// Simulator options.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    /// Control period (s) of one [`Simulator::step`].
    pub dt: f64,
    /// Internal substeps per step (collision detection and contact solve in each).
    pub substeps: usize,
    /// Gravity (world, m/s²); `None` keeps the model's (−9.81 z).
    pub gravity: Option<[f64; 3]>,
    pub integrator: Integrator,
    pub mode: ControlMode,
    pub contact: ContactOptions,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            dt: 1e-3,
            substeps: 1,
            gravity: None,
            integrator: Integrator::SemiImplicitEuler,
            mode: ControlMode::Torque,
            contact: ContactOptions::default(),
        }
    }
}

/// Summary of the last step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepInfo {
    /// Number of completed steps.
    pub step: u64,
    pub time: f64,
    /// Contacts of the last substep (candidates within the margin).
    pub contacts: usize,
    /// Contacts carrying a positive normal force.
    pub active_contacts: usize,
    /// PGS sweeps of the last substep and whether it met its tolerance.
    pub solver_iterations: usize,
    pub solver_converged: bool,
    /// Whether the last substep's impulses are the sticking polish's (`contact_solver`).
    pub solver_polished: bool,
    /// Largest penetration depth (m, ≥ 0) at detection in the last substep.
    pub max_penetration: f64,
}

struct WarmEntry {
    shape: usize,
    object: usize,
    local_point: Vec3,
    impulse: Vec3,
}

/// The native simulator.
pub struct Simulator {
    model: Model,
    data: Data,
    collision: CollisionWorld,
    options: SimOptions,
    q: Vec<f64>,
    v: Vec<f64>,
    time: f64,
    steps: u64,
    nff: usize,
    q_ref: Vec<f64>,
    v_ref: Vec<f64>,
    info: StepInfo,
    contacts: Vec<Contact>,
    applied_tau: Vec<f64>,
    /// Forces on bodies applied in every substep ([`Simulator::set_external_forces`]).
    external: Vec<ExternalForce>,
    // scratch
    cand: Vec<ContactPoint>,
    warm: Vec<WarmEntry>,
    tau_full: Vec<f64>,
    rhs: Vec<f64>,
    vfree: Vec<f64>,
    qnext: Vec<f64>,
    dq: Vec<f64>,
    jt: DMatrix<f64>,
    w: DMatrix<f64>,
    c0: Vec<f64>,
    cvel: Vec<f64>,
    lambda: Vec<f64>,
    bias: Vec<f64>,
    mu: Vec<f64>,
    frames: Vec<[Vec3; 3]>,
    /// `B Gᵀ λ`, the contact impulses' velocity change.
    dv: Vec<f64>,
    support_dofs: SupportDofs,
    pgs: PgsWork,
    rk4: Rk4Work,
}

impl Simulator {
    /// Builds a simulator for `model` (with a free-flyer or fixed base) in `scene`. The state is
    /// the neutral configuration at rest; call [`Simulator::set_state`].
    pub fn new(model: Model, scene: &Scene, options: SimOptions) -> Result<Simulator> {
        let mut model = model;
        if !(options.dt > 0.0 && options.dt.is_finite()) {
            return Err(SimError::InvalidOption(format!("dt = {} must be > 0", options.dt)));
        }
        if options.substeps == 0 {
            return Err(SimError::InvalidOption("substeps must be >= 1".into()));
        }
        let c = &options.contact;
        if !(c.margin >= 0.0 && c.erp >= 0.0 && c.erp <= 1.0 && c.slop >= 0.0 && c.pgs.compliance >= 0.0) {
            return Err(SimError::InvalidOption("contact: need margin, slop, compliance >= 0 and erp in [0, 1]".into()));
        }
        if let Some(g) = options.gravity {
            if g.iter().any(|x| !x.is_finite()) {
                return Err(SimError::InvalidOption("gravity must be finite".into()));
            }
            model.gravity = Motion { linear: Vec3::new(g[0], g[1], g[2]), angular: Vec3::zeros() };
        }
        let nff = if model.has_free_flyer { 6 } else { 0 };
        let na = model.nv - nff;
        if let ControlMode::PdServo { kp, kd } = &options.mode {
            for (what, x) in [("kp", kp), ("kd", kd)] {
                if x.len() != na {
                    return Err(SimError::WrongLength { what: if what == "kp" { "kp" } else { "kd" }, expected: na, got: x.len() });
                }
                if x.iter().any(|g| !(g.is_finite() && *g >= 0.0)) {
                    return Err(SimError::InvalidOption(format!("{what} gains must be finite and >= 0")));
                }
            }
        }
        let collision = CollisionWorld::new(&model, scene, options.contact.margin)?;
        let data = model.create_data();
        let q = osid_rbd::neutral(&model);
        let nv = model.nv;
        Ok(Simulator {
            data,
            collision,
            q_ref: q.clone(),
            v_ref: vec![0.0; nv],
            qnext: q.clone(),
            q,
            v: vec![0.0; nv],
            time: 0.0,
            steps: 0,
            nff,
            info: StepInfo::default(),
            contacts: Vec::new(),
            applied_tau: vec![0.0; na],
            external: Vec::with_capacity(4),
            cand: Vec::new(),
            warm: Vec::new(),
            tau_full: vec![0.0; nv],
            rhs: vec![0.0; nv],
            vfree: vec![0.0; nv],
            dq: vec![0.0; nv],
            jt: DMatrix::zeros(nv, 0),
            w: DMatrix::zeros(0, 0),
            c0: Vec::new(),
            cvel: Vec::new(),
            lambda: Vec::new(),
            bias: Vec::new(),
            mu: Vec::new(),
            frames: Vec::new(),
            dv: vec![0.0; nv],
            support_dofs: SupportDofs::default(),
            pgs: PgsWork::default(),
            rk4: Rk4Work::default(),
            options,
            model,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The rbd workspace (placements of the last substep's start are in `oMi`).
    pub fn data(&self) -> &Data {
        &self.data
    }
    pub fn options(&self) -> &SimOptions {
        &self.options
    }
    pub fn q(&self) -> &[f64] {
        &self.q
    }
    pub fn v(&self) -> &[f64] {
        &self.v
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn info(&self) -> &StepInfo {
        &self.info
    }
    /// Number of actuated dofs (length of the input of [`Simulator::step`]).
    pub fn n_actuated(&self) -> usize {
        self.model.nv - self.nff
    }
    /// Robot collision shapes (indexed by [`Contact::shape`]).
    pub fn collision_shapes(&self) -> &[RobotShape] {
        &self.collision.robot
    }
    /// Name of scene object `k` (indexed by [`Contact::object`]).
    pub fn object_name(&self, k: usize) -> &str {
        &self.collision.env[k].name
    }
    /// The URDF link name of a contact's shape.
    pub fn contact_link(&self, c: &Contact) -> &str {
        &self.collision.robot[c.shape].link
    }
    /// Joint torques actually applied in the last substep (PD-servo mode: feed-forward + PD).
    pub fn applied_torque(&self) -> &[f64] {
        &self.applied_tau
    }

    /// Sets the state (q: nq with a unit quaternion, v: nv), resets time-dependent caches and, in
    /// PD mode, the servo target to `(q, 0)`.
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<()> {
        self.model.check_q(q)?;
        self.model.check_v("v", v)?;
        self.q.copy_from_slice(q);
        self.v.copy_from_slice(v);
        self.q_ref.copy_from_slice(q);
        self.v_ref.fill(0.0);
        self.warm.clear();
        self.contacts.clear();
        osid_rbd::forward_kinematics(&self.model, &mut self.data, &self.q)?;
        osid_rbd::update_frame_placements(&self.model, &mut self.data);
        Ok(())
    }

    /// Servo target of [`ControlMode::PdServo`] (full `q` and `v` layouts; base entries unused).
    pub fn set_pd_target(&mut self, q_ref: &[f64], v_ref: &[f64]) -> Result<()> {
        self.model.check_q(q_ref)?;
        self.model.check_v("v_ref", v_ref)?;
        self.q_ref.copy_from_slice(q_ref);
        self.v_ref.copy_from_slice(v_ref);
        Ok(())
    }

    /// Total energy `½ vᵀ M v + U(q)` of the current state.
    pub fn energy(&mut self) -> Result<f64> {
        let k = osid_rbd::kinetic_energy(&self.model, &mut self.data, &self.q, &self.v)?;
        let u = osid_rbd::potential_energy(&self.model, &mut self.data, &self.q)?;
        Ok(k + u)
    }

    /// Spatial momentum of the robot about the world origin, world axes: `Σ_i ⁰X_i* I_i v_i`.
    pub fn momentum(&mut self) -> Result<Force> {
        osid_rbd::forward_kinematics_v(&self.model, &mut self.data, &self.q, &self.v)?;
        let mut h = Force::zero();
        for i in 1..self.model.njoints {
            let hi = self.model.inertias[i].mul_motion(&self.data.v[i]);
            h += self.data.oMi[i].act_force(&hi);
        }
        Ok(h)
    }

    /// Holds `forces` (world force at a point fixed in a body) on the robot from the next step on,
    /// replacing the previous ones, until replaced or cleared: each substep adds `J_pᵀ F` to the
    /// generalized force at the substep's configuration ([`crate::external`]). A push of impulse
    /// `I` over `d` seconds is the force `I / d` held for `d`.
    pub fn set_external_forces(&mut self, forces: &[ExternalForce]) -> Result<()> {
        external::replace(&self.model, &mut self.external, forces)
    }

    /// Removes every external force.
    pub fn clear_external_forces(&mut self) {
        self.external.clear();
    }

    /// The external forces held on the robot.
    pub fn external_forces(&self) -> &[ExternalForce] {
        &self.external
    }

    /// Contacts resolved in the last substep.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Sum of the contact forces on each body that touches, as `(link name, world force)`.
    pub fn contact_forces_by_body(&self) -> Vec<(String, Vec3)> {
        let mut out: Vec<(String, Vec3)> = Vec::new();
        for c in &self.contacts {
            let name = self.contact_link(c);
            match out.iter_mut().find(|(n, _)| n == name) {
                Some((_, f)) => *f += c.force,
                None => out.push((name.to_string(), c.force)),
            }
        }
        out
    }

    /// Contact wrench of the body carrying `frame`, at `frame`, in its axes (see [`crate::sensors`]).
    pub fn ankle_wrench(&self, frame: &str) -> Result<Force> {
        let fid = self.model.frame_id(frame).map_err(|_| SimError::UnknownFrame(frame.to_string()))?;
        let f = &self.model.frames[fid];
        let omf = self.data.oMi[f.parent_joint] * f.placement;
        Ok(sensors::body_wrench(&self.contacts, f.parent_joint, &omf))
    }

    /// For each named corner frame, whether a loaded contact of its body lies within 5 mm of it.
    pub fn touching_corners(&self, frames: &[&str]) -> Result<Vec<bool>> {
        frames
            .iter()
            .map(|name| {
                let fid = self.model.frame_id(name).map_err(|_| SimError::UnknownFrame(name.to_string()))?;
                let f = &self.model.frames[fid];
                let p = (self.data.oMi[f.parent_joint] * f.placement).translation;
                Ok(sensors::corner_touches(&self.contacts, f.parent_joint, &p, 5e-3, 1e-3))
            })
            .collect()
    }

    /// Advances one control period `dt` with input `u` (see [`ControlMode`]).
    pub fn step(&mut self, u: &[f64]) -> Result<&StepInfo> {
        let na = self.n_actuated();
        if u.len() != na {
            return Err(SimError::WrongLength { what: "input (torque) vector", expected: na, got: u.len() });
        }
        if let Some(i) = u.iter().position(|x| !x.is_finite()) {
            return Err(SimError::NonFiniteInput { what: "input (torque) vector", index: i });
        }
        let h = self.options.dt / self.options.substeps as f64;
        for _ in 0..self.options.substeps {
            if let Err(e) = self.substep(u, h) {
                // A non-finite state caught by an rbd input check is a divergence of this step.
                return Err(match e {
                    SimError::Rbd(osid_rbd::RbdError::NonFiniteInput { what, .. }) => {
                        SimError::Diverged { step: self.steps + 1, time: self.time, what }
                    }
                    SimError::Rbd(osid_rbd::RbdError::NotPositiveDefinite { .. } | osid_rbd::RbdError::BadQuaternion { .. }) => {
                        SimError::Diverged { step: self.steps + 1, time: self.time, what: "q (mass matrix / quaternion)" }
                    }
                    other => other,
                });
            }
            self.time += h;
            if let Some(i) = self.q.iter().chain(self.v.iter()).position(|x| !x.is_finite()) {
                return Err(SimError::Diverged {
                    step: self.steps + 1,
                    time: self.time,
                    what: if i < self.q.len() { "q" } else { "v" },
                });
            }
        }
        self.steps += 1;
        self.info.step = self.steps;
        self.info.time = self.time;
        Ok(&self.info)
    }

    /// Runs `n` steps. `controller(t, q, v, u)` fills the input `u` before each step;
    /// `progress(info)` is called after each step and stops the rollout when it returns `false`.
    /// Returns the number of steps done.
    pub fn rollout<C, P>(&mut self, n: usize, mut controller: C, mut progress: P) -> Result<usize>
    where
        C: FnMut(f64, &[f64], &[f64], &mut [f64]),
        P: FnMut(&StepInfo) -> bool,
    {
        let mut u = vec![0.0; self.n_actuated()];
        for k in 0..n {
            controller(self.time, &self.q, &self.v, &mut u);
            self.step(&u)?;
            if !progress(&self.info) {
                return Ok(k + 1);
            }
        }
        Ok(n)
    }

    fn substep(&mut self, u: &[f64], h: f64) -> Result<()> {
        let model = &self.model;
        let nv = model.nv;
        let nff = self.nff;
        // M, b and the placements the collision detection reads, in one pass of the placements
        // (the contact-free RKMK4 step below does not use M and b).
        osid_rbd::mass_matrix_and_bias(model, &mut self.data, &self.q, &self.v)?;
        self.collision.detect(&self.data, &mut self.cand);
        let m = self.cand.len();
        self.info.contacts = m;
        self.info.max_penetration = self.cand.iter().map(|c| (-c.gap).max(0.0)).fold(0.0, f64::max);
        let kinematic = matches!(self.options.mode, ControlMode::Kinematic);

        // Generalized force.
        self.tau_full.fill(0.0);
        if !kinematic {
            self.tau_full[nff..].copy_from_slice(u);
        }
        if self.options.integrator == Integrator::Rk4WhenContactFree && m == 0 && matches!(self.options.mode, ControlMode::Torque) {
            rkmk4_step(model, &mut self.data, &mut self.q, &mut self.v, &self.tau_full, &self.external, h, &mut self.rk4)?;
            self.applied_tau.copy_from_slice(u);
            self.contacts.clear();
            self.warm.clear();
            self.info.solver_iterations = 0;
            self.info.solver_converged = true;
            self.info.active_contacts = 0;
            return Ok(());
        }

        external::add_generalized_forces(model, &self.data, &self.external, &mut self.tau_full);
        // PD servo (implicit): τ = τ_ff + Kp (q_ref − q − h v⁺) + Kd (v_ref − v⁺).
        if let ControlMode::PdServo { kp, kd } = &self.options.mode {
            osid_rbd::difference(model, &self.q, &self.q_ref, &mut self.dq)?;
            for i in 0..(nv - nff) {
                let k = nff + i;
                self.data.M[(k, k)] += h * kd[i] + h * h * kp[i];
                self.tau_full[k] += kp[i] * self.dq[k] + kd[i] * self.v_ref[k];
            }
        }
        for i in 0..nv {
            self.rhs[i] = h * (self.tau_full[i] - self.data.nle[i]);
        }
        if let ControlMode::PdServo { kp, kd } = &self.options.mode {
            for i in 0..(nv - nff) {
                let k = nff + i;
                self.rhs[k] -= (h * h * kp[i] + h * kd[i]) * self.v[k];
            }
        }

        if kinematic {
            return self.substep_kinematic(u, h, m);
        }

        osid_rbd::ltdl_factorize(model, &mut self.data)?;
        osid_rbd::minv_mul(model, &self.data, &mut self.rhs)?;
        for i in 0..nv {
            self.vfree[i] = self.v[i] + self.rhs[i];
        }
        if m > 0 {
            self.build_contact_problem(h);
            // Gᵀ = Bᵀ Jᵀ (a contact's three columns nonzero on its support dofs only, one walk of
            // the chains for the three); W = G Gᵀ.
            for cols in self.jt.as_mut_slice().chunks_exact_mut(3 * nv) {
                osid_rbd::ltdl::bt_mul_sparse_cols(&self.model, &self.data, cols)?;
            }
            delassus(&self.model, &self.cand, &self.jt, &mut self.w, &mut self.support_dofs);
            let res = self.solve();
            // v⁺ = v_free + B (Gᵀ λ).
            self.dv.fill(0.0);
            for (col, &l) in self.jt.as_slice().chunks_exact(nv).zip(&self.lambda) {
                if l != 0.0 {
                    for (d, g) in self.dv.iter_mut().zip(col) {
                        *d += g * l;
                    }
                }
            }
            osid_rbd::b_mul(&self.model, &self.data, &mut self.dv)?;
            for i in 0..nv {
                self.vfree[i] += self.dv[i];
            }
            self.finish_contacts(h, res);
        } else {
            self.no_contacts();
        }
        self.v.copy_from_slice(&self.vfree);
        if let ControlMode::PdServo { kp, kd } = &self.options.mode {
            for i in 0..(nv - nff) {
                let k = nff + i;
                self.applied_tau[i] = u[i] + kp[i] * (self.dq[k] - h * self.v[k]) + kd[i] * (self.v_ref[k] - self.v[k]);
            }
        } else {
            self.applied_tau.copy_from_slice(u);
        }
        for x in self.dq.iter_mut().zip(self.v.iter()) {
            *x.0 = h * x.1;
        }
        osid_rbd::integrate(&self.model, &self.q, &self.dq, &mut self.qnext)?;
        std::mem::swap(&mut self.q, &mut self.qnext);
        Ok(())
    }

    /// Kinematic joints: `v_j⁺ = v_j + h q̈_cmd`; the base solves
    /// `M_bb Δv_b = −h b_b − M_bj h q̈_cmd + J_bᵀ λ` (Cholesky `M_bb = L Lᵀ`, `W = J_b M_bb⁻¹ J_bᵀ`).
    fn substep_kinematic(&mut self, u: &[f64], h: f64, m: usize) -> Result<()> {
        let nv = self.model.nv;
        let nff = self.nff;
        for i in 0..(nv - nff) {
            self.vfree[nff + i] = self.v[nff + i] + h * u[i];
        }
        let mut chol = None;
        if nff == 6 {
            // rhs currently holds h (τ − b) with τ = 0.
            let mut r = Vector6::zeros();
            for a in 0..6 {
                let mut s = self.rhs[a];
                for j in 6..nv {
                    s -= self.data.M[(a, j)] * h * u[j - 6];
                }
                r[a] = s;
            }
            let mbb: Matrix6<f64> = self.data.M.fixed_view::<6, 6>(0, 0).into_owned();
            let c = mbb.cholesky().ok_or(SimError::Rbd(osid_rbd::RbdError::NotPositiveDefinite { index: 0, pivot: 0.0 }))?;
            let dvb = c.solve(&r);
            for a in 0..6 {
                self.vfree[a] = self.v[a] + dvb[a];
            }
            chol = Some(c);
        }
        if m > 0 && nff == 6 {
            self.build_contact_problem(h);
            let c = chol.as_ref().unwrap();
            // Gᵀ = L⁻¹ J_bᵀ (6 × 3m) in the top rows of `jt` (the joints' rows are not used);
            // W = G Gᵀ.
            let l = c.l();
            let mut gt = self.jt.rows_mut(0, 6);
            l.solve_lower_triangular_mut(&mut gt);
            self.w.gemm_tr(1.0, &self.jt.rows(0, 6), &self.jt.rows(0, 6), 0.0);
            let res = self.solve();
            let mut y = nalgebra::Vector6::zeros();
            for (col, &lam) in self.jt.column_iter().zip(&self.lambda) {
                y += col.fixed_rows::<6>(0) * lam;
            }
            l.transpose().solve_upper_triangular_mut(&mut y);
            for a in 0..6 {
                self.vfree[a] += y[a];
            }
            self.finish_contacts(h, res);
        } else {
            self.no_contacts();
        }
        self.v.copy_from_slice(&self.vfree);
        self.applied_tau.fill(0.0);
        for x in self.dq.iter_mut().zip(self.v.iter()) {
            *x.0 = h * x.1;
        }
        osid_rbd::integrate(&self.model, &self.q, &self.dq, &mut self.qnext)?;
        std::mem::swap(&mut self.q, &mut self.qnext);
        Ok(())
    }

    fn no_contacts(&mut self) {
        self.contacts.clear();
        self.warm.clear();
        self.info.solver_iterations = 0;
        self.info.solver_converged = true;
        self.info.active_contacts = 0;
    }

    /// Fills `jt` (Jᵀ), `c0 = J v_free`, the normal targets, μ and the warm start.
    fn build_contact_problem(&mut self, h: f64) {
        let m = self.cand.len();
        let nv = self.model.nv;
        if self.jt.ncols() != 3 * m {
            self.jt = DMatrix::zeros(nv, 3 * m);
            self.w = DMatrix::zeros(3 * m, 3 * m);
        }
        self.c0.resize(3 * m, 0.0);
        self.cvel.resize(3 * m, 0.0);
        self.lambda.resize(3 * m, 0.0);
        self.bias.resize(m, 0.0);
        self.mu.resize(m, 0.0);
        self.frames.resize(m, [Vec3::zeros(); 3]);
        let co = &self.options.contact;
        for (k, c) in self.cand.iter().enumerate() {
            let (t1, t2) = tangent_basis(&c.normal);
            let dirs = [c.normal, t1, t2];
            contact_jacobian_t(&self.model, &self.data, c.joint, &c.point, &dirs, &mut self.jt, 3 * k);
            for d in 0..3 {
                self.c0[3 * k + d] = self.jt.column(3 * k + d).dot(&nalgebra::DVectorView::from_slice(&self.vfree, nv));
            }
            self.bias[k] = if c.gap > 0.0 { -c.gap / h } else { co.erp * (-c.gap - co.slop).max(0.0) / h };
            self.mu[k] = c.friction;
            self.frames[k] = dirs;
            let mut imp = Vec3::zeros();
            if co.warm_start {
                if let Some(wm) = self
                    .warm
                    .iter()
                    .find(|w| w.shape == c.shape && w.object == c.object && (w.local_point - c.local_point).norm() < 2e-3)
                {
                    imp = wm.impulse;
                }
            }
            for d in 0..3 {
                self.lambda[3 * k + d] = dirs[d].dot(&imp);
            }
        }
    }

    fn solve(&mut self) -> PgsResult {
        let res = solve_pgs(&self.w, &self.c0, &self.bias, &self.mu, &mut self.lambda, &mut self.cvel, &self.options.contact.pgs, &mut self.pgs);
        self.info.solver_iterations = res.iterations;
        self.info.solver_converged = res.converged;
        self.info.solver_polished = res.polished;
        res
    }

    fn finish_contacts(&mut self, h: f64, _res: PgsResult) {
        self.contacts.clear();
        self.warm.clear();
        let mut active = 0;
        for (k, c) in self.cand.iter().enumerate() {
            let d = &self.frames[k];
            let imp = d[0] * self.lambda[3 * k] + d[1] * self.lambda[3 * k + 1] + d[2] * self.lambda[3 * k + 2];
            if self.lambda[3 * k] > 0.0 {
                active += 1;
            }
            self.contacts.push(Contact {
                shape: c.shape,
                object: c.object,
                joint: c.joint,
                point: c.point,
                normal: c.normal,
                gap: c.gap,
                force: imp / h,
            });
            self.warm.push(WarmEntry { shape: c.shape, object: c.object, local_point: c.local_point, impulse: imp });
        }
        self.info.active_contacts = active;
    }
}

