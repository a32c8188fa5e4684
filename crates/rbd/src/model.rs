//! The immutable [`Model`]: kinematic tree, joint models, body inertias, limits, frames and
//! geometry. Joint 0 is the "universe" (the world), as in Pinocchio; with a free-flyer, joint 1 is
//! `root_joint`. Joints come in Pinocchio's order (depth-first over the URDF tree, siblings in the
//! order urdfdom gives them, which is by joint name), so a `q` vector means the same thing in both
//! libraries.
use crate::error::{RbdError, Result};
use crate::joint::JointKind;
use crate::spatial::{Inertia, Motion, SE3, Vec3};
use std::path::PathBuf;

/// What a frame was created from (Pinocchio's `FrameType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// The output frame of a moving joint.
    Joint,
    /// A fixed joint merged into its parent body.
    FixedJoint,
    /// A URDF link.
    Body,
    /// A user-defined operational frame.
    Operational,
}

/// A named frame rigidly attached to a joint: `placement = jointMframe`.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub name: String,
    pub parent_joint: usize,
    pub placement: SE3,
    pub kind: FrameKind,
}

/// A geometric primitive (URDF geometry). Sizes are full lengths, as in URDF.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Box { size: Vec3 },
    Sphere { radius: f64 },
    /// Axis along local z.
    Cylinder { radius: f64, length: f64 },
    /// Axis along local z; `length` is the cylindrical part.
    Capsule { radius: f64, length: f64 },
    /// `path` is the resolved file (None if it could not be found under the package roots).
    Mesh { uri: String, path: Option<PathBuf>, scale: Vec3 },
}

/// Whether a geometry came from `<collision>` or `<visual>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeometryRole {
    Collision,
    Visual,
}

/// A geometry attached to a joint's body: `placement = jointMgeometry`.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    pub name: String,
    /// The URDF link it came from.
    pub link: String,
    pub parent_joint: usize,
    pub placement: SE3,
    pub shape: Shape,
    pub role: GeometryRole,
    /// RGBA colour from the URDF material, if any.
    pub rgba: Option<[f64; 4]>,
}

/// The immutable robot model. Build it with [`Model::from_urdf_file`] / [`Model::from_urdf_str`]
/// (see [`crate::urdf`]), then create a workspace with [`Model::create_data`].
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    /// Number of joints including the universe (joint 0).
    pub njoints: usize,
    pub nq: usize,
    pub nv: usize,
    /// Joint names; `names[0] == "universe"`.
    pub names: Vec<String>,
    /// Parent joint of each joint (`parents[0] == 0`).
    pub parents: Vec<usize>,
    /// `jointPlacements[i] = parentMjoint_i` at `q = 0` (before the joint's motion).
    pub joint_placements: Vec<SE3>,
    /// Joint models; `joints[0]` is unused (universe).
    pub joints: Vec<JointKind>,
    pub idx_q: Vec<usize>,
    pub idx_v: Vec<usize>,
    pub nqs: Vec<usize>,
    pub nvs: Vec<usize>,
    /// Body inertia of each joint, in the joint frame (fixed-joint children merged in).
    pub inertias: Vec<Inertia>,
    pub lower_position_limit: Vec<f64>,
    pub upper_position_limit: Vec<f64>,
    pub velocity_limit: Vec<f64>,
    pub effort_limit: Vec<f64>,
    /// Rotor inertia reflected on each velocity coordinate (Pinocchio's `armature`), added to the
    /// diagonal of `M` by CRBA, to `D_i` by ABA and to `τ` (as `armature · q̈`) by RNEA.
    pub armature: Vec<f64>,
    pub frames: Vec<Frame>,
    pub geometries: Vec<Geometry>,
    /// Gravity as a spatial acceleration, `(0, 0, −9.81)` linear.
    pub gravity: Motion,
    pub has_free_flyer: bool,
    /// `supports[i]`: joints from the root to `i` (excluding the universe), in order.
    pub supports: Vec<Vec<usize>>,
    /// `subtrees[i]`: `i` and all its descendants, in increasing order.
    pub subtrees: Vec<Vec<usize>>,
    /// Parent of each velocity index in the expanded (dof-level) tree, `usize::MAX` for none.
    /// Used by the sparse factorization (Featherstone's `λ`).
    pub dof_parent: Vec<usize>,
    /// The ancestors of each velocity index in that tree, nearest first: dof `k`'s are
    /// `dof_ancestors[dof_ancestors_start[k]..dof_ancestors_start[k + 1]]` (the chain of `λ`,
    /// stored so that the factorization streams it instead of following it).
    pub dof_ancestors: Vec<usize>,
    pub dof_ancestors_start: Vec<usize>,
    /// Joint owning each velocity index.
    pub dof_joint: Vec<usize>,
    /// Package roots used to resolve `package://` URIs.
    pub package_dirs: Vec<PathBuf>,
}

impl Model {
    /// Total mass.
    pub fn total_mass(&self) -> f64 {
        self.inertias.iter().skip(1).map(|y| y.mass).sum()
    }

