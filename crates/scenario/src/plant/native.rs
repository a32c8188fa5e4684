//! The native simulator (`osid_sim::Simulator`) as a torque plant.
use super::simulator::{Engine, SimPlant};
use super::{PlantError, SensedContact};
use osid_sim::Simulator;

/// Torques through the native simulator.
pub type NativePlant = SimPlant<Simulator>;

impl Engine for Simulator {
    fn time(&self) -> f64 {
        Simulator::time(self)
    }
    fn q(&self) -> &[f64] {
        Simulator::q(self)
    }
    fn v(&self) -> &[f64] {
        Simulator::v(self)
    }
    fn apply(&mut self, tau: &[f64]) -> Result<(), PlantError> {
        self.step(tau)?;
        Ok(())
    }
    fn contacts_into(&self, out: &mut Vec<SensedContact>) {
        out.extend(self.contacts().iter().map(|c| SensedContact { joint: c.joint, point: c.point, normal: c.normal, force: c.force }));
    }
}
