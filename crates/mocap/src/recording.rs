//! A recording as the calibration (4.4), the retargeting and the step detection (4.6) read it:
//! named nodes with a world position per frame (z up, metres), a frame time, and the segment
//! lengths that set the calibration's scale. [`Skeleton`] (a BVH hierarchy) and [`MarkerNodes`]
//! (C3D markers) are recordings.
use crate::c3d::Markers;
use crate::error::{MocapError, Result};
use crate::skeleton::{Pose, Skeleton, WorldConvention};
use nalgebra::{Isometry3, Translation3, Vector3};

pub trait Recording {
    fn frames(&self) -> usize;
    /// Seconds per frame.
    fn frame_time(&self) -> f64;
    fn time(&self, k: usize) -> f64 {
        k as f64 * self.frame_time()
    }
    fn node_index(&self, name: &str) -> Result<usize>;
    /// The nodes' names, in index order.
    fn node_names(&self) -> Vec<String>;
    /// Every node's world pose at frame `k` (a marker node's orientation is the identity).
    fn pose(&self, k: usize) -> Result<Pose>;
    /// The pairs `(node, parent)` drawn as bones.
    fn bones(&self) -> Vec<(usize, usize)>;
    /// The length of the segment between nodes `a` and `b` (m).
    fn segment_length(&self, a: usize, b: usize) -> Result<f64>;
    /// A node's world position over every frame.
    fn trajectory(&self, name: &str) -> Result<Vec<Vector3<f64>>> {
        let i = self.node_index(name)?;
        (0..self.frames()).map(|k| Ok(self.pose(k)?.joints[i].translation.vector)).collect()
    }
}

impl Recording for Skeleton {
    fn frames(&self) -> usize {
        self.bvh.frames()
    }
    fn frame_time(&self) -> f64 {
        self.bvh.frame_time
    }
    fn node_index(&self, name: &str) -> Result<usize> {
        self.bvh.joint_index(name)
    }
    fn node_names(&self) -> Vec<String> {
        self.bvh.joints.iter().map(|j| j.name.clone()).collect()
    }
    fn pose(&self, k: usize) -> Result<Pose> {
        Skeleton::pose(self, k)
    }
    fn bones(&self) -> Vec<(usize, usize)> {
        self.bvh.joints.iter().enumerate().filter_map(|(i, j)| j.parent.map(|p| (i, p))).collect()
    }
    /// A joint and its parent: the child's `OFFSET` (rigid); any other pair: the distance at
    /// the first frame.
    fn segment_length(&self, a: usize, b: usize) -> Result<f64> {
        let joint = |i: usize| self.bvh.joints.get(i).ok_or_else(|| MocapError::Invalid(format!("joint index {i}")));
        let (ja, jb) = (joint(a)?, joint(b)?);
        if jb.parent == Some(a) {
            return Ok(jb.offset.norm() * self.world.scale);
        }
        if ja.parent == Some(b) {
            return Ok(ja.offset.norm() * self.world.scale);
        }
        let p = Skeleton::pose(self, 0)?;
        Ok((p.joints[a].translation.vector - p.joints[b].translation.vector).norm())
    }
}

/// How a C3D file's markers become nodes: each node is the mean of its markers (a joint centre
/// between a lateral and a medial marker, a pelvis among four), and `bones` join nodes for the
/// drawing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeMap {
    pub nodes: Vec<(String, Vec<String>)>,
    pub bones: Vec<(String, String)>,
}

/// The CMU skeleton's hierarchy, `(joint, parent)`, for drawing nodes named after its joints.
const CMU_PARENTS: &[(&str, &str)] = &[
    ("LHipJoint", "Hips"), ("LeftUpLeg", "LHipJoint"), ("LeftLeg", "LeftUpLeg"), ("LeftFoot", "LeftLeg"), ("LeftToeBase", "LeftFoot"),
    ("RHipJoint", "Hips"), ("RightUpLeg", "RHipJoint"), ("RightLeg", "RightUpLeg"), ("RightFoot", "RightLeg"), ("RightToeBase", "RightFoot"),
    ("LowerBack", "Hips"), ("Spine", "LowerBack"), ("Spine1", "Spine"), ("Neck", "Spine1"), ("Neck1", "Neck"), ("Head", "Neck1"),
    ("LeftShoulder", "Spine1"), ("LeftArm", "LeftShoulder"), ("LeftForeArm", "LeftArm"), ("LeftHand", "LeftForeArm"),
    ("RightShoulder", "Spine1"), ("RightArm", "RightShoulder"), ("RightForeArm", "RightArm"), ("RightHand", "RightForeArm"),
];

