//! The rapier backend (`osid_sim::RapierSim`, the independent engine) as a torque plant.
use super::simulator::{SimPlant, engine};
use osid_sim::RapierSim;

/// Torques through rapier.
pub type RapierPlant = SimPlant<RapierSim>;

engine!(RapierSim);
