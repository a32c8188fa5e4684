//! The C3D format's point data: labelled 3-D points per frame, read in three phases.
//!
//! 1. **Header** (the first 512-byte block): where the parameters start, the points per frame,
//!    the analog words per frame, the first and last frame, the scale (negative: float data),
//!    where the data start, the frame rate.
//! 2. **Parameters** (from the block the header names; its 4th byte the processor: 84 Intel,
//!    85 DEC, 86 MIPS): group and parameter records, each a signed name length, a group id
//!    (negative for a group), the name, the offset to the next record, then for a parameter its
//!    type (−1 char, 1 byte, 2 int16, 4 float), dimensions and data. `POINT:USED`, `LABELS`
//!    (and `LABELS2`…), `UNITS`, `SCALE`, `RATE`, `DATA_START` and `FRAMES` override the header.
//! 3. **Points** (from `DATA_START`): per frame, per point, x, y, z and a residual word (int16
//!    scaled by `SCALE`, or float), then the frame's analog words (skipped). A negative residual
//!    word marks a point not seen.
//!
//! Integers are little-endian on Intel and DEC, big-endian on MIPS; floats IEEE on Intel and MIPS,
//! VAX F on DEC.
use crate::error::{MocapError, Result};
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// A C3D file's point data.
#[derive(Clone, Debug, PartialEq)]
pub struct Markers {
    /// `POINT:LABELS`, trimmed.
    pub labels: Vec<String>,
    /// Seconds per frame (`1 / POINT:RATE`).
    pub frame_time: f64,
    /// Per frame, per marker: the position in metres (file axes); `None` where the marker was not
    /// seen (a negative residual word or a non-finite coordinate).
    pub frames: Vec<Vec<Option<Vector3<f64>>>>,
}

impl Markers {
    pub fn from_file(path: impl AsRef<Path>) -> Result<Markers> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| MocapError::Io { path: path.display().to_string(), message: e.to_string() })?;
        Markers::from_bytes(&bytes).map_err(|e| match e {
            MocapError::C3d(m) => MocapError::C3d(format!("{}: {m}", path.display())),
            e => e,
        })
    }

    /// Parses a whole C3D file held in memory.
    pub fn from_bytes(bytes: &[u8]) -> Result<Markers> {
        let header = Header::read(bytes)?;
        let params = Parameters::read(bytes, header.parameter_block)?;
        let layout = Layout::new(&header, &params)?;
        let frames = read_points(bytes, &layout, params.processor)?;
        Ok(Markers { labels: layout.labels, frame_time: 1.0 / layout.rate, frames })
    }

    pub fn marker_index(&self, label: &str) -> Result<usize> {
        self.labels.iter().position(|l| l == label).ok_or_else(|| MocapError::UnknownMarker(label.into()))
    }
}

fn bad(m: impl Into<String>) -> MocapError {
    MocapError::C3d(m.into())
}

const BLOCK: usize = 512;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    fn i16(self, b: [u8; 2]) -> i16 {
        match self {
            Processor::Mips => i16::from_be_bytes(b),
            _ => i16::from_le_bytes(b),
        }
    }
    fn f32(self, b: [u8; 4]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            // VAX F: the two 16-bit halves swapped, the exponent biased by 2 more than IEEE's.
            Processor::Dec => f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0,
        }
    }
}

fn take<const N: usize>(bytes: &[u8], at: usize) -> Result<[u8; N]> {
    bytes.get(at..at + N).and_then(|s| s.try_into().ok()).ok_or_else(|| bad(format!("truncated: {N} bytes wanted at offset {at} of {}", bytes.len())))
}

/// Phase 1: the header block's words (read once the processor is known).
struct Header {
    parameter_block: usize,
    raw: [u8; BLOCK],
}

impl Header {
    fn read(bytes: &[u8]) -> Result<Header> {
        let raw: [u8; BLOCK] = take(bytes, 0).map_err(|_| bad(format!("{} bytes: shorter than the 512-byte header", bytes.len())))?;
        if raw[1] != 0x50 {
            return Err(bad(format!("header key {:#04x}, not 0x50: not a C3D file", raw[1])));
        }
        if raw[0] < 2 {
            return Err(bad(format!("the parameters start at block {}", raw[0])));
        }
        Ok(Header { parameter_block: raw[0] as usize, raw })
    }
    fn word(&self, p: Processor, w: usize) -> i16 {
        p.i16([self.raw[2 * w], self.raw[2 * w + 1]])
    }
    fn float(&self, p: Processor, w: usize) -> f32 {
        p.f32([self.raw[2 * w], self.raw[2 * w + 1], self.raw[2 * w + 2], self.raw[2 * w + 3]])
    }
}

