//! The synchronous MCAP layer: channels, messages at sim time, chunk close + flush at every
//! flush boundary.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::digits::SignificantDigits;
use crate::error::{CaptureError, Result};

/// Chunk compression of the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// zstd (default): the best ratio, about 10× on tick logs.
    #[default]
    Zstd,
    /// lz4: faster, larger files.
    Lz4,
    /// No compression.
    None,
}

/// Options of a [`LogWriter`].
#[derive(Debug, Clone, PartialEq)]
pub struct LogOptions {
    /// Replace an existing file (false: [`CaptureError::Exists`]).
    pub overwrite: bool,
    /// Chunk compression.
    pub compression: Compression,
    /// Close the chunk and flush whenever the log time crosses a multiple of this (s), in (0, 1].
    pub flush_interval: f64,
    /// Target uncompressed chunk size (bytes); a chunk is also closed when it grows past it.
    pub chunk_size: u64,
    /// Significant digits of the numbers of JSON messages (1–17; `None`: in full). The values
    /// of `t` keys are always in full.
    pub json_digits: Option<u8>,
}

impl Default for LogOptions {
    fn default() -> Self {
        LogOptions {
            overwrite: false,
            compression: Compression::Zstd,
            flush_interval: 1.0,
            chunk_size: 1 << 20,
            json_digits: None,
        }
    }
}

impl LogOptions {
    fn validate(&self) -> Result<()> {
        if !(self.flush_interval > 0.0 && self.flush_interval <= 1.0) {
            return Err(CaptureError::InvalidOptions(format!(
                "flush_interval must be in (0, 1] s, got {}",
                self.flush_interval
            )));
        }
        if self.chunk_size == 0 {
            return Err(CaptureError::InvalidOptions(
                "chunk_size must be > 0".into(),
            ));
        }
        validate_digits(self.json_digits)
    }
}

/// `digits` is `None` or in 1–17.
pub(crate) fn validate_digits(digits: Option<u8>) -> Result<()> {
    match digits {
        Some(d) if !(1..=17).contains(&d) => Err(CaptureError::InvalidOptions(format!(
            "significant digits must be in 1–17 (or none: in full), got {d}"
        ))),
        _ => Ok(()),
    }
}

/// A channel of a [`LogWriter`] (the MCAP channel id).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelId(pub u16);

/// What a finished [`LogWriter`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LogStats {
    /// Messages written.
    pub messages: u64,
    /// Bytes written (the file size).
    pub bytes: u64,
}

/// Converts sim time (s) to log time (ns): `round(t · 1e9)`.
pub(crate) fn time_ns(t: f64) -> Result<u64> {
    if !t.is_finite() || t < 0.0 {
        return Err(CaptureError::InvalidInput(format!(
            "time stamp must be finite and ≥ 0, got {t}"
        )));
    }
    Ok((t * 1e9).round() as u64)
}

/// The byte sink under the MCAP writer: counts bytes and answers position queries, never seeks
/// (the MCAP writer runs with seeking disabled, so every chunk is written whole, in order).
struct Sink<W> {
    inner: W,
    pos: u64,
}

impl<W: Write> Write for Sink<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.pos += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

impl<W> Seek for Sink<W> {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match pos {
            SeekFrom::Current(0) => Ok(self.pos),
            SeekFrom::Start(p) if p == self.pos => Ok(p),
            SeekFrom::End(0) => Ok(self.pos),
            _ => Err(io::Error::new(
                io::ErrorKind::Unsupported,
                "osid-capture log sink does not seek",
            )),
        }
    }
    fn stream_position(&mut self) -> io::Result<u64> {
        Ok(self.pos)
    }
}

/// Writes an MCAP file message by message, at simulation time.
///
/// - Log time = publish time = `round(t · 1e9)` ns.
/// - Chunked (compressed per [`LogOptions::compression`]); the chunk is closed and the byte
///   stream flushed (to the OS for a file) before the first message whose time reaches the next
///   multiple of [`LogOptions::flush_interval`], so a killed writer leaves a file whose complete
///   chunks cover everything up to the last such boundary. [`LogWriter::flushed_until`] tells how
///   far that is.
/// - Chunks are written whole (the MCAP writer does not seek back), so a file cut anywhere holds
///   a readable prefix of complete chunks.
///
/// Errors are sticky: after one, every call returns it again.
pub struct LogWriter<W: Write = BufWriter<File>> {
    mcap: Option<mcap::Writer<Sink<W>>>,
    path: PathBuf,
    buf: Vec<u8>,
    sequences: Vec<u32>,
    flush_interval_ns: u64,
    json_digits: Option<u8>,
    next_flush_ns: Option<u64>,
    max_written_ns: Option<u64>,
    flushed_ns: Option<u64>,
    messages: u64,
    failed: Option<CaptureError>,
}