impl NodeMap {
    /// One node per listed marker, named after it: markers placed at the joint centres (the
    /// joint-centre points many capture pipelines export).
    pub fn same_names<S: AsRef<str>>(markers: &[S]) -> NodeMap {
        NodeMap { nodes: markers.iter().map(|m| (m.as_ref().to_string(), vec![m.as_ref().to_string()])).collect(), bones: vec![] }
    }

    /// Bones between the nodes named after the CMU skeleton's joints: each such node to its
    /// nearest ancestor among the nodes (a knee to its hip, a hip to the pelvis when the file
    /// has no `LHipJoint`), so that the replay draws the skeleton as a BVH file's.
    pub fn with_cmu_bones(mut self) -> NodeMap {
        let has = |n: &str| self.nodes.iter().any(|(m, _)| m == n);
        let parent = |n: &str| CMU_PARENTS.iter().find(|(c, _)| *c == n).map(|(_, p)| *p);
        let mut bones = vec![];
        for (node, _) in &self.nodes {
            let mut p = parent(node);
            while let Some(q) = p {
                if has(q) {
                    bones.push((node.clone(), q.to_string()));
                    break;
                }
                p = parent(q);
            }
        }
        self.bones = bones;
        self
    }
}

/// A C3D recording's nodes, their markers' gaps filled, in the world convention.
#[derive(Clone, Debug)]
pub struct MarkerNodes {
    pub names: Vec<String>,
    /// Per frame, per node: the world position (m).
    positions: Vec<Vec<Vector3<f64>>>,
    bones: Vec<(usize, usize)>,
    pub frame_time: f64,
    /// Per node, the most frames filled in any one of its markers.
    pub filled: Vec<usize>,
}

impl MarkerNodes {
    /// The nodes of `map` from `markers`, expressed by `world` (`p_world = scale · A p_file`,
    /// `p_file` in metres). A marker's gap of at most `max_gap` seconds is filled: linearly
    /// between the frames around it, held at the recording's ends; a longer one is an error
    /// naming the node, the marker and the frames.
    pub fn new(markers: &Markers, map: &NodeMap, world: WorldConvention, max_gap: f64) -> Result<MarkerNodes> {
        if map.nodes.is_empty() || markers.frames.is_empty() {
            return Err(MocapError::Invalid(format!("{} nodes over {} frames: nothing to retarget", map.nodes.len(), markers.frames.len())));
        }
        if !(max_gap.is_finite() && max_gap >= 0.0 && world.scale.is_finite() && world.scale > 0.0) {
            return Err(MocapError::Invalid(format!("max_gap {max_gap} s (≥ 0), scale {} (> 0)", world.scale)));
        }
        let max = (max_gap / markers.frame_time).floor() as usize;
        let frames = markers.frames.len();
        let mut positions = vec![Vec::with_capacity(map.nodes.len()); frames];
        let mut filled = Vec::with_capacity(map.nodes.len());
        for (node, labels) in &map.nodes {
            if labels.is_empty() {
                return Err(MocapError::Invalid(format!("node {node:?} has no marker")));
            }
            let mut sum = vec![Vector3::zeros(); frames];
            let mut gaps = 0;
            for label in labels {
                let (track, n) = filled_track(markers, markers.marker_index(label)?, max).map_err(|(first, last)| MocapError::Gap { node: node.clone(), marker: label.clone(), first, last, max })?;
                gaps = gaps.max(n);
                sum.iter_mut().zip(track).for_each(|(s, p)| *s += p);
            }
            for (f, s) in sum.iter().enumerate() {
                positions[f].push(world.scale * (world.axes * (s / labels.len() as f64)));
            }
            filled.push(gaps);
        }
        let index = |n: &str| map.nodes.iter().position(|(m, _)| m == n).ok_or_else(|| MocapError::UnknownJoint(n.into()));
        let bones = map.bones.iter().map(|(a, b)| Ok((index(a)?, index(b)?))).collect::<Result<Vec<_>>>()?;
        Ok(MarkerNodes { names: map.nodes.iter().map(|(n, _)| n.clone()).collect(), positions, bones, frame_time: markers.frame_time, filled })
    }
}

