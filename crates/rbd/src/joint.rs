//! Joint models (Pinocchio's `JointModel*`): configuration size `nq`, velocity size `nv`, the joint
//! transform `X_J(q)` and the motion subspace `S` expressed in the joint's child frame.
//!
//! | kind | nq | nv | q | S (local, linear first) |
//! |---|---|---|---|---|
//! | free-flyer | 7 | 6 | `[p; quat(x,y,z,w)]` | `I₆` (twist in the child/base frame) |
//! | revolute | 1 | 1 | `θ` | `[0; a]` |
//! | revolute unbounded (URDF `continuous`) | 2 | 1 | `[cos θ, sin θ]` | `[0; a]` |
//! | prismatic | 1 | 1 | `d` | `[a; 0]` |
//!
//! All have a zero bias acceleration `c_J = Ṡ q̇ = 0` in their own frame.
use crate::spatial::{Mat3, Motion, SE3, Vec3, quat_to_matrix, skew};

/// The kind of a joint and its axis (unit vector in the joint frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    FreeFlyer,
    Revolute { axis: Vec3 },
    RevoluteUnbounded { axis: Vec3 },
    Prismatic { axis: Vec3 },
}

impl JointKind {
    pub fn nq(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 7,
            JointKind::RevoluteUnbounded { .. } => 2,
            _ => 1,
        }
    }
    pub fn nv(&self) -> usize {
        match self {
            JointKind::FreeFlyer => 6,
            _ => 1,
        }
    }
    /// Short name in Pinocchio's style, e.g. `JointModelFreeFlyer`.
    pub fn short_name(&self) -> &'static str {
        match self {
            JointKind::FreeFlyer => "JointModelFreeFlyer",
            JointKind::Revolute { .. } => "JointModelRevolute",
            JointKind::RevoluteUnbounded { .. } => "JointModelRevoluteUnbounded",
            JointKind::Prismatic { .. } => "JointModelPrismatic",
        }
    }

    /// Joint transform `X_J(q)`: placement of the child frame in the joint's input frame.
    #[inline]
    pub fn transform(&self, q: &[f64]) -> SE3 {
        match self {
            JointKind::FreeFlyer => SE3 {
                rotation: quat_to_matrix(q[3], q[4], q[5], q[6]),
                translation: Vec3::new(q[0], q[1], q[2]),
            },
            JointKind::Revolute { axis } => {
                let (s, c) = q[0].sin_cos();
                SE3 { rotation: axis_rotation(axis, c, s), translation: Vec3::zeros() }
            }
            JointKind::RevoluteUnbounded { axis } => {
                let n = (q[0] * q[0] + q[1] * q[1]).sqrt();
                SE3 { rotation: axis_rotation(axis, q[0] / n, q[1] / n), translation: Vec3::zeros() }
            }
            JointKind::Prismatic { axis } => SE3 { rotation: Mat3::identity(), translation: axis * q[0] },
        }
    }

    /// `placement · X_J(q)` without forming `X_J` when the joint allows it: rotations about a
    /// unit x, y or z axis combine two columns of `placement` (Pinocchio's `JointModelRX/RY/RZ`);
    /// prismatic joints only shift the translation.
    #[inline]
    pub fn placement_times_transform(&self, placement: &SE3, q: &[f64]) -> SE3 {
        match self {
            JointKind::Revolute { axis } => {
                let (s, c) = q[0].sin_cos();
                rotate_about(placement, axis, c, s)
            }
            JointKind::RevoluteUnbounded { axis } => {
                let n = (q[0] * q[0] + q[1] * q[1]).sqrt();
                rotate_about(placement, axis, q[0] / n, q[1] / n)
            }
            JointKind::Prismatic { axis } => SE3 {
                rotation: placement.rotation,
                translation: placement.translation + placement.rotation * (axis * q[0]),
            },
            JointKind::FreeFlyer => *placement * self.transform(q),
        }
    }

    /// Joint velocity `v_J = S q̇` for a one-DoF joint (for the free-flyer, `q̇` is the twist).
    #[inline]
    pub fn motion(&self, qd: &[f64]) -> Motion {
        match self {
            JointKind::FreeFlyer => Motion::from_slice(qd),
            JointKind::Revolute { axis } | JointKind::RevoluteUnbounded { axis } => {
                Motion { linear: Vec3::zeros(), angular: axis * qd[0] }
            }
            JointKind::Prismatic { axis } => Motion { linear: axis * qd[0], angular: Vec3::zeros() },
        }
    }

    /// Column `k` of the motion subspace `S` in the child frame.
    #[inline]
    pub fn subspace_col(&self, k: usize) -> Motion {
        match self {
            JointKind::FreeFlyer => {
                let mut m = Motion::zero();
                if k < 3 {
                    m.linear[k] = 1.0;
                } else {
                    m.angular[k - 3] = 1.0;
                }
                m
            }
            JointKind::Revolute { axis } | JointKind::RevoluteUnbounded { axis } => {
                Motion { linear: Vec3::zeros(), angular: *axis }
            }
            JointKind::Prismatic { axis } => Motion { linear: *axis, angular: Vec3::zeros() },
        }
    }

    /// Column `k` of `oMi · S`: the subspace column moved to the world frame by the joint's
    /// placement `omi`, without the products by the column's zeros.
    #[inline]
    pub fn world_subspace_col(&self, omi: &SE3, k: usize) -> Motion {
        let r = &omi.rotation;
        match self {
            JointKind::FreeFlyer if k < 3 => Motion { linear: r.column(k).into_owned(), angular: Vec3::zeros() },
            JointKind::FreeFlyer => {
                let w = r.column(k - 3).into_owned();
                Motion { linear: omi.translation.cross(&w), angular: w }
            }
            JointKind::Revolute { axis } | JointKind::RevoluteUnbounded { axis } => {
                let w = r * axis;
                Motion { linear: omi.translation.cross(&w), angular: w }
            }
            JointKind::Prismatic { axis } => Motion { linear: r * axis, angular: Vec3::zeros() },
        }
    }

    /// The axis of a one-DoF joint (None for the free-flyer).
    pub fn axis(&self) -> Option<Vec3> {
        match self {
            JointKind::FreeFlyer => None,
            JointKind::Revolute { axis } | JointKind::RevoluteUnbounded { axis } | JointKind::Prismatic { axis } => {
                Some(*axis)
            }
        }
    }
}