impl LogWriter<BufWriter<File>> {
    /// Creates the file at `path` (an existing file is [`CaptureError::Exists`] unless
    /// `options.overwrite`) and writes the MCAP header.
    pub fn create(path: impl AsRef<Path>, options: &LogOptions) -> Result<Self> {
        let path = path.as_ref();
        options.validate()?;
        let mut open = OpenOptions::new();
        open.write(true);
        if options.overwrite {
            open.create(true).truncate(true);
        } else {
            open.create_new(true);
        }
        let file = match open.open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                return Err(CaptureError::Exists(path.to_path_buf()));
            }
            Err(e) => return Err(CaptureError::io(path, e)),
        };
        Self::with_path(BufWriter::with_capacity(1 << 18, file), path, options)
    }
}

impl<W: Write> LogWriter<W> {
    /// Writes the log to any byte stream (a `Vec<u8>`, a socket, a test writer). Errors name
    /// the path `<writer>`.
    pub fn from_writer(writer: W, options: &LogOptions) -> Result<Self> {
        options.validate()?;
        Self::with_path(writer, Path::new("<writer>"), options)
    }

    fn with_path(writer: W, path: &Path, options: &LogOptions) -> Result<Self> {
        let compression = match options.compression {
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::None => None,
        };
        let mcap = mcap::WriteOptions::new()
            .compression(compression)
            .compression_threads(0)
            .profile("")
            .library(crate::LIBRARY)
            .chunk_size(Some(options.chunk_size))
            .disable_seeking(true)
            .create(Sink {
                inner: writer,
                pos: 0,
            })
            .map_err(|e| CaptureError::mcap(path, e))?;
        Ok(LogWriter {
            mcap: Some(mcap),
            path: path.to_path_buf(),
            buf: Vec::with_capacity(1 << 12),
            sequences: Vec::new(),
            flush_interval_ns: ((options.flush_interval * 1e9).round() as u64).max(1),
            json_digits: options.json_digits,
            next_flush_ns: None,
            max_written_ns: None,
            flushed_ns: None,
            messages: 0,
            failed: None,
        })
    }

    /// The significant digits JSON numbers are written with (`None`: in full).
    pub fn json_digits(&self) -> Option<u8> {
        self.json_digits
    }

