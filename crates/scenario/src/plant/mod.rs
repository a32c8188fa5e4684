//! The plant a session drives: what it senses each tick (time, state `(q, v)`, contacts) and
//! how it takes the controller's command (torques τ, or accelerations q̈ to integrate).
//!
//! Four plants: the native simulator ([`NativePlant`]), rapier ([`RapierPlant`]), the
//! kinematic double integrator ([`KinematicPlant`]), and an [`ExternalPlant`] whose state the
//! caller pushes each tick (a real robot, another simulator) and which only records the command
//! for the caller to apply.
mod external;
mod kinematic;
mod native;
mod rapier;
mod simulator;

pub use external::ExternalPlant;
pub use kinematic::KinematicPlant;
pub use native::NativePlant;
pub use rapier::RapierPlant;
pub use simulator::{Engine, SimPlant};


use crate::SessionOptions;
use crate::choice::{self, Backend, Mode};
use crate::error::ScenarioError;
use crate::spec::Scenario;
use nalgebra::Vector3;
use osid_rbd::Model;
use osid_sim::{ExternalForce, RapierOptions, RapierSim, Scene, SimOptions, Simulator};
use std::any::Any;
use std::sync::Arc;

/// One contact the plant senses: the robot body (joint) it acts on, the world point and normal
/// (environment → robot), the force on the robot (world, N) and the signed distance at detection
/// (m, negative in penetration; 0 from a plant that does not report it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensedContact {
    pub joint: usize,
    pub point: Vector3<f64>,
    pub normal: Vector3<f64>,
    pub force: Vector3<f64>,
    pub gap: f64,
}

/// The command of one tick: the controller's torques on the actuated joints and its
/// accelerations q̈ (all `nv` velocity coordinates). A torque plant applies `tau`, a kinematic
/// one integrates `qdd`.
#[derive(Clone, Copy, Debug)]
pub struct Command<'a> {
    pub tau: &'a [f64],
    pub qdd: &'a [f64],
}

/// A plant's state: its own clock (s), configuration `q` (`nq`) and velocity `v` (`nv`).
#[derive(Clone, Copy, Debug)]
pub struct State<'a> {
    pub t: f64,
    pub q: &'a [f64],
    pub v: &'a [f64],
}

/// Why a plant could not take a step.
pub type PlantError = Box<dyn std::error::Error + Send + Sync>;

/// What a session needs from the system it controls.
pub trait Plant: AsAny {
    /// The current state.
    fn state(&self) -> State<'_>;
    /// The contacts sensed on the last step, or `None` for a plant that senses none (the
    /// kinematic integrator: its contacts are the controller's, which hold by construction).
    fn contacts(&self) -> Option<&[SensedContact]>;
    /// Takes the tick's command.
    fn step(&mut self, command: Command<'_>) -> Result<(), PlantError>;
    /// `true` when [`Plant::step`] advances the state at once (the simulators); `false` when it
    /// only records the command and the caller pushes the outcome before the next tick (the
    /// session then observes a tick once its outcome has been pushed).
    fn advances(&self) -> bool {
        true
    }
    /// Holds `forces` (world forces at points fixed in bodies, [`ExternalForce`]) on the plant
    /// from the next step on, replacing the previous ones (`&[]` clears them): the pushes of
    /// [`crate::session::PushSpec`]. A plant that cannot be pushed says so.
    fn set_external_forces(&mut self, forces: &[ExternalForce]) -> Result<(), PlantError> {
        let _ = forces;
        Err("this plant cannot be pushed (the kinematic integrator has no dynamics)".into())
    }
}

/// Downcasts of a plant to its concrete type (implemented for every plant).
pub trait AsAny {
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl<T: Any> AsAny for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// The plant the scenario's `[sim]` names (or the options' overrides), at `(q0, 0)`.
pub fn make(sc: &Scenario, options: &SessionOptions, model: &Model, scene: &Scene, q0: &[f64]) -> Result<Box<dyn Plant>, ScenarioError> {
    let dt = *sc.spec.dt.get_ref();
    let substeps = sc.spec.sim.substeps.max(1);
    let backend = choice::overridden(options.backend.as_deref(), &sc.spec.sim.backend)?;
    let mode = choice::overridden(options.mode.as_deref(), &sc.spec.sim.mode)?;
    let v0 = vec![0.0; model.nv];
    Ok(match (mode, backend) {
        (_, Backend::External) => Box::new(ExternalPlant::new(q0, &v0, model.n_actuated())),
        (Mode::Kinematic, _) => Box::new(KinematicPlant::new(Arc::new(model.clone()), dt, q0, &v0)),
        (Mode::Torque, Backend::Native) => {
            let mut sim = Simulator::new(plant_model(sc, model), scene, SimOptions { dt, substeps, ..Default::default() })?;
            sim.set_state(q0, &v0)?;
            Box::new(NativePlant::new(sim))
        }
        (Mode::Torque, Backend::Rapier) => {
            let mut sim = RapierSim::new(plant_model(sc, model), scene, RapierOptions { dt, substeps, ..Default::default() })?;
            sim.set_state(q0, &v0)?;
            Box::new(RapierPlant::new(sim))
        }
    })
}

/// The plant's model: the controller's with the scenario's model errors (`[sim] mass_scale`,
/// `inertia_scale`): each link's mass `m_i` becomes `s_m m_i` and its rotational inertia about
/// its centre of mass `I_c,i` becomes `s_I I_c,i` (the centres of mass stay), so the plant's
/// `M(q)` and `g(q)` differ from the controller's ((3.1)) while the kinematics agree.
pub fn plant_model(sc: &Scenario, model: &Model) -> Model {
    let mut m = model.clone();
    let (sm, si) = model_errors(sc);
    if sm != 1.0 || si != 1.0 {
        for y in m.inertias.iter_mut() {
            y.mass *= sm;
            y.rotational *= si;
        }
    }
    m
}

/// `(mass_scale, inertia_scale)` of `[sim]` (1 when absent).
pub fn model_errors(sc: &Scenario) -> (f64, f64) {
    let get = |x: &Option<toml::Spanned<f64>>| x.as_ref().map_or(1.0, |v| *v.get_ref());
    (get(&sc.spec.sim.mass_scale), get(&sc.spec.sim.inertia_scale))
}

/// Both scales finite and > 0, at their lines.
pub(crate) fn validate_model_errors(sc: &Scenario) -> Result<(), ScenarioError> {
    for (what, v) in [("mass_scale", &sc.spec.sim.mass_scale), ("inertia_scale", &sc.spec.sim.inertia_scale)] {
        if let Some(v) = v
            && !(v.get_ref().is_finite() && *v.get_ref() > 0.0)
        {
            return Err(sc.err_at(v, format!("[sim] {what} must be finite and > 0, got {}", v.get_ref())));
        }
    }
    Ok(())
}
