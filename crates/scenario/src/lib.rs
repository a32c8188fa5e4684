#![doc = include_str!("../README.md")]
pub mod build;
pub mod checks;
pub mod choice;
pub mod error;
pub mod heading;
pub mod imitation;
pub mod metrics;
pub mod plant;
pub mod session;
pub mod spec;
pub mod stepping;
pub mod walk;

pub use choice::{Backend, Mode};
pub use error::ScenarioError;
pub use plant::{Command, ExternalPlant, Plant, SensedContact, State};
pub use session::{CheckResult, History, Progress, RunSummary, Session, SessionOptions};
pub use spec::{Scenario, ScenarioSpec, TASK_TYPES};
