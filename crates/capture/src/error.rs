//! The crate's error type.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Everything that can go wrong while writing or reading a run log.
///
/// The error is `Clone` (I/O errors are shared behind an [`Arc`]) so that the writer thread's
/// failure can be reported by every later call of the [`Recorder`](crate::Recorder).
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum CaptureError {
    /// The output file exists and `overwrite` is false.
    #[error("{} exists (set overwrite = true to replace it)", .0.display())]
    Exists(PathBuf),
    /// An I/O error on `path` (other than a full disk).
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The file being written or read.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: Arc<io::Error>,
    },
    /// The device holding `path` is full (ENOSPC, or a quota was exceeded).
    #[error("no space left on the device while writing {}", path.display())]
    DiskFull {
        /// The file being written.
        path: PathBuf,
    },
    /// An error of the MCAP layer that is not an I/O error.
    #[error("MCAP: {0}")]
    Mcap(String),
    /// A JSON message could not be encoded, or a JSON topic could not be parsed.
    #[error("JSON: {0}")]
    Json(String),
    /// A message could not be decoded (protobuf), or a topic has an unexpected encoding.
    #[error("decode: {0}")]
    Decode(String),
    /// A protobuf message could not be encoded.
    #[error("encode: {0}")]
    Encode(String),
    /// A topic (or a message path) is not in the log.
    #[error("not found: {0}")]
    NotFound(String),
    /// The writer thread stopped (or panicked) without a more specific error.
    #[error("writer thread: {0}")]
    WriterThread(String),
    /// Invalid [`RecorderOptions`](crate::RecorderOptions) / [`LogOptions`](crate::LogOptions).
    #[error("invalid options: {0}")]
    InvalidOptions(String),
    /// Invalid input, e.g. a negative or non-finite time stamp.
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

fn is_disk_full(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::StorageFull | io::ErrorKind::QuotaExceeded
    ) || e.raw_os_error() == Some(ENOSPC)
}

#[cfg(target_os = "linux")]
const ENOSPC: i32 = 28;
#[cfg(not(target_os = "linux"))]
const ENOSPC: i32 = i32::MIN; // only the ErrorKind check applies

impl CaptureError {
    /// Wraps an I/O error on `path`; a full device becomes [`CaptureError::DiskFull`].
    pub(crate) fn io(path: &Path, e: io::Error) -> CaptureError {
        if is_disk_full(&e) {
            CaptureError::DiskFull {
                path: path.to_path_buf(),
            }
        } else {
            CaptureError::Io {
                path: path.to_path_buf(),
                source: Arc::new(e),
            }
        }
    }

    /// Wraps an MCAP error; I/O errors anywhere in its source chain are kept as I/O errors
    /// (so ENOSPC becomes [`CaptureError::DiskFull`]).
    pub(crate) fn mcap(path: &Path, e: mcap::McapError) -> CaptureError {
        let e = match e {
            mcap::McapError::Io(io) => return CaptureError::io(path, io),
            other => other,
        };
        // The error may wrap an io::Error deeper down (binrw parse/write errors).
        let mut source: Option<&(dyn std::error::Error + 'static)> = Some(&e);
        while let Some(s) = source {
            if let Some(io) = s.downcast_ref::<io::Error>() {
                return CaptureError::io(path, io::Error::new(io.kind(), io.to_string()));
            }
            source = s.source();
        }
        let text = e.to_string();
        if text.contains("No space left on device") || text.contains("os error 28") {
            return CaptureError::DiskFull {
                path: path.to_path_buf(),
            };
        }
        CaptureError::Mcap(text)
    }
}

/// Shorthand used throughout the crate.
pub(crate) type Result<T, E = CaptureError> = std::result::Result<T, E>;
