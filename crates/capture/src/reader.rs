//! Reading a run log back (whole file in memory), tolerant of truncated files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use foxglove::messages::{FrameTransform, FrameTransforms};
use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use crate::error::{CaptureError, Result};
use crate::run_writer::topics;

/// A topic of the log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    /// Topic name.
    pub topic: String,
    /// Schema name (`foxglove.FrameTransforms`, `osid.State`…; empty without a schema).
    pub schema_name: String,
    /// Schema encoding (`protobuf`, `jsonschema`).
    pub schema_encoding: String,
    /// Message encoding (`protobuf`, `json`).
    pub message_encoding: String,
    /// Messages read on the topic.
    pub count: u64,
}

/// One message as stored in the log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawMessage<'a> {
    /// Sim time (s) = log time / 1e9.
    pub t: f64,
    /// Log time (ns).
    pub log_time_ns: u64,
    /// Encoded message.
    pub data: &'a [u8],
}

#[derive(Debug, Clone)]
struct SchemaInfo {
    name: String,
    encoding: String,
}

#[derive(Debug, Clone)]
struct ChannelInfo {
    topic: String,
    schema_id: u16,
    message_encoding: String,
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    channel: u16,
    log_time: u64,
    start: usize,
    end: usize,
}

/// A whole run log read into memory.
///
/// The file is scanned linearly, record by record (chunks decompressed, their CRC checked
/// before any of their messages is kept). A file without its summary and footer (a killed
/// writer), or with a cut or corrupt record, is read up to the first bad record:
/// [`LogReader::truncated`] is then true and everything before is kept. Messages are sorted by
/// log time (stable: the file order within a time stamp).
#[derive(Debug, Clone)]
pub struct LogReader {
    path: PathBuf,
    arena: Vec<u8>,
    entries: Vec<Entry>,
    channels: BTreeMap<u16, ChannelInfo>,
    schemas: BTreeMap<u16, SchemaInfo>,
    truncated: bool,
    stop_reason: Option<String>,
    library: String,
    profile: String,
}

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

impl LogReader {
    /// Reads the file at `path`.
    pub fn open(path: impl AsRef<Path>) -> Result<LogReader> {
        let path = path.as_ref();
        let buf = std::fs::read(path).map_err(|e| CaptureError::io(path, e))?;
        Self::from_bytes_at(&buf, path)
    }

    /// Reads a log held in memory.
    pub fn from_bytes(buf: &[u8]) -> Result<LogReader> {
        Self::from_bytes_at(buf, Path::new("<bytes>"))
    }

    fn from_bytes_at(buf: &[u8], path: &Path) -> Result<LogReader> {
        let mut r = LogReader {
            path: path.to_path_buf(),
            arena: Vec::new(),
            entries: Vec::new(),
            channels: BTreeMap::new(),
            schemas: BTreeMap::new(),
            truncated: false,
            stop_reason: None,
            library: String::new(),
            profile: String::new(),
        };
        if buf.len() < MAGIC.len() {
            if MAGIC.starts_with(buf) {
                // Killed before (or while) writing the magic: an empty, truncated log.
                r.truncated = true;
                r.stop_reason = Some("file shorter than the MCAP magic".into());
                return Ok(r);
            }
            return Err(CaptureError::Decode(format!(
                "{}: not an MCAP file",
                path.display()
            )));
        }
        if &buf[..MAGIC.len()] != MAGIC {
            return Err(CaptureError::Decode(format!(
                "{}: not an MCAP file",
                path.display()
            )));
        }
        r.scan(buf);
        r.entries.sort_by_key(|e| e.log_time);
        Ok(r)
    }

