//! The skeleton's forward kinematics: each joint's local transform is its `OFFSET` (plus its
//! position channels) then its rotation channels applied in the order stored,
//! `R = R_c1(θ1) R_c2(θ2) R_c3(θ3)`; world poses are composed from the root. The world is then
//! re-expressed in the robot's convention (z up, x forward, metres), so that a node's pose is
//! the thesis's `ᴹT_mi(t)` in the frame `ᵂT_M` maps to the robot's world (4.4).
use crate::bvh::{Bvh, Channel};
use crate::error::{MocapError, Result};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// How file coordinates become the robot's world: `p_world = scale · A p_file`, orientations
/// `A R Aᵀ`, with `A` a rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldConvention {
    pub scale: f64,
    pub axes: Rotation3<f64>,
}

impl WorldConvention {
    /// The CMU recordings: y up, the subject facing +z, units of `(1/0.45)·2.54 cm`
    /// (0.056444 m): world x = file z, world y = file x, world z = file y.
    pub fn cmu() -> Self {
        WorldConvention { scale: 2.54 / 45.0, ..WorldConvention::y_up() }
    }

    /// A file with y up and z forward, in metres: world x = file z, world y = file x, world z =
    /// file y.
    pub fn y_up() -> Self {
        let a = Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        WorldConvention { scale: 1.0, axes: Rotation3::from_matrix_unchecked(a) }
    }

    /// A file with z up, in metres (the usual C3D laboratory frame).
    pub fn identity() -> Self {
        WorldConvention { scale: 1.0, axes: Rotation3::identity() }
    }
}

/// The world poses of every joint (and end site) at one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub joints: Vec<Isometry3<f64>>,
    /// The end site of joint `i`, if it has one.
    pub end_sites: Vec<Option<Vector3<f64>>>,
}

/// A recording with its world convention.
#[derive(Clone, Debug)]
pub struct Skeleton {
    pub bvh: Bvh,
    pub world: WorldConvention,
}

fn axis_rotation(c: Channel, degrees: f64) -> Option<UnitQuaternion<f64>> {
    let a = degrees.to_radians();
    match c {
        Channel::Xrotation => Some(UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)),
        Channel::Yrotation => Some(UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a)),
        Channel::Zrotation => Some(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)),
        _ => None,
    }
}

fn axis_position(c: Channel) -> Option<usize> {
    match c {
        Channel::Xposition => Some(0),
        Channel::Yposition => Some(1),
        Channel::Zposition => Some(2),
        _ => None,
    }
}

impl Skeleton {
    pub fn new(bvh: Bvh, world: WorldConvention) -> Result<Skeleton> {
        if !(world.scale.is_finite() && world.scale > 0.0) {
            return Err(MocapError::Invalid(format!("scale {}: a positive number", world.scale)));
        }
        Ok(Skeleton { bvh, world })
    }

    /// The time of frame `k` (s).
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.bvh.frame_time
    }

    /// The world poses at frame `k`, in the world convention.
    pub fn pose(&self, k: usize) -> Result<Pose> {
        let values = self.bvh.frame(k)?;
        let mut file: Vec<Isometry3<f64>> = Vec::with_capacity(self.bvh.joints.len());
        for j in &self.bvh.joints {
            let mut t = j.offset;
            let mut r = UnitQuaternion::identity();
            for (c, &v) in j.channels.iter().zip(&values[j.first_channel..]) {
                if let Some(axis) = axis_position(*c) {
                    t[axis] += v;
                } else if let Some(q) = axis_rotation(*c, v) {
                    r *= q;
                }
            }
            let local = Isometry3::from_parts(Translation3::from(t), r);
            file.push(match j.parent {
                Some(p) => file[p] * local,
                None => local,
            });
        }
        let end_sites = self.bvh.joints.iter().zip(&file).map(|(j, w)| j.end_site.map(|e| self.point(&(w * nalgebra::Point3::from(e)).coords))).collect();
        Ok(Pose { joints: file.iter().map(|w| self.iso(w)).collect(), end_sites })
    }

    fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.world.scale * (self.world.axes * p)
    }

    fn iso(&self, w: &Isometry3<f64>) -> Isometry3<f64> {
        let a = UnitQuaternion::from_rotation_matrix(&self.world.axes);
        Isometry3::from_parts(Translation3::from(self.point(&w.translation.vector)), a * w.rotation * a.inverse())
    }

    /// A joint's world position over every frame.
    pub fn trajectory(&self, joint: &str) -> Result<Vec<Vector3<f64>>> {
        let i = self.bvh.joint_index(joint)?;
        (0..self.bvh.frames()).map(|k| Ok(self.pose(k)?.joints[i].translation.vector)).collect()
    }
}
