//! osid facade: one dependency for a Rust controller.
//!
//! * [`rbd`]: rigid-body dynamics (Pinocchio conventions);
//! * [`hqp`]: the lexicographic hierarchical QP solver and its Clarabel oracle;
//! * [`tasks`]: contacts, formulations and the task library — the controller;
//! * [`sim`]: the contact simulator (native, and the rapier cross-check backend);
//! * [`capture`]: the MCAP tick log (Foxglove schemas, writer thread, reader);
//! * [`scenario`]: closed-loop runs from scenario files (what `osid run` does).
//!
//! `examples/closed_loop.rs` is the loop a Rust controller embeds: model, controller, simulator
//! and recorder wired by hand, without the scenario layer.
pub use osid_capture as capture;
pub use osid_hqp as hqp;
pub use osid_rbd as rbd;
pub use osid_scenario as scenario;
pub use osid_sim as sim;
pub use osid_tasks as tasks;