    fn scan(&mut self, buf: &[u8]) {
        let end = scan_records(buf, |rec| match rec {
            Record::Header(h) => {
                self.library = h.library;
                self.profile = h.profile;
            }
            Record::Schema { header, data: _ } => {
                self.schemas.insert(header.id, SchemaInfo { name: header.name, encoding: header.encoding });
            }
            Record::Channel(c) => {
                self.channels.insert(
                    c.id,
                    ChannelInfo { topic: c.topic, schema_id: c.schema_id, message_encoding: c.message_encoding },
                );
            }
            Record::Message { header, data } => {
                let start = self.arena.len();
                self.arena.extend_from_slice(&data);
                self.entries.push(Entry { channel: header.channel_id, log_time: header.log_time, start, end: self.arena.len() });
            }
            _ => {}
        });
        self.truncated = end.stop_reason.is_some();
        self.stop_reason = end.stop_reason;
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// True when the file does not end with a complete summary and footer (the writer was
    /// killed), or a record was cut or corrupt; everything before the first bad record is kept.
    pub fn truncated(&self) -> bool {
        self.truncated
    }

    /// Why reading stopped early, when [`LogReader::truncated`].
    pub fn stop_reason(&self) -> Option<&str> {
        self.stop_reason.as_deref()
    }

    /// The library that wrote the file (MCAP header).
    pub fn library(&self) -> &str {
        &self.library
    }

    /// The MCAP profile (empty for osid logs).
    pub fn profile(&self) -> &str {
        &self.profile
    }

    /// The topics (channels) read, in channel order, with their message counts.
    pub fn topics(&self) -> Vec<TopicInfo> {
        let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
        for e in &self.entries {
            *counts.entry(e.channel).or_default() += 1;
        }
        self.channels
            .iter()
            .map(|(id, c)| {
                let (schema_name, schema_encoding) = match self.schemas.get(&c.schema_id) {
                    Some(s) => (s.name.clone(), s.encoding.clone()),
                    None => (String::new(), String::new()),
                };
                TopicInfo {
                    topic: c.topic.clone(),
                    schema_name,
                    schema_encoding,
                    message_encoding: c.message_encoding.clone(),
                    count: counts.get(id).copied().unwrap_or(0),
                }
            })
            .collect()
    }

    fn topic_channels(&self, topic: &str) -> Vec<u16> {
        self.channels
            .iter()
            .filter(|(_, c)| c.topic == topic)
            .map(|(id, _)| *id)
            .collect()
    }

    fn has_topic(&self, topic: &str) -> bool {
        self.channels.values().any(|c| c.topic == topic)
    }

    /// The messages of `topic` in log-time order (none for an unknown topic).
    pub fn messages<'a>(&'a self, topic: &str) -> impl Iterator<Item = RawMessage<'a>> + 'a {
        let ids = self.topic_channels(topic);
        self.entries
            .iter()
            .filter(move |e| ids.contains(&e.channel))
            .map(move |e| RawMessage {
                t: e.log_time as f64 * 1e-9,
                log_time_ns: e.log_time,
                data: &self.arena[e.start..e.end],
            })
    }

    /// Parses every message of a JSON topic: `(t, value)` in log-time order.
    pub fn json(&self, topic: &str) -> Result<Vec<(f64, serde_json::Value)>> {
        if !self.has_topic(topic) {
            return Err(CaptureError::NotFound(topic.to_string()));
        }
        if let Some(c) = self
            .channels
            .values()
            .find(|c| c.topic == topic && c.message_encoding != "json")
        {
            return Err(CaptureError::Decode(format!(
                "{topic} is {}, not json",
                c.message_encoding
            )));
        }
        self.messages(topic)
            .map(|m| {
                serde_json::from_slice(m.data)
                    .map(|v| (m.t, v))
                    .map_err(|e| CaptureError::Json(format!("{topic} at t = {}: {e}", m.t)))
            })
            .collect()
    }

