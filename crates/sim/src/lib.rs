//! # osid-sim — a humanoid simulator for osid
//!
//! * **Dynamics** ([`dynamics`], [`simulator`]): reduced coordinates of an osid-rbd [`Model`]
//!   (CRBA + LTDL factorization `M⁻¹ = B Bᵀ`), torque, implicit-PD-servo or kinematic
//!   (double-integrated `q̈`) joint inputs, semi-implicit Euler at `dt` (1 ms) with substeps, or
//!   RKMK4 on contact-free substeps.
//! * **Contacts** ([`contact_solver`]): rigid, velocity/impulse level, Signorini + Coulomb cone,
//!   projected Gauss–Seidel on the Delassus operator `W = J M⁻¹ Jᵀ = (J B)(J B)ᵀ`,
//!   Baumgarte-style position correction, restitution 0, optional compliance.
//! * **Collision** ([`collision`]): parry (`parry3d-f64`) manifolds between the URDF collision
//!   shapes and the scene ([`scene`]: TOML; plane, box, sphere, heightfield, triangle mesh, convex).
//! * **Sensors** ([`sensors`]): contacts with points, normals, forces; ankle F/T wrench; touching
//!   sole corners.
//! * **Cross-check** (`rapier_backend`, feature `rapier`, off by default): the same URDF and scene
//!   on rapier's multibodies.
//!
//! ```
//! use osid_sim::*;
//! use osid_rbd::{Model, UrdfOptions};
//! let urdf = r#"<robot name="cube"><link name="box">
//!   <inertial><mass value="1"/><inertia ixx="0.0067" iyy="0.0067" izz="0.0067" ixy="0" ixz="0" iyz="0"/></inertial>
//!   <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision></link></robot>"#;
//! let model = Model::from_urdf_str(urdf, &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap();
//! let mut sim = Simulator::new(model, &Scene::flat(0.8), SimOptions::default()).unwrap();
//! let mut q = osid_rbd::neutral(sim.model());
//! q[2] = 0.15; // 5 cm above the ground
//! sim.set_state(&q, &[0.0; 6]).unwrap();
//! for _ in 0..1000 { sim.step(&[]).unwrap(); }
//! let fz: f64 = sim.contacts().iter().map(|c| c.force.z).sum();
//! assert!((sim.q()[2] - 0.1).abs() < 1e-6 && (fz - 9.81).abs() < 1e-6);
//! ```
pub mod collision;
pub mod contact_solver;
pub mod dynamics;
pub mod error;
pub mod external;
pub mod mesh_io;
#[cfg(feature = "rapier")]
pub mod rapier_backend;
pub mod scene;
pub mod sensors;
pub mod simulator;

pub use collision::{CollisionWorld, ContactPoint, RobotShape};
pub use contact_solver::{PgsOptions, PgsResult, PgsWork, solve_pgs};
pub use error::{Result, SimError};
pub use external::ExternalForce;
#[cfg(feature = "rapier")]
pub use rapier_backend::{RapierContact, RapierOptions, RapierSim};
pub use scene::{EnvObject, EnvShape, Scene};
pub use sensors::Contact;
pub use simulator::{ContactOptions, ControlMode, Integrator, SimOptions, Simulator, StepInfo};

pub use osid_rbd::Model;

/// The README's example, run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
