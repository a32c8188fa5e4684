//! # osid-rbd — rigid-body dynamics with a free-flyer, in Pinocchio's conventions
//!
//! * `q = [p, quat(x, y, z, w), joints]`, `v = [v_lin, ω]` of the base in the base frame, then
//!   joint rates; spatial vectors linear first. Continuous joints use `(cos θ, sin θ)` (`nq = 2`).
//! * Immutable [`Model`] (from URDF) and preallocated [`Data`]; every algorithm is allocation-free
//!   once `Data` exists (the `*_dense` / allocating convenience wrappers say so in their name or
//!   doc).
//! * One algorithm per module: [`kinematics`], [`all_terms`] (one pass for a controller tick), [`jacobian`], [`drift`], [`com`], [`crba`], [`rnea`],
//!   [`aba`], [`centroidal`], [`energy`], [`configuration`], [`ltdl`].
//!
//! ```
//! use osid_rbd::*;
//! let urdf = r#"<robot name="arm">
//!   <link name="base"/>
//!   <link name="l1"><inertial><mass value="1"/><origin xyz="0 0 0.25"/>
//!     <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
//!   <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
//!     <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf, &UrdfOptions::default()).unwrap();
//! let mut data = model.create_data();
//! let q = [0.3];
//! let tau = rnea(&model, &mut data, &q, &[0.0], &[0.0], None).unwrap()[0];
//! // Holding torque of a 1 kg point 0.25 m above a horizontal axis, tilted by 0.3 rad about +y:
//! // gravity's moment about +y is +m g l sin q (it topples the link further), so τ = −m g l sin q.
//! assert!((tau + 9.81 * 0.25 * 0.3f64.sin()).abs() < 1e-12);
//! ```
pub mod aba;
pub mod all_terms;
pub mod centroidal;
pub mod com;
pub mod configuration;
pub mod crba;
pub mod data;
pub mod drift;
pub mod energy;
pub mod error;
pub mod frames;
pub mod jacobian;
pub mod joint;
pub mod kinematics;
pub mod ltdl;
pub mod model;
pub mod rnea;
pub mod robot_data;
pub mod spatial;
pub mod urdf;

pub use aba::aba;
pub use all_terms::{compute_all_terms, mass_matrix_and_bias};
pub use centroidal::{centroidal_map, centroidal_map_from_placements, centroidal_momentum_drift};
pub use com::{center_of_mass, center_of_mass_drift, jacobian_center_of_mass, jacobian_com_from_placements};
pub use configuration::{difference, integrate, neutral, random_configuration};
pub use crba::crba;
pub use data::Data;
pub use drift::frame_classical_acceleration;
pub use energy::{kinetic_energy, potential_energy};
pub use error::{RbdError, Result};
pub use frames::ReferenceFrame;
pub use jacobian::{compute_joint_jacobians, frame_jacobian, frame_jacobian_into, frame_velocity};
pub use joint::JointKind;
pub use kinematics::{
    forward_kinematics, forward_kinematics_drift, forward_kinematics_v, forward_kinematics_va, frame_placement,
    update_frame_placements,
};
pub use ltdl::{
    b_dense, b_inv_mul, b_inv_mul_mat, b_inv_t_mul, b_inv_t_mul_mat, b_mul, b_mul_mat, bt_mul, bt_mul_mat, crba_ltdl,
    ltdl_factorize, minv_mul, mul_b_right, mul_bt_right,
};
pub use model::{Frame, FrameKind, Geometry, GeometryRole, Model, Shape};
pub use rnea::{generalized_gravity, nonlinear_effects, rnea};
pub use spatial::{Force, Inertia, Motion, SE3};
pub use urdf::UrdfOptions;

#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