    /// A scalar time series of a JSON topic: `path` is a Foxglove-style message path such as
    /// `timings.total_us`, `position[3]`, `tasks.hand.error_norm` or `tasks."a.b".error_norm`
    /// (negative indices count from the end). Ticks where the path is absent, null or not a
    /// number are skipped (booleans are 0 / 1). [`CaptureError::NotFound`] if the topic is not
    /// in the log, or if it has messages and the path is in none of them.
    pub fn series(&self, topic: &str, path: &str) -> Result<(Vec<f64>, Vec<f64>)> {
        let keys = parse_path(path)?;
        let msgs = self.json(topic)?;
        let mut ts = Vec::with_capacity(msgs.len());
        let mut vs = Vec::with_capacity(msgs.len());
        let mut seen = false;
        for (t, v) in &msgs {
            if let Some(x) = lookup(v, &keys) {
                seen = true;
                let val = match x {
                    serde_json::Value::Number(n) => n.as_f64(),
                    serde_json::Value::Bool(b) => Some(if *b { 1.0 } else { 0.0 }),
                    _ => None,
                };
                if let Some(val) = val {
                    ts.push(*t);
                    vs.push(val);
                }
            }
        }
        if !seen && !msgs.is_empty() {
            return Err(CaptureError::NotFound(format!("{topic}.{path}")));
        }
        Ok((ts, vs))
    }

    /// Decodes `/tf`: the link transforms of every tick.
    pub fn frame_transforms(&self) -> Result<Vec<(f64, Vec<FrameTransform>)>> {
        if !self.has_topic(topics::TF) {
            return Err(CaptureError::NotFound(topics::TF.to_string()));
        }
        self.messages(topics::TF)
            .map(|m| {
                <FrameTransforms as foxglove::Decode>::decode(m.data)
                    .map(|f| (m.t, f.transforms))
                    .map_err(|e| CaptureError::Decode(format!("/tf at t = {}: {e}", m.t)))
            })
            .collect()
    }

    /// Decodes every message of a protobuf topic as `T` (e.g. `foxglove::messages::SceneUpdate`).
    pub fn decode<T: foxglove::Decode>(&self, topic: &str) -> Result<Vec<(f64, T)>> {
        if !self.has_topic(topic) {
            return Err(CaptureError::NotFound(topic.to_string()));
        }
        self.messages(topic)
            .map(|m| {
                T::decode(m.data)
                    .map(|v| (m.t, v))
                    .map_err(|e| CaptureError::Decode(format!("{topic} at t = {}: {e}", m.t)))
            })
            .collect()
    }

    /// The `/model` message.
    pub fn model(&self) -> Result<serde_json::Value> {
        self.json(topics::MODEL)?
            .into_iter()
            .next()
            .map(|(_, v)| v)
            .ok_or_else(|| CaptureError::NotFound(format!("{} message", topics::MODEL)))
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Key {
    Field(String),
    Index(i64),
}

fn parse_path(path: &str) -> Result<Vec<Key>> {
    let bad = |at: usize| CaptureError::InvalidInput(format!("bad message path {path:?} at {at}"));
    let chars: Vec<char> = path.trim().chars().collect();
    let mut keys = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        match chars[i] {
            '.' | ' ' => i += 1,
            '[' => {
                let start = i + 1;
                let mut j = start;
                while j < chars.len() && chars[j] != ']' {
                    j += 1;
                }
                if j >= chars.len() {
                    return Err(bad(i));
                }
                let s: String = chars[start..j].iter().collect();
                let idx: i64 = s.trim().parse().map_err(|_| bad(start))?;
                keys.push(Key::Index(idx));
                i = j + 1;
            }
            '"' => {
                let mut s = String::new();
                let mut j = i + 1;
                loop {
                    match chars.get(j) {
                        None => return Err(bad(i)),
                        Some('\\') => {
                            if let Some(&c) = chars.get(j + 1) {
                                s.push(c);
                            }
                            j += 2;
                        }
                        Some('"') => break,
                        Some(&c) => {
                            s.push(c);
                            j += 1;
                        }
                    }
                }
                keys.push(Key::Field(s));
                i = j + 1;
            }
            _ => {
                let start = i;
                while i < chars.len() && !matches!(chars[i], '.' | '[' | '"') {
                    i += 1;
                }
                let s: String = chars[start..i].iter().collect();
                keys.push(Key::Field(s.trim().to_string()));
            }
        }
    }
    if keys.is_empty() {
        return Err(bad(0));
    }
    Ok(keys)
}

fn lookup<'a>(v: &'a serde_json::Value, keys: &[Key]) -> Option<&'a serde_json::Value> {
    let mut cur = v;
    for k in keys {
        cur = match (k, cur) {
            (Key::Field(f), serde_json::Value::Object(m)) => m.get(f)?,
            (Key::Index(i), serde_json::Value::Array(a)) => {
                let n = a.len() as i64;
                let i = if *i < 0 { n + i } else { *i };
                if i < 0 || i >= n {
                    return None;
                }
                &a[i as usize]
            }
            _ => return None,
        };
    }
    if cur.is_null() { None } else { Some(cur) }
}

