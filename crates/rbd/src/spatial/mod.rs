//! Spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 2) in Pinocchio's layout:
//! every 6-vector is **linear first**, `[v; ω]` for motions and `[f; n]` for forces.
//!
//! * [`SE3`] — a rigid placement `aMb = (R, p)`: maps coordinates in frame b to frame a,
//!   `x_a = R x_b + p`.
//! * [`Motion`] — a twist / spatial velocity or acceleration `(v, ω)` expressed at a frame's origin.
//! * [`Force`] — a wrench `(f, n)`, the moment `n` taken about the frame's origin.
//! * [`Inertia`] — a rigid body's spatial inertia `(m, c, I_c)` (mass, centre of mass, rotational
//!   inertia about the centre of mass), thesis §3.1.3 (`N_i` of (3.16)).

mod force;
mod inertia;
mod motion;
mod se3;
mod so3;

pub use force::Force;
pub use inertia::{Inertia, OriginInertia};
pub use motion::Motion;
pub use se3::SE3;
pub use so3::{exp3, exp6, log3, log6, skew, quat_exp, quat_to_matrix, rpy_to_matrix};

/// 3-vector alias.
pub type Vec3 = nalgebra::Vector3<f64>;
/// 3×3 matrix alias.
pub type Mat3 = nalgebra::Matrix3<f64>;
/// 6-vector alias (linear first).
pub type Vec6 = nalgebra::Vector6<f64>;
/// 6×6 matrix alias.
pub type Mat6 = nalgebra::Matrix6<f64>;
