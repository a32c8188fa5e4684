#![doc = include_str!("../README.md")]
//!
//! ## Modules at a glance
//!
//! - [`Recorder`]: the control-path API (a pool of recycled [`TickFrame`]s, a bounded queue, a
//!   writer thread).
//! - [`RunWriter`]: the synchronous encoder of a run (what the writer thread runs): turns
//!   [`TickFrame`]s and [`Event`]s into the topics of `LOG_FORMAT.md`.
//! - [`LogWriter`]: the MCAP layer underneath: channels, protobuf / JSON messages at sim time,
//!   chunk close + flush at every flush boundary.
//! - [`LogReader`]: reads a whole file back, tolerant of truncated files.
#![warn(missing_docs)]

mod digits;
mod error;
mod log_writer;
mod reader;
mod recorder;
mod recover;
mod run_writer;
mod scene;
#[cfg(feature = "figures")]
pub mod figures;
pub mod schemas;
mod types;

pub use digits::round_significant;
pub use error::CaptureError;
pub use log_writer::{ChannelId, Compression, LogOptions, LogStats, LogWriter};
pub use reader::{LogReader, RawMessage, TopicInfo};
pub use recorder::Recorder;
pub use recover::{Recovered, recover};
pub use run_writer::{RecordStats, RunWriter, topics};
pub use types::{
    WalkingFrame,
    ContactRecord, Event, EventKind, Geometry, JointLimits, LevelRecord, Pose, RecorderOptions,
    RunLayout, Shape, SimContactRecord, TaskRecord, TickFrame, Timings,
};

/// The `foxglove` crate, re-exported so users can name the message types returned by
/// [`LogReader::frame_transforms`] (and write their own protobuf channels with [`LogWriter`])
/// without adding a dependency of their own.
pub use foxglove;

/// Library identifier written in the MCAP header.
pub const LIBRARY: &str = concat!("osid-capture ", env!("CARGO_PKG_VERSION"));
