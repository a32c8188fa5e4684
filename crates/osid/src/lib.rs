//! osid facade: one dependency for a Rust controller.
//!
//! * [`rbd`]: rigid-body dynamics (Pinocchio conventions);
//! * [`hqp`]: the lexicographic hierarchical QP solver and its Clarabel oracle;
//! * [`tasks`]: contacts, formulations and the task library — the controller.
pub use osid_hqp as hqp;
pub use osid_rbd as rbd;
pub use osid_tasks as tasks;