/// One parameter's data.
#[derive(Clone, Debug)]
struct Parameter {
    kind: i8,
    dims: Vec<usize>,
    data: Vec<u8>,
}

/// Phase 2: the parameter records, by `GROUP:NAME`.
struct Parameters {
    processor: Processor,
    by_name: HashMap<String, Parameter>,
}

impl Parameters {
    fn read(bytes: &[u8], block: usize) -> Result<Parameters> {
        let start = (block - 1) * BLOCK;
        let head: [u8; 4] = take(bytes, start)?;
        let processor = match head[3] {
            84 => Processor::Intel,
            85 => Processor::Dec,
            86 => Processor::Mips,
            p => return Err(bad(format!("processor type {p}: 84 (Intel), 85 (DEC) or 86 (MIPS)"))),
        };
        let end = (start + head[2].max(1) as usize * BLOCK).min(bytes.len());
        let mut groups: HashMap<i8, String> = HashMap::new();
        let mut pending: Vec<(i8, String, Parameter)> = vec![];
        let mut at = start + 4;
        while at + 2 <= end {
            let (len, gid) = (bytes[at] as i8, bytes[at + 1] as i8);
            let len = len.unsigned_abs() as usize;
            if len == 0 || gid == 0 {
                break;
            }
            let name = String::from_utf8_lossy(bytes.get(at + 2..at + 2 + len).ok_or_else(|| bad("truncated parameter name"))?).trim().to_uppercase();
            let next_at = at + 2 + len;
            let next = processor.i16(take(bytes, next_at)?);
            if gid < 0 {
                groups.insert(gid.saturating_neg(), name);
            } else {
                pending.push((gid, name, Self::parameter(bytes, next_at + 2)?));
            }
            // The last record's offset is 0; a negative one would loop.
            if next <= 0 {
                break;
            }
            at = next_at + next as usize;
        }
        let by_name = pending.into_iter().filter_map(|(g, n, p)| groups.get(&g).map(|gn| (format!("{gn}:{n}"), p))).collect();
        Ok(Parameters { processor, by_name })
    }

    fn parameter(bytes: &[u8], at: usize) -> Result<Parameter> {
        let [kind, ndims]: [u8; 2] = take(bytes, at)?;
        let kind = kind as i8;
        let dims: Vec<usize> = bytes.get(at + 2..at + 2 + ndims as usize).ok_or_else(|| bad("truncated parameter dimensions"))?.iter().map(|&d| d as usize).collect();
        if ![-1, 1, 2, 4].contains(&kind) {
            return Err(bad(format!("parameter type {kind}: -1, 1, 2 or 4")));
        }
        let size = dims.iter().try_fold(kind.unsigned_abs() as usize, |n, &d| n.checked_mul(d)).ok_or_else(|| bad("parameter dimensions overflow"))?;
        let from = at + 2 + ndims as usize;
        let data = bytes.get(from..from.saturating_add(size)).ok_or_else(|| bad("truncated parameter data"))?.to_vec();
        Ok(Parameter { kind, dims, data })
    }

    fn get(&self, name: &str) -> Option<&Parameter> {
        self.by_name.get(name)
    }

    /// The first value of an integer or float parameter.
    fn number(&self, name: &str) -> Option<f64> {
        let p = self.get(name)?;
        match p.kind {
            2 => Some(self.processor.i16(p.data.get(0..2)?.try_into().ok()?) as f64),
            4 => Some(self.processor.f32(p.data.get(0..4)?.try_into().ok()?) as f64),
            1 => p.data.first().map(|&b| b as f64),
            _ => None,
        }
    }

    /// A character parameter as strings of its first dimension, trimmed.
    fn strings(&self, name: &str) -> Option<Vec<String>> {
        let p = self.get(name)?;
        if p.kind != -1 {
            return None;
        }
        let width = p.dims.first().copied().unwrap_or(p.data.len()).max(1);
        Some(p.data.chunks(width).map(|c| String::from_utf8_lossy(c).trim_matches(|c: char| c.is_whitespace() || c == '\0').to_string()).collect())
    }
}

