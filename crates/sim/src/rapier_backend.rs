//! Independent cross-check backend on rapier (`rapier3d-f64`, reduced-coordinate multibodies).
//!
//! The same URDF model and scene are rebuilt in rapier:
//! * one dynamic rigid body per osid joint (body frame = joint frame), with the osid body inertia
//!   (mass, CoM, inertia about the CoM) as its mass properties (colliders have density 0);
//! * one multibody joint per revolute joint, `local_frame1 = jointPlacement · A`,
//!   `local_frame2 = A` with `A` a rotation taking x to the joint axis and only `AngX` free, so
//!   the child's pose is `parent · jointPlacement · Rot(axis, θ)` as in osid; the root is free
//!   (free-flyer) or a fixed body; joint damping is set to 0, no limits, no motors;
//! * collision shapes from [`crate::collision`], robot–robot pairs filtered out by collision
//!   groups (as in the native backend), restitution 0, friction = the scene object's (combine
//!   rule `Multiply` with the robot's 1.0);
//! * no generalized-torque input in rapier: joint torque `τ` about the world axis `a` is applied
//!   as `+τ a` on the child body and `−τ a` on the parent, reset every step.
//!
//! State is read back in Pinocchio's layout from the body poses and velocities (joint angle from
//! the relative rotation, base twist at the base origin in the base frame).
use crate::collision::{CollisionWorld, Vec3, env_shape, robot_shape, se3_to_pose, to_glam, to_na};
use crate::error::{Result, SimError};
use crate::external::{self, ExternalForce};
use crate::scene::Scene;
use nalgebra::Matrix3;
use osid_rbd::{JointKind, Model, SE3};
use rapier3d_f64::prelude::*;

/// Rapier backend settings.
#[derive(Clone, Debug, PartialEq)]
pub struct RapierOptions {
    pub dt: f64,
    /// rapier steps per control step.
    pub substeps: usize,
    pub solver_iterations: usize,
    /// Gravity override (`None`: the model's).
    pub gravity: Option<[f64; 3]>,
    /// Solve friction in rapier's biased (penetration-correcting) pass as well (default `true`).
    /// rapier's own default (`false`) solves friction only in the relax pass, so the pass that
    /// pushes penetrations out moves contacts without friction: a resting foot creeps under a
    /// steady load. With it off, hrp2c's feet slid 16.6 / 17.3 mm while it sat in the armchair
    /// (the controller asking < 1 N tangential on 280 N); with it on, 6.0 / 6.8 mm, and the
    /// armchair passes every check on rapier (`crates/scenario/tests/armchair.rs`).
    pub friction_in_bias_pass: bool,
}

impl Default for RapierOptions {
    fn default() -> Self {
        RapierOptions { dt: 1e-3, substeps: 1, solver_iterations: 8, gravity: None, friction_in_bias_pass: true }
    }
}

/// A contact reported by rapier.
#[derive(Clone, Debug, PartialEq)]
pub struct RapierContact {
    /// osid joint (body) of the robot side.
    pub joint: usize,
    /// Robot collision shape index (as in the native [`CollisionWorld::robot`]).
    pub shape: usize,
    pub object: usize,
    /// World point and normal (environment → robot), and the force on the robot.
    pub point: Vec3,
    pub normal: Vec3,
    pub force: Vec3,
    /// Signed distance at detection (negative: penetration).
    pub gap: f64,
}

/// The rapier simulator.
pub struct RapierSim {
    model: Model,
    world: PhysicsWorld,
    /// Rigid body of each osid joint (index 0 unused).
    bodies: Vec<Option<RigidBodyHandle>>,
    /// Collider → (robot shape | scene object).
    robot_colliders: Vec<(ColliderHandle, usize, usize)>,
    env_colliders: Vec<ColliderHandle>,
    axes: Vec<Vec3>,
    substeps: usize,
    nff: usize,
    steps: u64,
    time: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    contacts: Vec<RapierContact>,
    /// Forces on bodies applied in every rapier substep ([`RapierSim::set_external_forces`]).
    external: Vec<ExternalForce>,
}

fn mat3_to_glam(r: &Matrix3<f64>) -> parry3d_f64::math::Matrix {
    use parry3d_f64::math::Vector;
    parry3d_f64::math::Matrix::from_cols(
        Vector::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]),
        Vector::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]),
        Vector::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]),
    )
}

