//! The control-path API: recycled frames, a bounded queue and a writer thread.

use std::collections::VecDeque;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use crate::error::{CaptureError, Result};
use crate::run_writer::{RecordStats, RunWriter};
use crate::types::{Event, RecorderOptions, RunLayout, TickFrame};

// Frames move by value (no boxing: the control path must not allocate); the queue's slots are
// preallocated by `sync_channel`.
#[allow(clippy::large_enum_variant)]
enum Msg {
    Tick(TickFrame),
    Event(Event),
    /// A point cloud on a topic (low rate, not on the per-tick path).
    Cloud(String, f64, Box<foxglove::messages::PointCloud>),
}

/// State shared with the writer thread.
struct Shared {
    failed: AtomicBool,
    error: Mutex<Option<CaptureError>>,
    /// Log time (ns) + 1 of the latest tick written by the thread; 0 = none.
    written_ns: AtomicU64,
    /// Log time (ns) + 1 up to which the file is flushed; 0 = none.
    flushed_ns: AtomicU64,
}

impl Shared {
    fn set_error(&self, e: &CaptureError) {
        if let Ok(mut slot) = self.error.lock()
            && slot.is_none()
        {
            *slot = Some(e.clone());
        }
        self.failed.store(true, Ordering::Release);
    }

    fn error(&self) -> CaptureError {
        match self.error.lock() {
            Ok(slot) => slot.clone(),
            Err(_) => None,
        }
        .unwrap_or_else(|| CaptureError::WriterThread("the writer thread stopped".into()))
    }
}

fn to_ns1(t: Option<f64>) -> u64 {
    match t {
        Some(t) => (t * 1e9).round() as u64 + 1,
        None => 0,
    }
}

fn from_ns1(v: u64) -> Option<f64> {
    if v == 0 {
        None
    } else {
        Some((v - 1) as f64 * 1e-9)
    }
}

/// Records a run to an MCAP file from the control loop.
///
/// The control thread only moves [`TickFrame`]s: [`Recorder::frame`] hands out a recycled frame
/// (cleared, capacity kept), [`Recorder::submit`] queues it on a bounded queue. A writer thread
/// encodes (JSON, protobuf), compresses and writes, then sends the frame back to the pool. In
/// steady state the control path does not allocate.
///
/// When the queue is full, `submit` blocks (`block_when_full = true`, offline runs: every tick
/// is kept) or drops the tick and counts it ([`Recorder::dropped`]; real-time runs). Events are
/// never dropped: in non-blocking mode an event that does not fit waits in a local queue and is
/// sent before the next tick.
///
/// If the writer thread fails (disk full…), the next `submit`, `event` or `finish` returns its
/// error. Dropping a `Recorder` without [`Recorder::finish`] finishes the file, ignoring errors.
pub struct Recorder {
    tx: Option<SyncSender<Msg>>,
    pool: Receiver<TickFrame>,
    spare: Option<TickFrame>,
    pending_events: VecDeque<Event>,
    shared: Arc<Shared>,
    handle: Option<JoinHandle<Result<RecordStats>>>,
    dropped: u64,
    block: bool,
    path: PathBuf,
}

impl Recorder {
    /// Creates the log file and starts the writer thread. Errors about the file (it exists, it
    /// cannot be created) and the options are returned here.
    pub fn create(
        path: impl AsRef<Path>,
        layout: RunLayout,
        options: RecorderOptions,
    ) -> Result<Recorder> {
        let path = path.as_ref().to_path_buf();
        let writer = RunWriter::create(&path, layout, &options)?;
        Self::start(writer, &options, path)
    }

