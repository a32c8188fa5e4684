#![doc = include_str!("../README.md")]
#[cfg(feature = "capture")]
pub use osid_capture as capture;
pub use osid_hqp as hqp;
pub use osid_rbd as rbd;
#[cfg(feature = "scenario")]
pub use osid_scenario as scenario;
#[cfg(feature = "sim")]
pub use osid_sim as sim;
pub use osid_tasks as tasks;
