//! A full disk is an error (CaptureError::DiskFull) from submit / event / finish: never a panic,
//! never silent.

mod common;

use std::io;

use common::*;
use osid_capture::{
    CaptureError, Event, EventKind, LogOptions, LogWriter, Recorder, RecorderOptions,
};

/// A byte sink that accepts `room` bytes, then fails every write with ENOSPC.
struct FullAfter {
    room: usize,
}

impl io::Write for FullAfter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.room == 0 {
            return Err(io::Error::from(io::ErrorKind::StorageFull));
        }
        let n = buf.len().min(self.room);
        self.room -= n;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Submits ticks until an error shows up (or `ticks` are submitted), then finishes; returns the
/// first error seen and where.
fn run(mut rec: Recorder, ticks: usize) -> (Option<CaptureError>, &'static str) {
    for k in 0..ticks {
        let mut f = rec.frame();
        fill(&mut f, k, 1e-3);
        if let Err(e) = rec.submit(f) {
            // Later calls keep returning the writer thread's error.
            let f = rec_frame(&mut rec, k + 1);
            assert!(matches!(rec.submit(f), Err(CaptureError::DiskFull { .. })));
            assert!(matches!(
                rec.event(Event::new(k as f64 * 1e-3, EventKind::Error, "x", "")),
                Err(CaptureError::DiskFull { .. })
            ));
            assert!(matches!(rec.finish(), Err(CaptureError::DiskFull { .. })));
            return (Some(e), "submit");
        }
    }
    match rec.finish() {
        Ok(_) => (None, "finish"),
        Err(e) => (Some(e), "finish"),
    }
}

fn rec_frame(rec: &mut Recorder, k: usize) -> osid_capture::TickFrame {
    let mut f = rec.frame();
    fill(&mut f, k, 1e-3);
    f
}

#[test]
fn dev_full_is_disk_full() {
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("no /dev/full here: skipped");
        return;
    }
    let options = RecorderOptions {
        overwrite: true,
        ..RecorderOptions::exact()
    };
    // The first flush (at t = 1 s) hits ENOSPC; 3 s of ticks make sure submit sees it.
    let rec = Recorder::create("/dev/full", layout(), options).expect("/dev/full opens");
    let (e, place) = run(rec, 3000);
    match e {
        Some(CaptureError::DiskFull { path }) => {
            assert_eq!(path, std::path::Path::new("/dev/full"));
            eprintln!("DiskFull reported by {place}");
        }
        other => panic!("expected DiskFull, got {other:?}"),
    }
}

#[test]
fn enospc_after_n_bytes_is_disk_full() {
    // No room at all: the header cannot be written, create fails.
    let e = Recorder::from_writer(FullAfter { room: 0 }, layout(), RecorderOptions::exact());
    assert!(
        matches!(e, Err(CaptureError::DiskFull { .. })),
        "{:?}",
        e.err()
    );
    for room in [100, 5_000, 200_000] {
        let rec = Recorder::from_writer(FullAfter { room }, layout(), RecorderOptions::exact())
            .unwrap();
        let (e, place) = run(rec, 3000);
        assert!(
            matches!(e, Some(CaptureError::DiskFull { .. })),
            "room {room}: expected DiskFull, got {e:?} from {place}"
        );
    }
    // Short run: the error surfaces at finish (nothing was flushed before).
    let rec = Recorder::from_writer(FullAfter { room: 50 }, layout(), RecorderOptions::exact())
        .unwrap();
    let (e, place) = run(rec, 10);
    assert!(
        matches!(e, Some(CaptureError::DiskFull { .. })) && place == "finish",
        "{e:?} {place}"
    );
}

#[test]
fn log_writer_reports_disk_full() {
    let mut w = LogWriter::from_writer(FullAfter { room: 64 }, &LogOptions::default()).unwrap();
    let ch = w.add_json_channel("/x", "osid.X", "{}").unwrap();
    let mut first = None;
    for k in 0..3000 {
        if let Err(e) = w.write_json(ch, k as f64 * 1e-3, &serde_json::json!({"k": k})) {
            first = Some(e);
            break;
        }
    }
    let e = first.expect("a flush at t = 1 s fails");
    assert!(matches!(e, CaptureError::DiskFull { .. }), "{e}");
    // Sticky.
    assert!(matches!(
        w.write_json(ch, 5.0, &1),
        Err(CaptureError::DiskFull { .. })
    ));
    assert!(matches!(w.finish(), Err(CaptureError::DiskFull { .. })));
}
