//! The native simulator (`osid_sim::Simulator`) as a torque plant.
use super::simulator::{SimPlant, engine};
use osid_sim::Simulator;

/// Torques through the native simulator.
pub type NativePlant = SimPlant<Simulator>;

engine!(Simulator);