fn pose_to_se3(p: &Pose) -> SE3 {
    let m = parry3d_f64::math::Matrix::from_quat(p.rotation);
    let c = m.to_cols_array();
    SE3 {
        rotation: Matrix3::new(c[0], c[3], c[6], c[1], c[4], c[7], c[2], c[5], c[8]),
        translation: Vec3::new(p.translation.x, p.translation.y, p.translation.z),
    }
}

/// A rotation taking x to the unit vector `a`.
fn x_to(a: &Vec3) -> Matrix3<f64> {
    let x = a.normalize();
    let (y, z) = crate::dynamics::tangent_basis(&x);
    Matrix3::from_columns(&[x, y, z])
}

impl RapierSim {
    /// Builds the rapier world from `model` and `scene`; the state is the neutral configuration.
    pub fn new(model: Model, scene: &Scene, options: RapierOptions) -> Result<RapierSim> {
        let mut model = model;
        if let Some(g) = options.gravity {
            model.gravity.linear = Vec3::new(g[0], g[1], g[2]);
        }
        if !(options.dt > 0.0) || options.substeps == 0 {
            return Err(SimError::InvalidOption("rapier: dt > 0 and substeps >= 1 required".into()));
        }
        for j in 1..model.njoints {
            match model.joints[j] {
                JointKind::Revolute { .. } | JointKind::FreeFlyer => {}
                _ => {
                    return Err(SimError::Backend(format!(
                        "rapier backend supports revolute joints and a free-flyer only (joint '{}')",
                        model.names[j]
                    )));
                }
            }
        }
        let nff = if model.has_free_flyer { 6 } else { 0 };
        let mut world = PhysicsWorld::default();
        let g = model.gravity.linear;
        world.gravity = to_glam(&g);
        world.integration_parameters.dt = options.dt / options.substeps as f64;
        world.integration_parameters.num_solver_iterations = options.solver_iterations;
        world.integration_parameters.contact_clustering = false;
        world.integration_parameters.friction_in_bias_pass = options.friction_in_bias_pass;
        // One Coulomb friction constraint per contact point, as in the native simulator (rapier's
        // default merges a manifold's friction into one constraint plus a twist).
        world.integration_parameters.friction_model = FrictionModel::Coulomb;

        let robot_groups = InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
        let env_groups = InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And);

        // Environment.
        let fixed = world.insert_body(RigidBodyBuilder::fixed());
        let mut env_colliders = Vec::new();
        for o in &scene.objects {
            let (shape, extra) = env_shape(&o.name, &o.shape)?;
            let c = ColliderBuilder::new(shape)
                .position(se3_to_pose(&(o.pose * extra)))
                .friction(o.friction)
                .friction_combine_rule(CoefficientCombineRule::Multiply)
                .restitution(0.0)
                .collision_groups(env_groups);
            env_colliders.push(world.insert_collider(c, Some(fixed)));
        }