    /// Index of a frame by name (the first frame with that name, in Pinocchio's frame order).
    pub fn frame_id(&self, name: &str) -> Result<usize> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| RbdError::UnknownFrame(name.to_string()))
    }

    /// Index of a joint by name.
    pub fn joint_id(&self, name: &str) -> Result<usize> {
        self.names.iter().position(|n| n == name).ok_or_else(|| RbdError::UnknownJoint(name.to_string()))
    }

    /// Names of all frames, in order.
    pub fn frame_names(&self) -> Vec<String> {
        self.frames.iter().map(|f| f.name.clone()).collect()
    }

    /// Adds an operational frame `placement = jointMframe` on `parent_joint`; returns its index.
    pub fn add_frame(&mut self, name: &str, parent_joint: usize, placement: SE3) -> Result<usize> {
        if parent_joint >= self.njoints {
            return Err(RbdError::InvalidArgument(format!("parent joint {parent_joint} out of range")));
        }
        if !placement.is_finite() {
            return Err(RbdError::InvalidArgument(format!("frame '{name}': non-finite placement")));
        }
        self.frames.push(Frame {
            name: name.to_string(),
            parent_joint,
            placement,
            kind: FrameKind::Operational,
        });
        Ok(self.frames.len() - 1)
    }

    /// A copy of the model with the given armature (length nv, finite, ≥ 0).
    pub fn with_armature(&self, armature: &[f64]) -> Result<Model> {
        check_vector("armature", armature, self.nv)?;
        if let Some(i) = armature.iter().position(|a| *a < 0.0) {
            return Err(RbdError::InvalidArgument(format!("armature[{i}] is negative")));
        }
        let mut m = self.clone();
        m.armature = armature.to_vec();
        Ok(m)
    }

    /// Names of the actuated joints (all joints but the universe and the free-flyer).
    pub fn actuated_joint_names(&self) -> Vec<String> {
        let first = if self.has_free_flyer { 2 } else { 1 };
        self.names[first..].to_vec()
    }

    /// Number of actuated velocity coordinates (`nv − 6` with a free-flyer).
    pub fn n_actuated(&self) -> usize {
        if self.has_free_flyer { self.nv - 6 } else { self.nv }
    }

    /// Checks a configuration vector: length, finiteness, free-flyer quaternion norm.
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        check_vector("q", q, self.nq)?;
        if self.has_free_flyer {
            let j = 1;
            let i = self.idx_q[j] + 3;
            let n = (q[i] * q[i] + q[i + 1] * q[i + 1] + q[i + 2] * q[i + 2] + q[i + 3] * q[i + 3]).sqrt();
            if (n - 1.0).abs() > 1e-3 {
                return Err(RbdError::BadQuaternion { what: "q", norm: n });
            }
        }
        for j in 1..self.njoints {
            if let JointKind::RevoluteUnbounded { .. } = self.joints[j] {
                let i = self.idx_q[j];
                let n = (q[i] * q[i] + q[i + 1] * q[i + 1]).sqrt();
                if n < 1e-9 {
                    return Err(RbdError::InvalidArgument(format!(
                        "q: (cos, sin) pair of continuous joint '{}' is zero",
                        self.names[j]
                    )));
                }
            }
        }
        Ok(())
    }

    /// Checks a velocity-sized vector (length `nv`, finite).
    pub fn check_v(&self, what: &'static str, v: &[f64]) -> Result<()> {
        check_vector(what, v, self.nv)
    }

    /// Fills the derived structure (supports, subtrees, dof parents) from `parents`/`joints`.
    pub(crate) fn finalize(&mut self) {
        let n = self.njoints;
        self.supports = vec![Vec::new(); n];
        for i in 1..n {
            let mut s = self.supports[self.parents[i]].clone();
            s.push(i);
            self.supports[i] = s;
        }
        self.subtrees = vec![Vec::new(); n];
        for i in (0..n).rev() {
            let mut s = vec![i];
            for c in (i + 1)..n {
                if self.parents[c] == i && c != i {
                    s.extend(self.subtrees[c].iter().copied());
                }
            }
            s.sort_unstable();
            self.subtrees[i] = s;
        }
        if self.armature.len() != self.nv {
            self.armature = vec![0.0; self.nv];
        }
        self.dof_parent = vec![usize::MAX; self.nv];
        self.dof_joint = vec![0; self.nv];
        for j in 1..n {
            let iv = self.idx_v[j];
            for k in 0..self.nvs[j] {
                self.dof_joint[iv + k] = j;
                self.dof_parent[iv + k] = if k > 0 {
                    iv + k - 1
                } else {
                    let p = self.parents[j];
                    if p == 0 { usize::MAX } else { self.idx_v[p] + self.nvs[p] - 1 }
                };
            }
        }
        self.dof_ancestors.clear();
        self.dof_ancestors_start = Vec::with_capacity(self.nv + 1);
        self.dof_ancestors_start.push(0);
        for k in 0..self.nv {
            let mut i = self.dof_parent[k];
            while i != usize::MAX {
                self.dof_ancestors.push(i);
                i = self.dof_parent[i];
            }
            self.dof_ancestors_start.push(self.dof_ancestors.len());
        }
    }
}

pub(crate) fn check_vector(what: &'static str, x: &[f64], n: usize) -> Result<()> {
    if x.len() != n {
        return Err(RbdError::WrongLength { what, expected: n, got: x.len() });
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(RbdError::NonFiniteInput { what, index: i });
    }
    Ok(())
}
