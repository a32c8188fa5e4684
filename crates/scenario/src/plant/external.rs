//! A plant outside the session (a real robot, another simulator): each tick the caller pushes
//! the measured state (and, if it senses them, the contacts), calls `Session::step`, and applies
//! the command the session recorded here ([`ExternalPlant::tau`], [`ExternalPlant::qdd`]).
use super::{Command, Plant, PlantError, SensedContact, State};
use crate::error::ScenarioError;
use osid_sim::ExternalForce;

pub struct ExternalPlant {
    t: f64,
    q: Vec<f64>,
    v: Vec<f64>,
    contacts: Vec<SensedContact>,
    /// Whether the caller has pushed contacts (else the session takes the controller's).
    senses_contacts: bool,
    tau: Vec<f64>,
    qdd: Vec<f64>,
    /// The external forces the caller must hold on its plant ([`ExternalPlant::external_forces`]).
    external: Vec<ExternalForce>,
}

impl ExternalPlant {
    /// A plant at `(q, v)` at time 0, commanding `n_actuated` torques.
    pub fn new(q: &[f64], v: &[f64], n_actuated: usize) -> ExternalPlant {
        ExternalPlant {
            t: 0.0,
            q: q.to_vec(),
            v: v.to_vec(),
            contacts: Vec::with_capacity(64),
            senses_contacts: false,
            tau: vec![0.0; n_actuated],
            qdd: vec![0.0; v.len()],
            external: Vec::with_capacity(4),
        }
    }

    /// The measured state at time `t`; `q` and `v` must have the model's sizes.
    pub fn push_state(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), ScenarioError> {
        if q.len() != self.q.len() || v.len() != self.v.len() {
            return Err(ScenarioError::Other(format!(
                "external plant: state of size (nq {}, nv {}), expected ({}, {})",
                q.len(),
                v.len(),
                self.q.len(),
                self.v.len()
            )));
        }
        self.t = t;
        self.q.copy_from_slice(q);
        self.v.copy_from_slice(v);
        Ok(())
    }

    /// The contacts sensed with the pushed state (replaces the previous ones).
    pub fn push_contacts(&mut self, contacts: impl IntoIterator<Item = SensedContact>) {
        self.contacts.clear();
        self.contacts.extend(contacts);
        self.senses_contacts = true;
    }

    /// The last tick's command: torques on the actuated joints, accelerations q̈.
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }
    /// The forces the scenario's pushes hold on the plant during the last tick's step (world
    /// force at a point in the body's joint frame): the caller applies them with the command
    /// (e.g. MuJoCo's `xfrc_applied`, `osid.mujoco`).
    pub fn external_forces(&self) -> &[ExternalForce] {
        &self.external
    }
}

impl Plant for ExternalPlant {
    fn state(&self) -> State<'_> {
        State { t: self.t, q: &self.q, v: &self.v }
    }
    fn contacts(&self) -> Option<&[SensedContact]> {
        self.senses_contacts.then_some(&self.contacts[..])
    }
    fn step(&mut self, command: Command<'_>) -> Result<(), PlantError> {
        self.tau.copy_from_slice(command.tau);
        self.qdd.copy_from_slice(command.qdd);
        Ok(())
    }
    fn advances(&self) -> bool {
        false
    }
    fn set_external_forces(&mut self, forces: &[ExternalForce]) -> Result<(), PlantError> {
        self.external.clear();
        self.external.extend_from_slice(forces);
        Ok(())
    }
}