/// How a linear scan of an MCAP file ended.
pub(crate) struct ScanEnd {
    /// Why the file is not a complete MCAP file (`None`: data end, footer and end magic read).
    pub stop_reason: Option<String>,
}

/// Walks the data section of an MCAP file record by record (chunks decompressed, their CRC
/// checked before any of their records is passed on), calling `on_record` for each, up to the
/// data end record or the first bad record. The summary section is skipped (it repeats the
/// schemas and channels); only its footer is looked for.
pub(crate) fn scan_records(buf: &[u8], mut on_record: impl FnMut(Record<'_>)) -> ScanEnd {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            // Caps allocations driven by (possibly corrupt) record and chunk lengths; the
            // decompressed size of a chunk may exceed the file size.
            .with_record_length_limit(buf.len().saturating_mul(64).clamp(64 << 20, 4 << 30)),
    );
    let mut rest = buf;
    let (mut seen_data_end, mut seen_footer) = (false, false);
    let mut error: Option<String> = None;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            Ok(LinearReadEvent::Record { data, opcode }) => {
                if seen_data_end {
                    seen_footer |= opcode == mcap::records::op::FOOTER;
                    continue;
                }
                match mcap::parse_record(opcode, data) {
                    Ok(Record::DataEnd(_)) => seen_data_end = true,
                    Ok(Record::Footer(_)) => seen_footer = true,
                    Ok(rec) => on_record(rec),
                    Err(e) => {
                        error = Some(format!("bad record (opcode {opcode:#04x}): {e}"));
                        break;
                    }
                }
            }
            Err(e) => {
                error = Some(e.to_string());
                break;
            }
        }
    }
    let ends_with_magic = buf.len() >= 2 * MAGIC.len() && buf.ends_with(MAGIC);
    let stop_reason = match error {
        Some(e) => Some(e),
        None if !seen_data_end => Some("no data end record (writer stopped before finishing)".into()),
        None if !seen_footer || !ends_with_magic => Some("no footer / end magic".into()),
        None => None,
    };
    ScanEnd { stop_reason }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn paths() {
        assert_eq!(
            parse_path("tasks.hand.error_norm").unwrap(),
            vec![
                Key::Field("tasks".into()),
                Key::Field("hand".into()),
                Key::Field("error_norm".into())
            ]
        );
        assert_eq!(
            parse_path("position[3]").unwrap(),
            vec![Key::Field("position".into()), Key::Index(3)]
        );
        assert_eq!(
            parse_path(r#"tasks."a.b"[-1]"#).unwrap(),
            vec![
                Key::Field("tasks".into()),
                Key::Field("a.b".into()),
                Key::Index(-1)
            ]
        );
        assert!(parse_path("a[").is_err());
        assert!(parse_path("a[x]").is_err());
        assert!(parse_path("").is_err());
        let v = json!({"a": {"b.c": [1, 2, 3]}, "z": null});
        assert_eq!(
            lookup(&v, &parse_path(r#"a."b.c"[-1]"#).unwrap()),
            Some(&json!(3))
        );
        assert_eq!(lookup(&v, &parse_path("a.x").unwrap()), None);
        assert_eq!(lookup(&v, &parse_path("z").unwrap()), None);
        assert_eq!(lookup(&v, &parse_path("a.b.c[9]").unwrap()), None);
    }

    #[test]
    fn not_mcap() {
        assert!(LogReader::from_bytes(b"hello world, not mcap").is_err());
        let r = LogReader::from_bytes(&MAGIC[..3]).unwrap();
        assert!(r.truncated());
        assert!(r.topics().is_empty());
    }
}
