//! A physics engine as a torque plant: each step applies τ for one control period and reads
//! back the contacts it resolved.
use super::{Command, Plant, PlantError, SensedContact};
use std::any::Any;

/// What [`SimPlant`] needs from an engine (implemented in `native.rs` and `rapier.rs`).
pub trait Engine: 'static {
    fn time(&self) -> f64;
    fn q(&self) -> &[f64];
    fn v(&self) -> &[f64];
    fn apply(&mut self, tau: &[f64]) -> Result<(), PlantError>;
    /// Appends the contacts of the last step to `out`.
    fn contacts_into(&self, out: &mut Vec<SensedContact>);
}

/// Torques through a simulator, its contacts copied into a reused buffer after each step.
pub struct SimPlant<E: Engine> {
    sim: Box<E>,
    contacts: Vec<SensedContact>,
}

impl<E: Engine> SimPlant<E> {
    pub fn new(sim: E) -> SimPlant<E> {
        let mut p = SimPlant { sim: Box::new(sim), contacts: Vec::with_capacity(64) };
        p.sense();
        p
    }
    pub fn simulator(&self) -> &E {
        &self.sim
    }
    fn sense(&mut self) {
        self.contacts.clear();
        self.sim.contacts_into(&mut self.contacts);
    }
}

impl<E: Engine> Plant for SimPlant<E> {
    fn time(&self) -> f64 {
        self.sim.time()
    }
    fn q(&self) -> &[f64] {
        self.sim.q()
    }
    fn v(&self) -> &[f64] {
        self.sim.v()
    }
    fn contacts(&self) -> Option<&[SensedContact]> {
        Some(&self.contacts)
    }
    fn step(&mut self, command: Command<'_>) -> Result<(), PlantError> {
        self.sim.apply(command.tau)?;
        self.sense();
        Ok(())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
