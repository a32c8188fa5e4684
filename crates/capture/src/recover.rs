//! Re-indexing a log cut by a crash.
//!
//! A run killed mid-way leaves an MCAP file whose complete chunks hold everything up to the
//! last flush (at most one second before the kill), but no summary section: readers that seek
//! to the summary first (mcap's ordinary readers, most tools) refuse it, while stream readers
//! and [`LogReader`](crate::LogReader) read it. [`recover`] copies every record that reads
//! (header, schemas, channels, messages, metadata, attachments) into a new, complete file with
//! its chunk and message indexes, statistics and footer, so every reader opens it.

use std::collections::BTreeSet;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use mcap::records::{MessageHeader, Record};

use crate::error::{CaptureError, Result};
use crate::reader::scan_records;

/// What [`recover`] copied.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Recovered {
    /// Messages copied.
    pub messages: u64,
    /// Channels copied.
    pub channels: usize,
    /// Log time of the last message copied (ns), `None` if there was none.
    pub last_log_time_ns: Option<u64>,
    /// Why the input was incomplete (`None`: it was a complete file, copied as it is).
    pub stop_reason: Option<String>,
}

/// Reads `input` as far as its records are whole and writes them, indexed, to `output`
/// (created or replaced; it must not be `input`).
pub fn recover(input: impl AsRef<Path>, output: impl AsRef<Path>) -> Result<Recovered> {
    let (input, output) = (input.as_ref(), output.as_ref());
    if same_file(input, output) {
        return Err(CaptureError::InvalidOptions(format!(
            "recover: the output {} is the input",
            output.display()
        )));
    }
    let buf = std::fs::read(input).map_err(|e| CaptureError::io(input, e))?;
    if !buf.starts_with(b"\x89MCAP0\r\n") {
        return Err(CaptureError::Decode(format!("{}: not an MCAP file", input.display())));
    }
    let file = File::create(output).map_err(|e| CaptureError::io(output, e))?;
    let mut copy = Copy::new(BufWriter::new(file), output)?;
    let end = scan_records(&buf, |rec| copy.record(rec));
    copy.finish(end.stop_reason)
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// The copy in progress: the new writer, and the first error it met (records after it are
/// skipped).
struct Copy<'p> {
    writer: mcap::Writer<BufWriter<File>>,
    path: &'p Path,
    failed: Option<mcap::McapError>,
    stats: Recovered,
    /// Schema ids that were written (a channel of a schema that was not is written without).
    schemas: BTreeSet<u16>,
}

impl<'p> Copy<'p> {
    fn new(out: BufWriter<File>, path: &'p Path) -> Result<Self> {
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .library(crate::LIBRARY)
            .create(out)
            .map_err(|e| CaptureError::mcap(path, e))?;
        Ok(Copy { writer, path, failed: None, stats: Recovered::default(), schemas: BTreeSet::new() })
    }

    fn record(&mut self, rec: Record<'_>) {
        if self.failed.is_some() {
            return;
        }
        if let Err(e) = self.copy(rec) {
            self.failed = Some(e);
        }
    }

    fn copy(&mut self, rec: Record<'_>) -> mcap::McapResult<()> {
        let w = &mut self.writer;
        match rec {
            Record::Schema { header, data } => {
                w.add_schema_with_id(header.id, &header.name, &header.encoding, &data)?;
                self.schemas.insert(header.id);
            }
            Record::Channel(c) => {
                let schema = if self.schemas.contains(&c.schema_id) { c.schema_id } else { 0 };
                w.add_channel_with_id(c.id, schema, &c.topic, &c.message_encoding, &c.metadata)?;
                self.stats.channels += 1;
            }
            Record::Message { header, data } => {
                let h = MessageHeader { channel_id: header.channel_id, sequence: header.sequence, log_time: header.log_time, publish_time: header.publish_time };
                w.write_to_known_channel(&h, &data)?;
                self.stats.messages += 1;
                self.stats.last_log_time_ns = Some(self.stats.last_log_time_ns.map_or(h.log_time, |t| t.max(h.log_time)));
            }
            Record::Metadata(m) => w.write_metadata(&m)?,
            Record::Attachment { header, data, .. } => w.attach(&mcap::Attachment {
                log_time: header.log_time,
                create_time: header.create_time,
                name: header.name,
                media_type: header.media_type,
                data,
            })?,
            // The header is written by the new writer; chunks arrive as their records; indexes
            // and statistics are rebuilt.
            _ => {}
        }
        Ok(())
    }

    fn finish(mut self, stop_reason: Option<String>) -> Result<Recovered> {
        if let Some(e) = self.failed.take() {
            return Err(CaptureError::mcap(self.path, e));
        }
        self.writer.finish().map_err(|e| CaptureError::mcap(self.path, e))?;
        self.stats.stop_reason = stop_reason;
        Ok(self.stats)
    }
}
