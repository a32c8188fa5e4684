#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod error;
pub mod lip;
pub mod mpc;
pub mod objective;
pub mod params;
pub mod polygon;
mod schedule;
pub mod types;
pub mod walker;

pub use error::WalkingError;
pub use mpc::{Mpc, ObjectiveForm, WarmStart};
pub use params::WalkingParams;
pub use polygon::Polygon;
pub use types::{Clip, Event, Footstep, Phase, Plan, Reference, Side, Swing, VelocityCommand};
pub use walker::Walker;
