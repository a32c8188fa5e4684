//! A physics engine as a torque plant: each step applies τ for one control period and reads
//! back the contacts it resolved.
use super::{Command, Plant, PlantError, SensedContact, State};

/// What [`SimPlant`] needs from an engine (implemented in `native.rs` and `rapier.rs`).
pub trait Engine: 'static {
    fn time(&self) -> f64;
    fn q(&self) -> &[f64];
    fn v(&self) -> &[f64];
    fn apply(&mut self, tau: &[f64]) -> Result<(), PlantError>;
    /// Appends the contacts of the last step to `out`.
    fn contacts_into(&self, out: &mut Vec<SensedContact>);
    /// Holds external forces on bodies (`set_external_forces` of osid-sim's engines).
    fn push(&mut self, forces: &[osid_sim::ExternalForce]) -> Result<(), PlantError>;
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
    fn state(&self) -> State<'_> {
        State { t: self.sim.time(), q: self.sim.q(), v: self.sim.v() }
    }
    fn contacts(&self) -> Option<&[SensedContact]> {
        Some(&self.contacts)
    }
    fn step(&mut self, command: Command<'_>) -> Result<(), PlantError> {
        self.sim.apply(command.tau)?;
        self.sense();
        Ok(())
    }
    fn set_external_forces(&mut self, forces: &[osid_sim::ExternalForce]) -> Result<(), PlantError> {
        self.sim.push(forces)
    }
}

/// Implements [`Engine`] for a simulator type with osid-sim's interface (`time`, `q`, `v`,
/// `step(τ)`, `contacts()` with `joint`, `point`, `normal`, `force`).
macro_rules! engine {
    ($t:ty) => {
        impl $crate::plant::Engine for $t {
            fn time(&self) -> f64 {
                <$t>::time(self)
            }
            fn q(&self) -> &[f64] {
                <$t>::q(self)
            }
            fn v(&self) -> &[f64] {
                <$t>::v(self)
            }
            fn apply(&mut self, tau: &[f64]) -> Result<(), $crate::plant::PlantError> {
                self.step(tau)?;
                Ok(())
            }
            fn push(&mut self, forces: &[osid_sim::ExternalForce]) -> Result<(), $crate::plant::PlantError> {
                self.set_external_forces(forces)?;
                Ok(())
            }
            fn contacts_into(&self, out: &mut Vec<$crate::plant::SensedContact>) {
                out.extend(self.contacts().iter().map(|c| $crate::plant::SensedContact { joint: c.joint, point: c.point, normal: c.normal, force: c.force, gap: c.gap }));
            }
        }
    };
}
pub(crate) use engine;