    /// The path given at creation (`<writer>` for [`LogWriter::from_writer`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn fail(&mut self, e: CaptureError) -> CaptureError {
        if self.failed.is_none() {
            self.failed = Some(e.clone());
        }
        e
    }

    fn check(&self) -> Result<()> {
        match &self.failed {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<Sink<W>>> {
        self.check()?;
        match self.mcap.as_mut() {
            Some(w) => Ok(w),
            None => Err(CaptureError::Mcap("log already finished".into())),
        }
    }

    /// Adds a channel with a schema (`schema_name` empty = no schema) and returns its id.
    pub fn add_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema_data: &[u8],
        message_encoding: &str,
    ) -> Result<ChannelId> {
        let w = self.writer()?;
        let r = (|| {
            let schema_id = if schema_name.is_empty() {
                0
            } else {
                w.add_schema(schema_name, schema_encoding, schema_data)?
            };
            w.add_channel(schema_id, topic, message_encoding, &BTreeMap::new())
        })();
        match r {
            Ok(id) => Ok(ChannelId(id)),
            Err(e) => {
                let e = CaptureError::mcap(&self.path, e);
                Err(self.fail(e))
            }
        }
    }

    /// Adds a channel for a `foxglove::Encode` type (e.g. `foxglove::messages::FrameTransforms`):
    /// its schema (the protobuf `FileDescriptorSet` of the official crate) and message encoding.
    pub fn add_encoded_channel<T: foxglove::Encode>(&mut self, topic: &str) -> Result<ChannelId> {
        let encoding = T::get_message_encoding();
        match T::get_schema() {
            Some(s) => self.add_channel(topic, &s.name, &s.encoding, &s.data, &encoding),
            None => self.add_channel(topic, "", "", &[], &encoding),
        }
    }

    /// Adds a JSON channel with a JSON schema (`json_schema` is stored verbatim, schema
    /// encoding `jsonschema`).
    pub fn add_json_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        json_schema: &str,
    ) -> Result<ChannelId> {
        self.add_channel(
            topic,
            schema_name,
            "jsonschema",
            json_schema.as_bytes(),
            "json",
        )
    }

    /// Writes one message (already encoded) at sim time `t` (s). Closes the chunk and flushes
    /// first if `t` reached the next flush boundary.
    pub fn write_raw(&mut self, channel: ChannelId, t: f64, data: &[u8]) -> Result<()> {
        let ns = time_ns(t)?;
        self.write_at_ns(channel, ns, data)
    }

    fn write_at_ns(&mut self, channel: ChannelId, ns: u64, data: &[u8]) -> Result<()> {
        self.check()?;
        match self.next_flush_ns {
            None => self.next_flush_ns = Some(self.boundary_after(ns)),
            Some(b) if ns >= b => {
                self.flush()?;
                self.next_flush_ns = Some(self.boundary_after(ns));
            }
            Some(_) => {}
        }
        let idx = channel.0 as usize;
        if self.sequences.len() <= idx {
            self.sequences.resize(idx + 1, 0);
        }
        let sequence = self.sequences[idx];
        self.sequences[idx] = sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel.0,
            sequence,
            log_time: ns,
            publish_time: ns,
        };
        let w = self.writer()?;
        if let Err(e) = w.write_to_known_channel(&header, data) {
            let e = CaptureError::mcap(&self.path, e);
            return Err(self.fail(e));
        }
        self.messages += 1;
        self.max_written_ns = Some(self.max_written_ns.map_or(ns, |m| m.max(ns)));
        Ok(())
    }

    fn boundary_after(&self, ns: u64) -> u64 {
        (ns / self.flush_interval_ns)
            .saturating_add(1)
            .saturating_mul(self.flush_interval_ns)
    }

    /// Encodes `msg` (protobuf for the Foxglove types) and writes it at sim time `t`.
    pub fn write_encoded<T: foxglove::Encode>(
        &mut self,
        channel: ChannelId,
        t: f64,
        msg: &T,
    ) -> Result<()> {
        let ns = time_ns(t)?;
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        if let Some(n) = msg.encoded_len() {
            buf.reserve(n);
        }
        let r = match msg.encode(&mut buf) {
            Ok(()) => self.write_at_ns(channel, ns, &buf),
            Err(e) => Err(CaptureError::Encode(e.to_string())),
        };
        self.buf = buf;
        r
    }

    /// Serializes `msg` as JSON and writes it at sim time `t`. Non-finite floats become `null`.
    pub fn write_json<T: Serialize + ?Sized>(
        &mut self,
        channel: ChannelId,
        t: f64,
        msg: &T,
    ) -> Result<()> {
        let ns = time_ns(t)?;
        let mut buf = std::mem::take(&mut self.buf);
        buf.clear();
        let written = match self.json_digits {
            Some(d) => msg.serialize(&mut serde_json::Serializer::with_formatter(&mut buf, SignificantDigits::new(d))),
            None => serde_json::to_writer(&mut buf, msg),
        };
        let r = match written {
            Ok(()) => self.write_at_ns(channel, ns, &buf),
            Err(e) => Err(CaptureError::Json(e.to_string())),
        };
        self.buf = buf;
        r
    }

    /// Closes the current chunk and flushes the byte stream (to the OS for a file).
    pub fn flush(&mut self) -> Result<()> {
        let w = self.writer()?;
        if let Err(e) = w.flush() {
            let e = CaptureError::mcap(&self.path, e);
            return Err(self.fail(e));
        }
        self.flushed_ns = self.max_written_ns;
        Ok(())
    }

    /// Sim time (s) of the latest message written before the last flush: every message written
    /// before it with a log time ≤ this is in the file (for time-ordered writes: every message up
    /// to this time). `None` before the first flush.
    pub fn flushed_until(&self) -> Option<f64> {
        self.flushed_ns.map(|ns| ns as f64 * 1e-9)
    }

    /// Sim time (s) of the latest message written (handed to the MCAP writer; not necessarily
    /// flushed).
    pub fn written_until(&self) -> Option<f64> {
        self.max_written_ns.map(|ns| ns as f64 * 1e-9)
    }

    /// Messages written so far.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Closes the last chunk, writes the summary and footer, flushes, and returns the stream.
    pub fn finish_into_inner(mut self) -> Result<(LogStats, W)> {
        self.check()?;
        let Some(mut w) = self.mcap.take() else {
            return Err(CaptureError::Mcap("log already finished".into()));
        };
        if let Err(e) = w.finish() {
            let e = CaptureError::mcap(&self.path, e);
            return Err(self.fail(e));
        }
        let mut sink = w.into_inner();
        if let Err(e) = sink.flush() {
            return Err(self.fail(CaptureError::io(&self.path, e)));
        }
        Ok((
            LogStats {
                messages: self.messages,
                bytes: sink.pos,
            },
            sink.inner,
        ))
    }

    /// Closes the last chunk, writes the summary and footer and flushes.
    pub fn finish(self) -> Result<LogStats> {
        self.finish_into_inner().map(|(stats, _)| stats)
    }
}