    /// Like [`Recorder::create`], writing to any byte stream (e.g. a test writer that fails).
    pub fn from_writer<W: Write + Send + 'static>(
        writer: W,
        layout: RunLayout,
        options: RecorderOptions,
    ) -> Result<Recorder> {
        let writer = RunWriter::from_writer(writer, layout, &options)?;
        Self::start(writer, &options, PathBuf::from("<writer>"))
    }

    fn start<W: Write + Send + 'static>(
        writer: RunWriter<W>,
        options: &RecorderOptions,
        path: PathBuf,
    ) -> Result<Recorder> {
        let (tx, rx) = mpsc::sync_channel::<Msg>(options.queue_capacity);
        // Frames in circulation: the queue, the one being written, the one being filled, spares.
        let (pool_tx, pool_rx) = mpsc::sync_channel::<TickFrame>(options.queue_capacity + 4);
        // Every frame that can be in circulation at once exists from the start (empty: no heap
        // yet): `queue_capacity` queued + 1 being written + 1 held by the control thread (being
        // filled, or the spare of a dropped tick). So `frame()` never finds the pool empty,
        // however the writer thread is scheduled, and once each of these frames has been filled
        // once, nothing on the control path allocates.
        for _ in 0..options.queue_capacity + 2 {
            let _ = pool_tx.try_send(TickFrame::default());
        }
        let shared = Arc::new(Shared {
            failed: AtomicBool::new(false),
            error: Mutex::new(None),
            written_ns: AtomicU64::new(0),
            flushed_ns: AtomicU64::new(0),
        });
        let thread_shared = shared.clone();
        let handle = std::thread::Builder::new()
            .name("osid-capture".into())
            .spawn(move || writer_thread(writer, rx, pool_tx, thread_shared))
            .map_err(|e| CaptureError::WriterThread(format!("cannot spawn: {e}")))?;
        Ok(Recorder {
            tx: Some(tx),
            pool: pool_rx,
            spare: None,
            pending_events: VecDeque::new(),
            shared,
            handle: Some(handle),
            dropped: 0,
            block: options.block_when_full,
            path,
        })
    }

    /// The log's path (`<writer>` for [`Recorder::from_writer`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A frame to fill: recycled from the writer thread (cleared, capacity kept). The pool holds
    /// `queue_capacity + 2` frames, enough for every frame in circulation; a new one is made only
    /// if the caller holds more than one frame at a time.
    pub fn frame(&mut self) -> TickFrame {
        if let Some(mut f) = self.spare.take() {
            f.clear();
            return f;
        }
        self.pool.try_recv().unwrap_or_default()
    }

    /// Queues a filled frame for writing. `Ok(true)`: queued; `Ok(false)`: dropped (queue full in
    /// non-blocking mode); `Err`: the writer thread failed earlier (its error), or the frame's
    /// time is not finite and ≥ 0 (the recorder stays usable).
    pub fn submit(&mut self, frame: TickFrame) -> Result<bool> {
        if self.shared.failed.load(Ordering::Acquire) {
            self.spare = Some(frame);
            return Err(self.shared.error());
        }
        if !(frame.t.is_finite() && frame.t >= 0.0) {
            let t = frame.t;
            self.spare = Some(frame);
            return Err(CaptureError::InvalidInput(format!(
                "tick time must be finite and ≥ 0, got {t}"
            )));
        }
        let Some(tx) = self.tx.as_ref() else {
            self.spare = Some(frame);
            return Err(CaptureError::WriterThread("recorder closed".into()));
        };
        if self.block {
            match tx.send(Msg::Tick(frame)) {
                Ok(()) => Ok(true),
                Err(mpsc::SendError(msg)) => {
                    if let Msg::Tick(f) = msg {
                        self.spare = Some(f);
                    }
                    Err(self.shared.error())
                }
            }
        } else {
            // Events waiting for room go first, so they stay in order with the ticks.
            while let Some(ev) = self.pending_events.pop_front() {
                match tx.try_send(Msg::Event(ev)) {
                    Ok(()) => {}
                    Err(TrySendError::Full(Msg::Event(ev))) => {
                        self.pending_events.push_front(ev);
                        break;
                    }
                    Err(TrySendError::Full(_)) => break,
                    Err(TrySendError::Disconnected(_)) => {
                        self.spare = Some(frame);
                        return Err(self.shared.error());
                    }
                }
            }
            if !self.pending_events.is_empty() {
                self.dropped += 1;
                self.spare = Some(frame);
                return Ok(false);
            }
            match tx.try_send(Msg::Tick(frame)) {
                Ok(()) => Ok(true),
                Err(TrySendError::Full(msg)) => {
                    if let Msg::Tick(f) = msg {
                        self.spare = Some(f);
                    }
                    self.dropped += 1;
                    Ok(false)
                }
                Err(TrySendError::Disconnected(msg)) => {
                    if let Msg::Tick(f) = msg {
                        self.spare = Some(f);
                    }
                    Err(self.shared.error())
                }
            }
        }
    }

    /// Queues an event (never dropped; in non-blocking mode it may wait locally for room).
    pub fn event(&mut self, event: Event) -> Result<()> {
        if self.shared.failed.load(Ordering::Acquire) {
            return Err(self.shared.error());
        }
        if !(event.t.is_finite() && event.t >= 0.0) {
            return Err(CaptureError::InvalidInput(format!(
                "event time must be finite and ≥ 0, got {}",
                event.t
            )));
        }
        let Some(tx) = self.tx.as_ref() else {
            return Err(CaptureError::WriterThread("recorder closed".into()));
        };
        if self.block {
            return tx.send(Msg::Event(event)).map_err(|_| self.shared.error());
        }
        if !self.pending_events.is_empty() {
            self.pending_events.push_back(event);
            return Ok(());
        }
        match tx.try_send(Msg::Event(event)) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(Msg::Event(ev))) => {
                self.pending_events.push_back(ev);
                Ok(())
            }
            Err(TrySendError::Full(_)) => Ok(()),
            Err(TrySendError::Disconnected(_)) => Err(self.shared.error()),
        }
    }

    /// Queues a point cloud for `topic` at sim time `t` (e.g. a reconstructed surface, at a low
    /// rate). `Ok(false)`: dropped, the queue being full in non-blocking mode.
    pub fn point_cloud(&mut self, topic: &str, t: f64, cloud: foxglove::messages::PointCloud) -> Result<bool> {
        if self.shared.failed.load(Ordering::Acquire) {
            return Err(self.shared.error());
        }
        if !(t.is_finite() && t >= 0.0) {
            return Err(CaptureError::InvalidInput(format!("point cloud time must be finite and ≥ 0, got {t}")));
        }
        let Some(tx) = self.tx.as_ref() else {
            return Err(CaptureError::WriterThread("recorder closed".into()));
        };
        let msg = Msg::Cloud(topic.to_string(), t, Box::new(cloud));
        if self.block {
            return tx.send(msg).map(|_| true).map_err(|_| self.shared.error());
        }
        match tx.try_send(msg) {
            Ok(()) => Ok(true),
            Err(TrySendError::Full(_)) => Ok(false),
            Err(TrySendError::Disconnected(_)) => Err(self.shared.error()),
        }
    }

    /// Ticks dropped so far (non-blocking mode).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Sim time (s) of the latest tick the writer thread has encoded and written (not
    /// necessarily flushed); `None` before the first.
    pub fn written_until(&self) -> Option<f64> {
        from_ns1(self.shared.written_ns.load(Ordering::Acquire))
    }

    /// Sim time (s) up to which the file is flushed to the OS: a writer killed now leaves a file
    /// with every tick up to this time. `None` before the first flush.
    pub fn flushed_until(&self) -> Option<f64> {
        from_ns1(self.shared.flushed_ns.load(Ordering::Acquire))
    }

    /// Stops the writer thread after it has written everything queued, closes the file (summary,
    /// footer) and returns what was written.
    pub fn finish(mut self) -> Result<RecordStats> {
        self.close()
    }

    fn close(&mut self) -> Result<RecordStats> {
        let mut send_error = None;
        if let Some(tx) = self.tx.take() {
            while let Some(ev) = self.pending_events.pop_front() {
                if tx.send(Msg::Event(ev)).is_err() {
                    send_error = Some(());
                    break;
                }
            }
            drop(tx);
        }
        let Some(handle) = self.handle.take() else {
            return Err(CaptureError::WriterThread(
                "recorder already finished".into(),
            ));
        };
        let result = match handle.join() {
            Ok(r) => r,
            Err(_) => Err(CaptureError::WriterThread(
                "the writer thread panicked".into(),
            )),
        };
        if self.shared.failed.load(Ordering::Acquire) {
            return Err(self.shared.error());
        }
        let mut stats = result?;
        if send_error.is_some() {
            return Err(self.shared.error());
        }
        stats.dropped = self.dropped;
        Ok(stats)
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if self.handle.is_some() {
            let _ = self.close();
        }
    }
}

fn writer_thread<W: Write>(
    mut writer: RunWriter<W>,
    rx: Receiver<Msg>,
    pool: SyncSender<TickFrame>,
    shared: Arc<Shared>,
) -> Result<RecordStats> {
    for msg in rx.iter() {
        let r = match msg {
            Msg::Tick(mut f) => {
                let r = writer.write_tick(&f);
                f.clear();
                let _ = pool.try_send(f);
                r
            }
            Msg::Event(e) => writer.write_event(&e),
            Msg::Cloud(topic, t, c) => writer.write_point_cloud(&topic, t, &c),
        };
        if let Err(e) = r {
            shared.set_error(&e);
            return Err(e);
        }
        shared
            .written_ns
            .store(to_ns1(writer.written_until()), Ordering::Release);
        shared
            .flushed_ns
            .store(to_ns1(writer.flushed_until()), Ordering::Release);
    }
    match writer.finish() {
        Ok(s) => Ok(s),
        Err(e) => {
            shared.set_error(&e);
            Err(e)
        }
    }
}
