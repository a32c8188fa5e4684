//! The calibration (4.4): the desired pose of robot frame `q_i` from human node `m_i`,
//! `ᵂT*_qi(t) = ᵂT_M · ᴹT_mi(t) · ^{mi}T_qi`.
//!
//! * `ᴹT_mi(t)`: the node's pose in the recording ([`osid_mocap::Recording::pose`], z up,
//!   metres: a BVH skeleton's joint, or a node made of C3D markers). Its position is the joint centre; its orientation, where a link asks for one, is
//!   built from the segment geometry ([`Orientation`]), which does not depend on how the capture
//!   software oriented its joint frames.
//! * `ᵂT_M`: a similarity, `p ↦ s R_z(−ψ₀)(p − h₀) + r₀ + δ_z e_z`. The scale `s` is the ratio of
//!   the robot's leg length (hip to ankle) to the human's; `h₀` is the human pelvis on the floor
//!   and `ψ₀` its heading at the calibration frame; `r₀` the robot's base on the floor at its
//!   reference configuration; `δ_z` lifts the scaled ankles to the robot's ankle height, so the
//!   soles are on the floor when the human's feet are.
//! * `^{mi}T_qi`: the rotation of robot frame `q_i` relative to the base at the neutral
//!   configuration (the segment frames have the base's axes, x forward and z up, when the human
//!   stands straight), no translation (nodes and frames are both joint centres).
use crate::error::{ImitationError, Result};
use nalgebra::{Matrix3, Rotation3, Vector3};
use osid_mocap::{Pose, Recording};
use osid_rbd::{Model, SE3};

/// How a link's orientation target is built from the skeleton's nodes (world axes).
#[derive(Clone, Debug, PartialEq)]
pub enum Orientation {
    /// Position only.
    None,
    /// `x` = the horizontal part of `to − from`, `z` up: a foot flat on the floor, heading along it.
    Heading { from: String, to: String },
    /// `y` = `left − right`, `z` = `upper − lower` made orthogonal to `y`, `x = y × z`: the pelvis
    /// (hips and spine), the chest (shoulders and neck).
    Lateral { left: String, right: String, lower: String, upper: String },
}

/// One human node mapped onto one robot frame, with the weights of (4.2): the position error
/// counts with `w_p`, the angle with `w_o = 1 − w_p` (an orientation-less link has `w_p = 1`).
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub node: String,
    pub frame: String,
    pub orientation: Orientation,
    pub position_weight: f64,
}

impl Link {
    pub fn position(node: &str, frame: &str) -> Link {
        Link { node: node.into(), frame: frame.into(), orientation: Orientation::None, position_weight: 1.0 }
    }
    pub fn pose(node: &str, frame: &str, orientation: Orientation, position_weight: f64) -> Link {
        Link { node: node.into(), frame: frame.into(), orientation, position_weight }
    }
    /// `w_o = 1 − w_p` for a link with an orientation, else 0.
    pub fn orientation_weight(&self) -> f64 {
        if self.orientation == Orientation::None { 0.0 } else { 1.0 - self.position_weight }
    }
}

/// The CMU (MotionBuilder-named) skeleton onto hrp2c: the pelvis and chest orientations, the
/// hips, knees and ankles (feet flat, heading along the foot), elbows and wrists. The pelvis
/// and chest have no position target and the shoulders none: the robot's trunk is longer and its
/// shoulders wider than the human's scaled by the legs, and their positions would pull the
/// trunk down and the arms in.
pub fn hrp2c_cmu_links() -> Vec<Link> {
    let heading = |from: &str, to: &str| Orientation::Heading { from: from.into(), to: to.into() };
    let mut links = vec![
        Link::pose("Hips", "BODY", Orientation::Lateral { left: "LeftUpLeg".into(), right: "RightUpLeg".into(), lower: "Hips".into(), upper: "Spine1".into() }, 0.0),
        Link::pose("Neck", "CHEST_LINK1", Orientation::Lateral { left: "LeftArm".into(), right: "RightArm".into(), lower: "Spine".into(), upper: "Neck".into() }, 0.0),
    ];
    for (h, r) in [("Left", "L"), ("Right", "R")] {
        links.push(Link::position(&format!("{h}UpLeg"), &format!("{r}LEG_JOINT0")));
        links.push(Link::position(&format!("{h}Leg"), &format!("{r}LEG_JOINT3")));
        links.push(Link::pose(&format!("{h}Foot"), &format!("{r}LEG_JOINT5"), heading(&format!("{h}Foot"), &format!("{h}ToeBase")), 0.5));
        links.push(Link::position(&format!("{h}ForeArm"), &format!("{r}ARM_JOINT3")));
        links.push(Link::position(&format!("{h}Hand"), &format!("{r}ARM_JOINT5")));
    }
    links
}