/// One marker's positions with its gaps of at most `max` frames filled, and how many frames
/// were filled; `Err((first, last))` for the first longer gap.
fn filled_track(markers: &Markers, m: usize, max: usize) -> std::result::Result<(Vec<Vector3<f64>>, usize), (usize, usize)> {
    let raw: Vec<Option<Vector3<f64>>> = markers.frames.iter().map(|f| f[m]).collect();
    let mut out = Vec::with_capacity(raw.len());
    let mut count = 0;
    let mut f = 0;
    while f < raw.len() {
        if let Some(p) = raw[f] {
            out.push(p);
            f += 1;
            continue;
        }
        let end = (f..raw.len()).find(|&k| raw[k].is_some()).unwrap_or(raw.len());
        if end - f > max {
            return Err((f, end - 1));
        }
        let before = f.checked_sub(1).and_then(|k| raw[k]);
        let after = raw.get(end).copied().flatten();
        for k in f..end {
            out.push(match (before, after) {
                (Some(a), Some(b)) => a + (b - a) * ((k + 1 - f) as f64 / (end + 1 - f) as f64),
                (Some(a), None) => a,
                (None, Some(b)) => b,
                (None, None) => return Err((f, end - 1)),
            });
        }
        count += end - f;
        f = end;
    }
    Ok((out, count))
}

impl Recording for MarkerNodes {
    fn frames(&self) -> usize {
        self.positions.len()
    }
    fn frame_time(&self) -> f64 {
        self.frame_time
    }
    fn node_index(&self, name: &str) -> Result<usize> {
        self.names.iter().position(|n| n == name).ok_or_else(|| MocapError::UnknownJoint(name.into()))
    }
    fn node_names(&self) -> Vec<String> {
        self.names.clone()
    }
    fn pose(&self, k: usize) -> Result<Pose> {
        let p = self.positions.get(k).ok_or(MocapError::FrameOutOfRange { frame: k, frames: self.positions.len() })?;
        Ok(Pose { joints: p.iter().map(|x| Isometry3::from_parts(Translation3::from(*x), Default::default())).collect(), end_sites: vec![None; p.len()] })
    }
    fn bones(&self) -> Vec<(usize, usize)> {
        self.bones.clone()
    }
    /// The median over the frames of the nodes' distance: markers on skin move against the
    /// bones, and the median is the length a rigid segment would have.
    fn segment_length(&self, a: usize, b: usize) -> Result<f64> {
        if a >= self.names.len() || b >= self.names.len() {
            return Err(MocapError::Invalid(format!("node indices {a}, {b} of {}", self.names.len())));
        }
        let mut d: Vec<f64> = self.positions.iter().map(|p| (p[a] - p[b]).norm()).collect();
        d.sort_by(f64::total_cmp);
        Ok(d[d.len() / 2])
    }
}

/// Which file axis is up in a C3D file (its laboratory frame); the calibration turns the
/// heading, so only the vertical matters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Up {
    #[default]
    Z,
    Y,
}

impl std::str::FromStr for Up {
    type Err = String;
    /// `"z"` or `"y"`, the spelling of the TOML and Python options.
    fn from_str(s: &str) -> std::result::Result<Up, String> {
        match s {
            "z" => Ok(Up::Z),
            "y" => Ok(Up::Y),
            u => Err(format!("up {u:?}: \"z\" or \"y\"")),
        }
    }
}

/// How [`open`] reads a file.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadOptions {
    /// C3D: the nodes made of markers; `None`: one node per marker, named after it (those named
    /// after the CMU skeleton's joints joined by its bones, [`NodeMap::with_cmu_bones`]).
    pub nodes: Option<NodeMap>,
    pub up: Up,
    /// C3D: the longest marker gap filled (s).
    pub max_gap: f64,
    /// BVH: frames dropped from the start (the CMU files' frame 0 is a synthetic T-pose).
    pub bvh_skip_frames: usize,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions { nodes: None, up: Up::Z, max_gap: 0.25, bvh_skip_frames: 0 }
    }
}

/// Reads a recording by its extension: `.c3d` markers made nodes by `options`, anything else
/// a BVH file in the CMU convention ([`WorldConvention::cmu`]).
pub fn open(path: &std::path::Path, options: &ReadOptions) -> Result<Box<dyn Recording + Send + Sync>> {
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d")) {
        let mut bvh = crate::Bvh::from_file(path)?;
        bvh.skip_frames(options.bvh_skip_frames);
        return Ok(Box::new(Skeleton::new(bvh, WorldConvention::cmu())?));
    }
    let markers = Markers::from_file(path)?;
    let map = options.nodes.clone().unwrap_or_else(|| NodeMap::same_names(&markers.labels).with_cmu_bones());
    let world = match options.up {
        Up::Z => WorldConvention::identity(),
        Up::Y => WorldConvention::y_up(),
    };
    Ok(Box::new(MarkerNodes::new(&markers, &map, world, options.max_gap)?))
}