/// What the point data's reading needs, from the header and the parameters.
struct Layout {
    labels: Vec<String>,
    points: usize,
    frames: usize,
    analog_words: usize,
    scale: f64,
    rate: f64,
    metres: f64,
    data_start: usize,
}

impl Layout {
    fn new(h: &Header, p: &Parameters) -> Result<Layout> {
        let pr = p.processor;
        let points = p.number("POINT:USED").unwrap_or(h.word(pr, 1) as f64) as i64;
        let header_frames = h.word(pr, 4) as u16 as i64 - h.word(pr, 3) as u16 as i64 + 1;
        // POINT:FRAMES, an int16 in most writers (read unsigned) or a float, covers files past
        // the header's 65535 frames.
        let frames = match p.get("POINT:FRAMES").map(|x| x.kind) {
            Some(2) => p.number("POINT:FRAMES").map(|f| f as i16 as u16 as i64),
            Some(4) => p.number("POINT:FRAMES").filter(|f| f.is_finite() && *f < 1e9).map(|f| f as i64),
            _ => None,
        }
        .unwrap_or(header_frames);
        let scale = p.number("POINT:SCALE").unwrap_or(h.float(pr, 6) as f64);
        let rate = p.number("POINT:RATE").unwrap_or(h.float(pr, 10) as f64);
        let data_start = p.number("POINT:DATA_START").unwrap_or(h.word(pr, 8) as f64) as i64;
        if points <= 0 || frames <= 0 {
            return Err(bad(format!("{points} points over {frames} frames: no point data")));
        }
        if !(rate.is_finite() && rate > 0.0 && scale.is_finite() && scale != 0.0) || data_start < 2 {
            return Err(bad(format!("POINT:RATE {rate}, POINT:SCALE {scale}, DATA_START {data_start}: a positive rate, a non-zero scale, data after the header")));
        }
        let mut labels = vec![];
        for name in ["POINT:LABELS", "POINT:LABELS2", "POINT:LABELS3", "POINT:LABELS4"] {
            labels.extend(p.strings(name).unwrap_or_default());
        }
        labels.truncate(points as usize);
        if labels.len() < points as usize {
            return Err(bad(format!("{points} points but {} labels", labels.len())));
        }
        let units = p.strings("POINT:UNITS").and_then(|u| u.into_iter().next()).unwrap_or_default();
        let analog_words = h.word(pr, 2).max(0) as usize;
        Ok(Layout { labels, points: points as usize, frames: frames as usize, analog_words, scale, rate, metres: unit_scale(&units)?, data_start: data_start as usize })
    }
}

/// Metres per `POINT:UNITS` unit; an empty unit is the format's default, millimetres.
fn unit_scale(units: &str) -> Result<f64> {
    match units {
        "" | "mm" => Ok(1e-3),
        "cm" => Ok(1e-2),
        "m" => Ok(1.0),
        u => Err(bad(format!("POINT:UNITS {u:?}: mm, cm or m"))),
    }
}

/// Phase 3: every frame's points, in metres.
fn read_points(bytes: &[u8], l: &Layout, pr: Processor) -> Result<Vec<Vec<Option<Vector3<f64>>>>> {
    let float = l.scale < 0.0;
    let word = if float { 4 } else { 2 };
    let frame_bytes = (4 * l.points + l.analog_words) * word;
    let start = (l.data_start - 1) * BLOCK;
    let need = l.frames.checked_mul(frame_bytes).and_then(|n| n.checked_add(start)).unwrap_or(usize::MAX);
    if bytes.len() < need {
        return Err(bad(format!("truncated: {} frames of {} points need {need} bytes, the file has {}", l.frames, l.points, bytes.len())));
    }
    let value = |at: usize| -> f64 {
        if float {
            pr.f32([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]) as f64
        } else {
            pr.i16([bytes[at], bytes[at + 1]]) as f64
        }
    };
    // Integer coordinates are in units of |SCALE|; float ones are already in the file's units.
    let unit = if float { l.metres } else { l.metres * l.scale.abs() };
    let frames = (0..l.frames)
        .map(|f| {
            let base = start + f * frame_bytes;
            (0..l.points)
                .map(|m| {
                    let at = base + 4 * m * word;
                    let v = Vector3::new(value(at), value(at + word), value(at + 2 * word)) * unit;
                    (value(at + 3 * word) >= 0.0 && v.iter().all(|x| x.is_finite())).then_some(v)
                })
                .collect()
        })
        .collect();
    Ok(frames)
}