/// `P · Rot(axis, θ)` with `cos θ = c`, `sin θ = s`; a column combination for unit x/y/z axes.
/// Each case builds its matrix whole (writing two columns of a copy at run-time indices made the
/// next pass's loads wait on partly forwarded stores).
#[inline(always)]
pub(crate) fn rotate_about(p: &SE3, axis: &Vec3, c: f64, s: f64) -> SE3 {
    let r = &p.rotation;
    let (c0, c1, c2) = (r.column(0).into_owned(), r.column(1).into_owned(), r.column(2).into_owned());
    // Rot about the k-th unit axis maps e_i → c e_i + s e_j and e_j → −s e_i + c e_j.
    let rotation = if axis.x == 1.0 && axis.y == 0.0 && axis.z == 0.0 {
        Mat3::from_columns(&[c0, c1 * c + c2 * s, c2 * c - c1 * s])
    } else if axis.y == 1.0 && axis.x == 0.0 && axis.z == 0.0 {
        Mat3::from_columns(&[c0 * c - c2 * s, c1, c2 * c + c0 * s])
    } else if axis.z == 1.0 && axis.x == 0.0 && axis.y == 0.0 {
        Mat3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2])
    } else {
        r * axis_rotation(axis, c, s)
    };
    SE3 { rotation, translation: p.translation }
}

/// Rotation about the unit `axis` with `cos θ = c`, `sin θ = s` (Rodrigues).
#[inline]
fn axis_rotation(axis: &Vec3, c: f64, s: f64) -> Mat3 {
    let k = skew(axis);
    Mat3::identity() + k * s + k * k * (1.0 - c)
}
