//! osid facade: one dependency for a Rust controller.
pub use osid_hqp as hqp;
pub use osid_rbd as rbd;