/// A link resolved against the skeleton and the model.
#[derive(Clone, Debug)]
pub(crate) struct Resolved {
    pub node: usize,
    pub frame: usize,
    pub rule: Rule,
    /// `^{mi}R_qi`: the frame's rotation relative to the base at the neutral configuration.
    pub offset: Matrix3<f64>,
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Rule {
    None,
    Heading { from: usize, to: usize },
    Lateral { left: usize, right: usize, lower: usize, upper: usize },
}

/// The calibration: the links resolved, and `ᵂT_M`.
#[derive(Clone, Debug)]
pub struct Calibration {
    pub links: Vec<Link>,
    pub(crate) resolved: Vec<Resolved>,
    /// `s`, `R_z(−ψ₀)`, `h₀`, `r₀ + δ_z e_z`.
    pub scale: f64,
    pub heading: Rotation3<f64>,
    pub human_origin: Vector3<f64>,
    pub robot_origin: Vector3<f64>,
}

/// The human leg, hip to knee to ankle (straight).
const LEG: [&str; 3] = ["LeftUpLeg", "LeftLeg", "LeftFoot"];
/// The robot leg, hip to ankle: frames for the same joints.
const ROBOT_LEG: [&str; 2] = ["LLEG_JOINT0", "LLEG_JOINT4"];
/// The ankles, to put the soles on the floor.
const ANKLES: [(&str, &str); 2] = [("LeftFoot", "LLEG_JOINT4"), ("RightFoot", "RLEG_JOINT4")];

impl Calibration {
    /// Resolves `links` (every node and frame must exist: an unknown one is an error naming it)
    /// and computes `ᵂT_M` from the human at frame `frame` and the robot at `q_ref`, whose base
    /// stands with its soles on the floor.
    pub fn new(recording: &dyn Recording, model: &Model, links: Vec<Link>, frame: usize, q_ref: &[f64]) -> Result<Calibration> {
        let resolved = links.iter().map(|l| resolve(recording, model, l)).collect::<Result<Vec<_>>>()?;
        let pose = recording.pose(frame)?;
        let mut data = model.create_data();
        osid_rbd::forward_kinematics(model, &mut data, q_ref)?;
        let robot = |f: &str| -> Result<Vector3<f64>> {
            let id = model.frame_id(f).map_err(|_| ImitationError::UnknownFrame { link: "leg length".into(), frame: f.into() })?;
            Ok(osid_rbd::frame_placement(model, &data, id).translation)
        };
        let human = |n: &str| -> Result<usize> { Ok(recording.node_index(n)?) };
        let human_leg = recording.segment_length(human(LEG[0])?, human(LEG[1])?)? + recording.segment_length(human(LEG[1])?, human(LEG[2])?)?;
        let robot_leg = (robot(ROBOT_LEG[0])? - robot(ROBOT_LEG[1])?).norm();
        if !(human_leg > 0.0 && robot_leg > 0.0) {
            return Err(ImitationError::Invalid(format!("leg lengths: human {human_leg} m, robot {robot_leg} m")));
        }
        let scale = robot_leg / human_leg;
        let hips = pose.joints[human("Hips")?].translation.vector;
        let (l, r) = (pose.joints[human("LeftUpLeg")?].translation.vector, pose.joints[human("RightUpLeg")?].translation.vector);
        let y = l - r;
        let psi = (-y.x).atan2(y.y);
        let heading = Rotation3::from_axis_angle(&Vector3::z_axis(), -psi);
        let human_origin = Vector3::new(hips.x, hips.y, 0.0);
        let base = q_ref[..3].to_vec();
        let mut robot_origin = Vector3::new(base[0], base[1], 0.0);
        let mut lift = 0.0;
        for (n, f) in ANKLES {
            let h = pose.joints[human(n)?].translation.vector;
            lift += robot(f)?.z - scale * h.z;
        }
        robot_origin.z = lift / ANKLES.len() as f64;
        Ok(Calibration { links, resolved, scale, heading, human_origin, robot_origin })
    }

