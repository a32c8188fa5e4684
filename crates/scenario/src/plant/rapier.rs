//! The rapier backend (`osid_sim::RapierSim`, the independent engine) as a torque plant.
use super::simulator::{Engine, SimPlant};
use super::{PlantError, SensedContact};
use osid_sim::RapierSim;

/// Torques through rapier.
pub type RapierPlant = SimPlant<RapierSim>;

impl Engine for RapierSim {
    fn time(&self) -> f64 {
        RapierSim::time(self)
    }
    fn q(&self) -> &[f64] {
        RapierSim::q(self)
    }
    fn v(&self) -> &[f64] {
        RapierSim::v(self)
    }
    fn apply(&mut self, tau: &[f64]) -> Result<(), PlantError> {
        Ok(self.step(tau)?)
    }
    fn contacts_into(&self, out: &mut Vec<SensedContact>) {
        out.extend(self.contacts().iter().map(|c| SensedContact { joint: c.joint, point: c.point, normal: c.normal, force: c.force }));
    }
}
