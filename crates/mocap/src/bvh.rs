//! The BVH format: a `HIERARCHY` of joints (name, `OFFSET` from the parent, `CHANNELS` in the
//! order they are stored and applied, an optional `End Site`), then `MOTION`: `Frames:`,
//! `Frame Time:` and one line of channel values per frame (positions in file units, rotations in
//! degrees).
use crate::error::{MocapError, Result};
use nalgebra::Vector3;
use std::path::Path;

/// One channel of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Channel {
    Xposition,
    Yposition,
    Zposition,
    Xrotation,
    Yrotation,
    Zrotation,
}

impl Channel {
    fn parse(s: &str) -> Option<Channel> {
        Some(match s {
            "Xposition" => Channel::Xposition,
            "Yposition" => Channel::Yposition,
            "Zposition" => Channel::Zposition,
            "Xrotation" => Channel::Xrotation,
            "Yrotation" => Channel::Yrotation,
            "Zrotation" => Channel::Zrotation,
            _ => return None,
        })
    }
}

/// A joint of the hierarchy.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub parent: Option<usize>,
    /// Offset from the parent joint, in the parent's frame (file units).
    pub offset: Vector3<f64>,
    pub channels: Vec<Channel>,
    /// Index of this joint's first channel in a frame's values.
    pub first_channel: usize,
    /// The end site's offset, for a leaf.
    pub end_site: Option<Vector3<f64>>,
}

/// A recording: the hierarchy (parents before children) and the frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    pub joints: Vec<Joint>,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Channel values, `channels()` per frame, frame after frame.
    values: Vec<f64>,
    channels: usize,
}

struct Lines<'a> {
    tokens: Vec<(usize, &'a str)>,
    at: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        let tokens = text.lines().enumerate().flat_map(|(i, l)| l.split_whitespace().map(move |t| (i + 1, t))).collect();
        Lines { tokens, at: 0 }
    }
    fn line(&self) -> usize {
        self.tokens.get(self.at).or(self.tokens.last()).map_or(1, |t| t.0)
    }
    fn err<T>(&self, message: impl Into<String>) -> Result<T> {
        Err(MocapError::Parse { line: self.line(), message: message.into() })
    }
    fn next(&mut self, what: &str) -> Result<&'a str> {
        match self.tokens.get(self.at) {
            Some(&(_, t)) => {
                self.at += 1;
                Ok(t)
            }
            None => self.err(format!("the file ends where {what} was expected")),
        }
    }
    fn expect(&mut self, word: &str) -> Result<()> {
        let t = self.next(word)?;
        if t == word { Ok(()) } else { self.at -= 1; self.err(format!("expected `{word}`, found `{t}`")) }
    }
    fn number(&mut self, what: &str) -> Result<f64> {
        let t = self.next(what)?;
        match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => {
                self.at -= 1;
                self.err(format!("{what}: expected a finite number, found `{t}`"))
            }
        }
    }
    fn vector(&mut self, what: &str) -> Result<Vector3<f64>> {
        Ok(Vector3::new(self.number(what)?, self.number(what)?, self.number(what)?))
    }
}

impl Bvh {
    pub fn from_file(path: impl AsRef<Path>) -> Result<Bvh> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| MocapError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Bvh::parse(&text)
    }

    /// Parses BVH text; a malformed file is an error naming its line.
    pub fn parse(text: &str) -> Result<Bvh> {
        let mut p = Lines::new(text);
        p.expect("HIERARCHY")?;
        p.expect("ROOT")?;
        let mut joints = Vec::new();
        let mut channels = 0;
        parse_joint(&mut p, None, &mut joints, &mut channels)?;
        p.expect("MOTION")?;
        p.expect("Frames:")?;
        let frames = p.number("the frame count")?;
        if frames < 0.0 || frames.fract() != 0.0 {
            p.at -= 1;
            return p.err(format!("Frames: {frames} is not a count"));
        }
        p.expect("Frame")?;
        p.expect("Time:")?;
        let frame_time = p.number("the frame time")?;
        if frame_time <= 0.0 {
            p.at -= 1;
            return p.err(format!("Frame Time: {frame_time} must be positive"));
        }
        let mut values = Vec::with_capacity(frames as usize * channels);
        for _ in 0..frames as usize * channels {
            values.push(p.number("a channel value")?);
        }
        if p.at < p.tokens.len() {
            return p.err(format!("{} values after the {} frames the header announces", p.tokens.len() - p.at, frames));
        }
        Ok(Bvh { joints, frame_time, values, channels })
    }

    pub fn frames(&self) -> usize {
        self.values.len().checked_div(self.channels).unwrap_or(0)
    }
    pub fn channels(&self) -> usize {
        self.channels
    }
    /// One frame's channel values.
    pub fn frame(&self, k: usize) -> Result<&[f64]> {
        if k >= self.frames() {
            return Err(MocapError::FrameOutOfRange { frame: k, frames: self.frames() });
        }
        Ok(&self.values[k * self.channels..(k + 1) * self.channels])
    }
    pub fn joint_index(&self, name: &str) -> Result<usize> {
        self.joints.iter().position(|j| j.name == name).ok_or_else(|| MocapError::UnknownJoint(name.to_string()))
    }
    /// Drops the first `n` frames (the CMU conversion's frame 0 is a synthetic T-pose).
    pub fn skip_frames(&mut self, n: usize) {
        let n = n.min(self.frames());
        self.values.drain(..n * self.channels);
    }
}

fn parse_joint(p: &mut Lines, parent: Option<usize>, joints: &mut Vec<Joint>, channels: &mut usize) -> Result<()> {
    let name = p.next("a joint name")?.to_string();
    p.expect("{")?;
    p.expect("OFFSET")?;
    let offset = p.vector("OFFSET")?;
    p.expect("CHANNELS")?;
    let n = p.number("the channel count")?;
    if !(0.0..=6.0).contains(&n) || n.fract() != 0.0 {
        p.at -= 1;
        return p.err(format!("CHANNELS {n}: between 0 and 6"));
    }
    let mut chans = Vec::new();
    for _ in 0..n as usize {
        let t = p.next("a channel name")?;
        match Channel::parse(t) {
            Some(c) => chans.push(c),
            None => {
                p.at -= 1;
                return p.err(format!("unknown channel `{t}`"));
            }
        }
    }
    let index = joints.len();
    joints.push(Joint { name, parent, offset, channels: chans, first_channel: *channels, end_site: None });
    *channels += n as usize;
    loop {
        match p.next("JOINT, End Site or `}`")? {
            "JOINT" => parse_joint(p, Some(index), joints, channels)?,
            "End" => {
                p.expect("Site")?;
                p.expect("{")?;
                p.expect("OFFSET")?;
                joints[index].end_site = Some(p.vector("the end site's OFFSET")?);
                p.expect("}")?;
            }
            "}" => return Ok(()),
            t => {
                p.at -= 1;
                return p.err(format!("expected JOINT, End Site or `}}`, found `{t}`"));
            }
        }
    }
}