        // Robot bodies at q = neutral.
        let q0 = osid_rbd::neutral(&model);
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(&model, &mut data, &q0)?;
        let mut bodies: Vec<Option<RigidBodyHandle>> = vec![None; model.njoints];
        if !model.has_free_flyer {
            // The universe as a fixed multibody root.
            bodies[0] = Some(world.insert_body(RigidBodyBuilder::fixed()));
        }
        let mut axes = vec![Vec3::zeros(); model.njoints];
        for j in 1..model.njoints {
            let y = &model.inertias[j];
            let mp = MassProperties::with_inertia_matrix(to_glam(&y.lever), y.mass, mat3_to_glam(&y.rotational));
            let builder = RigidBodyBuilder::dynamic().additional_mass_properties(mp).can_sleep(false);
            let h = world.insert_body(builder.pose(se3_to_pose(&data.oMi[j])));
            bodies[j] = Some(h);
            if let JointKind::Revolute { axis } = model.joints[j] {
                axes[j] = axis;
            }
        }
        // Colliders (same indexing as the native collision world).
        let cw = CollisionWorld::new(&model, &Scene::empty(), 0.0)?;
        let mut robot_colliders = Vec::new();
        for (si, rs) in cw.robot.iter().enumerate() {
            let (shape, _) = robot_shape(&model, &model.geometries[rs.geometry])?;
            let c = ColliderBuilder::new(shape)
                .position(se3_to_pose(&rs.local))
                .density(0.0)
                .friction(1.0)
                .friction_combine_rule(CoefficientCombineRule::Multiply)
                .restitution(0.0)
                .collision_groups(robot_groups);
            let h = world.insert_collider(c, bodies[rs.joint]);
            robot_colliders.push((h, si, rs.joint));
        }
        // Multibody joints.
        for j in 1..model.njoints {
            let p = model.parents[j];
            if matches!(model.joints[j], JointKind::FreeFlyer) {
                continue;
            }
            let a = x_to(&axes[j]);
            let pl = model.joint_placements[j];
            let f1 = pl * SE3 { rotation: a, translation: Vec3::zeros() };
            let f2 = SE3 { rotation: a, translation: Vec3::zeros() };
            let joint = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(se3_to_pose(&f1))
                .local_frame2(se3_to_pose(&f2))
                .contacts_enabled(false)
                .build();
            world
                .insert_multibody_joint(bodies[p].unwrap(), bodies[j].unwrap(), joint)
                .ok_or_else(|| SimError::Backend(format!("rapier refused multibody joint '{}'", model.names[j])))?;
        }
        let root = bodies[if model.has_free_flyer { 1 } else { 0 }].unwrap();
        if let Some(id) = world.multibody_joints.rigid_body_link(root).copied() {
            let mb = world.multibody_joints.get_multibody_mut(id.multibody).unwrap();
            mb.damping_mut().fill(0.0);
            mb.armature_mut().fill(0.0);
            mb.frictions_mut().fill(0.0);
            mb.set_self_contacts_enabled(false);
        }
        let nq = model.nq;
        let nv = model.nv;
        let mut s = RapierSim {
            model,
            world,
            bodies,
            robot_colliders,
            env_colliders,
            axes,
            substeps: options.substeps,
            nff,
            steps: 0,
            time: 0.0,
            q: vec![0.0; nq],
            v: vec![0.0; nv],
            contacts: Vec::new(),
            external: Vec::with_capacity(4),
        };
        s.set_state(&q0, &vec![0.0; nv])?;
        Ok(s)
    }

    pub fn model(&self) -> &Model {
        &self.model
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
    pub fn n_actuated(&self) -> usize {
        self.model.nv - self.nff
    }
    /// Contacts of the last step: the force of each point on the robot, normal and friction
    /// (impulses of the last rapier substep / its length).
    pub fn contacts(&self) -> &[RapierContact] {
        &self.contacts
    }

    /// Holds `forces` on the robot from the next step on (replacing the previous ones): each
    /// rapier substep applies `add_force_at_point` on the body's rigid body at the point's
    /// current world position, so a force `I / d` held for `d` changes the momentum by `I` as in
    /// the native [`crate::Simulator::set_external_forces`].
    pub fn set_external_forces(&mut self, forces: &[ExternalForce]) -> Result<()> {
        external::replace(&self.model, &mut self.external, forces)
    }

    /// Removes every external force.
    pub fn clear_external_forces(&mut self) {
        self.external.clear();
    }

    /// Sets `(q, v)` (Pinocchio layout) through the multibody coordinates.
    pub fn set_state(&mut self, q: &[f64], v: &[f64]) -> Result<()> {
        self.model.check_q(q)?;
        self.model.check_v("v", v)?;
        let model = &self.model;
        let mut data = model.create_data();
        osid_rbd::forward_kinematics_v(model, &mut data, q, v)?;
        let ff = model.has_free_flyer;
        let root = self.bodies[if ff { 1 } else { 0 }].unwrap();
        if ff {
            let rb = &mut self.world.bodies[root];
            rb.set_position(se3_to_pose(&data.oMi[1]), true);
        }
        let id = match self.world.multibody_joints.rigid_body_link(root).copied() {
            Some(id) => id,
            None => {
                // A single free body without joints.
                let rb = &mut self.world.bodies[root];
                let (lin, ang) = world_com_velocity(model, &data, 1);
                rb.set_linvel(to_glam(&lin), true);
                rb.set_angvel(to_glam(&ang), true);
                self.read_state();
                return Ok(());
            }
        };
        let mb = self.world.multibody_joints.get_multibody_mut(id.multibody).unwrap();
        // Reset coordinates to zero then displace to q.
        let ndofs = mb.ndofs();
        let mut disp = vec![0.0; ndofs];
        let mut vel = vec![0.0; ndofs];
        let mut cur = vec![0.0; ndofs];
        for l in 0..mb.num_links() {
            let link = mb.link(l).unwrap();
            let j = self.bodies.iter().position(|b| *b == Some(link.rigid_body_handle())).unwrap();
            let aid = link.assembly_id();
            if j == 0 {
                continue;
            }
            if j == 1 && ff {
                if model.has_free_flyer {
                    let (lin, ang) = world_com_velocity(model, &data, 1);
                    vel[aid..aid + 3].copy_from_slice(lin.as_slice());
                    vel[aid + 3..aid + 6].copy_from_slice(ang.as_slice());
                }
                continue;
            }
            let iq = model.idx_q[j];
            let iv = model.idx_v[j];
            let c = link.joint().coords();
            cur[aid] = c[3];
            disp[aid] = q[iq] - c[3];
            vel[aid] = v[iv];
        }
        let _ = cur;
        mb.apply_displacements(&disp);
        self.q.copy_from_slice(q);
        mb.generalized_velocity_mut().copy_from_slice(&vel);
        mb.forward_kinematics(&self.world.bodies, true);
        mb.update_rigid_bodies(&mut self.world.bodies, true);
        // Body velocities consistent with the generalized ones (used before the first step).
        for j in 1..model.njoints {
            let (lin, ang) = world_com_velocity(model, &data, j);
            let rb = &mut self.world.bodies[self.bodies[j].unwrap()];
            if rb.is_dynamic() {
                rb.set_linvel(to_glam(&lin), true);
                rb.set_angvel(to_glam(&ang), true);
            }
        }
        self.read_state();
        Ok(())
    }

    fn read_state(&mut self) {
        // Poses from the rigid bodies; velocities from the multibody's generalized velocities
        // (the bodies' own velocities lag by one internal substep).
        let model = &self.model;
        let mut poses = vec![SE3::identity(); model.njoints];
        for j in 1..model.njoints {
            poses[j] = pose_to_se3(self.world.bodies[self.bodies[j].unwrap()].position());
        }
        let root = self.bodies[if model.has_free_flyer { 1 } else { 0 }].unwrap();
        let mb = self
            .world
            .multibody_joints
            .rigid_body_link(root)
            .copied()
            .and_then(|id| self.world.multibody_joints.get_multibody(id.multibody));
        let mut gv = vec![0.0; model.nv];
        match mb {
            Some(mb) => {
                let vel = mb.generalized_velocity();
                for l in 0..mb.num_links() {
                    let link = mb.link(l).unwrap();
                    let j = self.bodies.iter().position(|b| *b == Some(link.rigid_body_handle())).unwrap();
                    if j == 0 {
                        continue;
                    }
                    let aid = link.assembly_id();
                    for k in 0..model.nvs[j] {
                        gv[model.idx_v[j] + k] = vel[aid + k];
                    }
                }
            }
            None => {
                let rb = &self.world.bodies[root];
                let (l, a) = (to_na(rb.linvel()), to_na(rb.angvel()));
                gv[0..3].copy_from_slice(l.as_slice());
                gv[3..6].copy_from_slice(a.as_slice());
            }
        }
        for j in 1..model.njoints {
            let iq = model.idx_q[j];
            let iv = model.idx_v[j];
            match model.joints[j] {
                JointKind::FreeFlyer => {
                    // Root dofs: world velocity of the root's centre of mass, world ω.
                    let m = &poses[j];
                    let qq = m.quaternion_xyzw();
                    self.q[iq..iq + 3].copy_from_slice(m.translation.as_slice());
                    self.q[iq + 3..iq + 7].copy_from_slice(&qq);
                    let com = m.act_point(&model.inertias[j].lever);
                    let w = Vec3::new(gv[iv + 3], gv[iv + 4], gv[iv + 5]);
                    let v_origin = Vec3::new(gv[iv], gv[iv + 1], gv[iv + 2]) + w.cross(&(m.translation - com));
                    let rt = m.rotation.transpose();
                    self.v[iv..iv + 3].copy_from_slice((rt * v_origin).as_slice());
                    self.v[iv + 3..iv + 6].copy_from_slice((rt * w).as_slice());
                }
                JointKind::Revolute { axis } => {
                    let p = model.parents[j];
                    let rp = if p == 0 { Matrix3::identity() } else { poses[p].rotation };
                    let rrel = (rp * model.joint_placements[j].rotation).transpose() * poses[j].rotation;
                    // log3 wraps to (−π, π]: unwrap against the previous reading.
                    let th = osid_rbd::spatial::log3(&rrel).dot(&axis);
                    let prev = self.q[iq];
                    let tau = std::f64::consts::TAU;
                    self.q[iq] = prev + (th - prev - tau * ((th - prev) / tau).round());
                    self.v[iv] = gv[iv];
                }
                _ => {}
            }
        }
    }

    /// One control step with joint torques `tau` (length = actuated dofs).
    pub fn step(&mut self, tau: &[f64]) -> Result<()> {
        let na = self.n_actuated();
        if tau.len() != na {
            return Err(SimError::WrongLength { what: "torque vector", expected: na, got: tau.len() });
        }
        if let Some(i) = tau.iter().position(|x| !x.is_finite()) {
            return Err(SimError::NonFiniteInput { what: "torque vector", index: i });
        }
        let h = self.world.integration_parameters.dt;
        for _ in 0..self.substeps {
            for j in 1..self.model.njoints {
                let rb = &mut self.world.bodies[self.bodies[j].unwrap()];
                rb.reset_torques(true);
                rb.reset_forces(true);
            }
            self.apply_external_forces();
            for j in 1..self.model.njoints {
                let p = self.model.parents[j];
                if matches!(self.model.joints[j], JointKind::FreeFlyer) {
                    continue;
                }
                let t = tau[self.model.idx_v[j] - self.nff];
                let rc = pose_to_se3(self.world.bodies[self.bodies[j].unwrap()].position()).rotation;
                let a = rc * self.axes[j];
                self.world.bodies[self.bodies[j].unwrap()].add_torque(to_glam(&(a * t)), true);
                let pb = &mut self.world.bodies[self.bodies[p].unwrap()];
                if p > 0 && pb.is_dynamic() {
                    pb.add_torque(to_glam(&(-a * t)), true);
                }
            }
            self.world.step();
            self.time += h;
        }
        self.steps += 1;
        self.read_state();
        if let Some(i) = self.q.iter().chain(self.v.iter()).position(|x| !x.is_finite()) {
            return Err(SimError::Diverged { step: self.steps, time: self.time, what: if i < self.q.len() { "q" } else { "v" } });
        }
        self.collect_contacts(h);
        Ok(())
    }

    /// The held external forces as rapier user forces (body frame = osid joint frame).
    fn apply_external_forces(&mut self) {
        for f in &self.external {
            let rb = &mut self.world.bodies[self.bodies[f.joint].unwrap()];
            let p = pose_to_se3(rb.position()).act_point(&f.point);
            rb.add_force_at_point(to_glam(&f.force), to_glam(&p), true);
        }
    }

    fn collect_contacts(&mut self, h: f64) {
        self.contacts.clear();
        let iters = self.world.integration_parameters.num_solver_iterations as f64;
        for pair in self.world.narrow_phase.contact_pairs() {
            let (c1, c2) = (pair.collider1, pair.collider2);
            let r1 = self.robot_colliders.iter().find(|r| r.0 == c1);
            let r2 = self.robot_colliders.iter().find(|r| r.0 == c2);
            let (robot, env_c, sign) = match (r1, r2) {
                (Some(r), None) => (r, c2, 1.0),
                (None, Some(r)) => (r, c1, -1.0),
                _ => continue,
            };
            let object = self.env_colliders.iter().position(|e| *e == env_c).unwrap_or(usize::MAX);
            let col1 = &self.world.colliders[c1];
            for m in pair.manifolds() {
                // rapier's normal points from collider 1 to collider 2; the robot is pushed along
                // −normal if it is collider 1.
                let n = to_na(m.data.normal) * (-sign);
                for pt in &m.points {
                    if pt.data.impulse <= 0.0 {
                        continue;
                    }
                    let p1 = to_na(col1.position().transform_point(pt.local_p1));
                    self.contacts.push(RapierContact {
                        joint: robot.2,
                        shape: robot.1,
                        object,
                        point: p1,
                        normal: n,
                        // normal impulse (over the step) along `n`, plus the friction impulse:
                        // rapier keeps it as a world vector on collider 1 per solver
                        // iteration (each iteration is a substep of h / iterations)
                        force: n * (pt.data.impulse / h) + to_na(pt.data.warmstart_tangent_world) * (sign * iters / h),
                        gap: pt.dist,
                    });
                }
            }
        }
    }
}

/// World velocity of body `j`'s centre of mass and its angular velocity, from osid's data.
fn world_com_velocity(model: &Model, data: &osid_rbd::Data, j: usize) -> (Vec3, Vec3) {
    let vl = data.v[j];
    let r = data.oMi[j].rotation;
    let w = r * vl.angular;
    let v_origin = r * vl.linear;
    let com_off = r * model.inertias[j].lever;
    (v_origin + w.cross(&com_off), w)
}