    /// `ᵂT_M p`: a human point in the robot's world.
    pub fn point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.heading * (p - self.human_origin) * self.scale + self.robot_origin
    }

    /// The targets `ᵂT*_qi` of every link at one human pose (4.4), in link order.
    pub fn targets(&self, pose: &Pose, out: &mut Vec<SE3>) {
        out.clear();
        for r in &self.resolved {
            let p = self.point(&pose.joints[r.node].translation.vector);
            let rot = match segment_axes(pose, r.rule) {
                Some(m) => self.heading.matrix() * m * r.offset,
                None => Matrix3::identity(),
            };
            out.push(SE3::new(rot, p));
        }
    }

    /// The links' robot frame ids, in order.
    pub fn frame_ids(&self) -> impl Iterator<Item = usize> + '_ {
        self.resolved.iter().map(|r| r.frame)
    }
}

/// The segment frame of a rule at a pose (world axes), `None` for position-only links.
fn segment_axes(pose: &Pose, rule: Rule) -> Option<Matrix3<f64>> {
    let at = |i: usize| pose.joints[i].translation.vector;
    let (x, y, z) = match rule {
        Rule::None => return None,
        Rule::Heading { from, to } => {
            let d = at(to) - at(from);
            let x = Vector3::new(d.x, d.y, 0.0).try_normalize(1e-9).unwrap_or_else(Vector3::x);
            let z = Vector3::z();
            (x, z.cross(&x), z)
        }
        Rule::Lateral { left, right, lower, upper } => {
            let y = (at(left) - at(right)).try_normalize(1e-9).unwrap_or_else(Vector3::y);
            let u = at(upper) - at(lower);
            let z = (u - y * y.dot(&u)).try_normalize(1e-9).unwrap_or_else(Vector3::z);
            (y.cross(&z), y, z)
        }
    };
    Some(Matrix3::from_columns(&[x, y, z]))
}

fn resolve(recording: &dyn Recording, model: &Model, link: &Link) -> Result<Resolved> {
    let name = format!("{} -> {}", link.node, link.frame);
    let node = |n: &str| recording.node_index(n).map_err(|_| ImitationError::UnknownNode { link: name.clone(), node: n.into() });
    let frame = model.frame_id(&link.frame).map_err(|_| ImitationError::UnknownFrame { link: name.clone(), frame: link.frame.clone() })?;
    if !(0.0..=1.0).contains(&link.position_weight) || (link.orientation == Orientation::None && link.position_weight == 0.0) {
        return Err(ImitationError::Invalid(format!("link {name}: position weight {} (in [0, 1], > 0 without an orientation)", link.position_weight)));
    }
    let rule = match &link.orientation {
        Orientation::None => Rule::None,
        Orientation::Heading { from, to } => Rule::Heading { from: node(from)?, to: node(to)? },
        Orientation::Lateral { left, right, lower, upper } => Rule::Lateral { left: node(left)?, right: node(right)?, lower: node(lower)?, upper: node(upper)? },
    };
    // The frame's rotation relative to the base at the neutral configuration.
    let mut data = model.create_data();
    osid_rbd::forward_kinematics(model, &mut data, &osid_rbd::neutral(model))?;
    let offset = data.oMi[1].rotation.transpose() * osid_rbd::frame_placement(model, &data, frame).rotation;
    Ok(Resolved { node: node(&link.node)?, frame, rule, offset })
}
