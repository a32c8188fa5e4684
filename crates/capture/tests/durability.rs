//! Durability: a writer killed with SIGKILL leaves a readable prefix covering everything up to
//! its last flush; a file cut or corrupted anywhere is read up to the first bad record.
//!
//! The SIGKILL tests re-execute this test binary (`child_writer` only, selected by
//! `OSID_CAPTURE_CHILD=<path>`) so that a real process is killed mid-write.

mod common;

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::*;
use osid_capture::foxglove::messages::{FrameTransforms, Log, SceneUpdate};
use osid_capture::{LogReader, Recorder, RecorderOptions, RunWriter, topics};

const CHILD_ENV: &str = "OSID_CAPTURE_CHILD";
const MODE_ENV: &str = "OSID_CAPTURE_CHILD_MODE";
const DT: f64 = 1e-3;

/// Not a test of its own: the body of the child process. Without `OSID_CAPTURE_CHILD` it returns
/// at once.
#[test]
fn child_writer() {
    let Ok(path) = std::env::var(CHILD_ENV) else {
        return;
    };
    let mode = std::env::var(MODE_ENV).unwrap_or_default();
    let mut rec = Recorder::create(&path, layout(), RecorderOptions::exact()).expect("create");
    let mut out = std::io::stdout();
    writeln!(out, "OSID_STARTED").unwrap();
    out.flush().unwrap();
    let started = Instant::now();
    let mut reached = false;
    let mut last_flushed = None;
    for k in 0..2_000_000usize {
        let mut f = rec.frame();
        fill(&mut f, k, DT);
        rec.submit(f).expect("submit");
        if mode == "slow" {
            if !reached {
                if let Some(w) = rec.written_until().filter(|&w| w >= 2.5) {
                    let flushed = rec.flushed_until().unwrap_or(-1.0);
                    writeln!(out, "OSID_REACHED {w} {flushed}").unwrap();
                    out.flush().unwrap();
                    reached = true;
                }
            } else {
                std::thread::sleep(Duration::from_millis(1));
            }
        } else {
            let flushed = rec.flushed_until();
            if flushed != last_flushed {
                if let Some(fl) = flushed {
                    writeln!(out, "OSID_FLUSHED {fl}").unwrap();
                    out.flush().unwrap();
                }
                last_flushed = flushed;
            }
        }
        // The parent kills us long before; never outlive a lost parent by much.
        if started.elapsed() > Duration::from_secs(60) {
            break;
        }
    }
    // Reached only if the parent did not kill us: leave the file truncated anyway.
    std::process::abort();
}

fn spawn_child(path: &std::path::Path, mode: &str) -> (Child, mpsc::Receiver<String>) {
    let exe = std::env::current_exe().unwrap();
    let mut child = Command::new(exe)
        .args(["child_writer", "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD_ENV, path)
        .env(MODE_ENV, mode)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn child");
    let stdout = child.stdout.take().unwrap();
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (child, rx)
}

fn wait_line(rx: &mpsc::Receiver<String>, prefix: &str) -> String {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            // The harness may print "test child_writer ... " before the child's first line.
            Ok(l) if l.contains(prefix) => return l[l.find(prefix).unwrap_or(0)..].to_string(),
            Ok(_) => {}
            Err(e) => panic!("no {prefix} line from the child: {e}"),
        }
    }
}

/// Checks that every message decodes, every every-tick topic holds a contiguous prefix of ticks
/// 0..n (values as written), and returns n per topic.
fn check_prefix(r: &LogReader) -> Vec<usize> {
    // Every message decodes.
    for info in r.topics() {
        for m in r.messages(&info.topic) {
            match info.message_encoding.as_str() {
                "json" => {
                    serde_json::from_slice::<serde_json::Value>(m.data)
                        .unwrap_or_else(|e| panic!("{} at {}: {e}", info.topic, m.t));
                }
                "protobuf" => {
                    let ok = match info.schema_name.as_str() {
                        "foxglove.FrameTransforms" => {
                            <FrameTransforms as osid_capture::foxglove::Decode>::decode(m.data)
                                .is_ok()
                        }
                        "foxglove.SceneUpdate" => {
                            <SceneUpdate as osid_capture::foxglove::Decode>::decode(m.data).is_ok()
                        }
                        "foxglove.Log" => {
                            <Log as osid_capture::foxglove::Decode>::decode(m.data).is_ok()
                        }
                        other => panic!("unexpected schema {other}"),
                    };
                    assert!(ok, "{} at {} does not decode", info.topic, m.t);
                }
                other => panic!("unexpected encoding {other}"),
            }
        }
    }
    let mut counts = Vec::new();
    for t in topics::EVERY_TICK {
        let times: Vec<u64> = r.messages(t).map(|m| m.log_time_ns).collect();
        for (k, &ns) in times.iter().enumerate() {
            assert_eq!(
                ns,
                (k as f64 * DT * 1e9).round() as u64,
                "{t}: tick {k} missing or out of order"
            );
        }
        counts.push(times.len());
    }
    let (_, pos) = r
        .series(topics::JOINT_STATES, "position[0]")
        .unwrap_or_default();
    for (k, p) in pos.iter().enumerate() {
        assert_eq!(*p, joint_position(k, 0), "tick {k}");
    }
    let tf = match r.frame_transforms() {
        Ok(tf) => tf,
        Err(osid_capture::CaptureError::NotFound(_)) => Vec::new(), // cut before the channel
        Err(e) => panic!("{e}"),
    };
    for (k, (_, trs)) in tf.iter().enumerate() {
        let p = trs[2].translation.unwrap();
        assert_eq!([p.x, p.y, p.z], link_translation(k, 2));
    }
    let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
    assert!(
        hi - lo <= 1,
        "topics differ by more than the last tick: {counts:?}"
    );
    counts
}

#[test]
fn sigkill_after_crossing_2_5_s_keeps_all_but_the_last_second() {
    let path = temp_path("sigkill-slow");
    let (mut child, rx) = spawn_child(&path, "slow");
    let line = wait_line(&rx, "OSID_REACHED");
    child.kill().expect("SIGKILL");
    child.wait().unwrap();
    let mut it = line
        .split_whitespace()
        .skip(1)
        .map(|x| x.parse::<f64>().unwrap());
    let (reached, flushed) = (it.next().unwrap(), it.next().unwrap());
    assert!(reached >= 2.5 && flushed >= 1.0, "{line}");

    let r = LogReader::open(&path).expect("a killed writer's file opens");
    assert!(r.truncated(), "no summary / footer after SIGKILL");
    assert_eq!(r.model().unwrap()["robot"], "toy");
    let counts = check_prefix(&r);
    let n = *counts.iter().min().unwrap();
    let last = (n as f64 - 1.0) * DT;
    assert!(
        last >= reached - 1.0 - 1e-9,
        "ticks up to {last} s kept, reached {reached} s"
    );
    assert!(
        last >= flushed - 1e-9,
        "ticks up to {last} s kept, flushed up to {flushed} s"
    );
    reindex_and_open_with_the_summary(&path, &r, &counts);
    std::fs::remove_file(&path).unwrap();
}

/// The killed run's file has no summary, so mcap's summary-based (seeking) reading refuses it;
/// after [`osid_capture::recover`], the summary's chunk indexes reach every message, the
/// statistics count them, and the copy reads as a complete log with the same ticks.
fn reindex_and_open_with_the_summary(path: &std::path::Path, cut: &LogReader, counts: &[usize]) {
    let bytes = std::fs::read(path).unwrap();
    assert!(!matches!(mcap::Summary::read(&bytes), Ok(Some(_))), "a killed run has no summary");
    let fixed = path.with_extension("recovered.mcap");
    let rec = osid_capture::recover(path, &fixed).expect("recover");
    assert!(rec.stop_reason.is_some(), "the input was incomplete");
    let total: usize = cut.topics().iter().map(|t| t.count as usize).sum();
    assert_eq!(rec.messages as usize, total);

    let bytes = std::fs::read(&fixed).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("the recovered file has a summary");
    assert_eq!(summary.stats.as_ref().unwrap().message_count as usize, total);
    let mut through_index = 0;
    for index in &summary.chunk_indexes {
        for m in summary.stream_chunk(&bytes, index).unwrap() {
            m.unwrap();
            through_index += 1;
        }
    }
    assert_eq!(through_index, total);
    let whole = LogReader::open(&fixed).unwrap();
    assert!(!whole.truncated(), "{:?}", whole.stop_reason());
    assert_eq!(check_prefix(&whole), counts);
    assert!(matches!(osid_capture::recover(&fixed, &fixed), Err(osid_capture::CaptureError::InvalidOptions(_))));
    std::fs::remove_file(&fixed).unwrap();
}

#[test]
fn sigkill_at_arbitrary_moments_while_writing_fast() {
    let seed = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos() as u64;
    for round in 0..3u64 {
        let delay = 150 + ((seed ^ (round << 20)).wrapping_mul(6364136223846793005) >> 33) % 1200;
        let path = temp_path("sigkill-fast");
        let (mut child, rx) = spawn_child(&path, "fast");
        wait_line(&rx, "OSID_STARTED");
        let deadline = Instant::now() + Duration::from_millis(delay);
        let mut flushed: f64 = -1.0;
        while Instant::now() < deadline {
            if let Ok(l) = rx.recv_timeout(Duration::from_millis(5))
                && let Some(i) = l.find("OSID_FLUSHED ")
                && let Some(v) = l[i..].strip_prefix("OSID_FLUSHED ")
            {
                flushed = flushed.max(v.parse().unwrap());
            }
        }
        child.kill().expect("SIGKILL");
        child.wait().unwrap();
        let r = LogReader::open(&path).expect("a killed writer's file opens");
        let counts = check_prefix(&r);
        let n = *counts.iter().min().unwrap();
        if flushed >= 0.0 {
            assert!(
                (n as f64 - 1.0) * DT >= flushed - 1e-9,
                "round {round} (killed after {delay} ms): {n} ticks, flushed up to {flushed} s"
            );
        }
        eprintln!(
            "round {round}: killed after {delay} ms, {n} ticks readable, flushed up to {flushed} s, truncated = {}",
            r.truncated()
        );
        std::fs::remove_file(&path).unwrap();
    }
}

fn small_log(flush_interval: f64, ticks: usize) -> Vec<u8> {
    let options = RecorderOptions {
        flush_interval,
        ..RecorderOptions::exact()
    };
    let mut w = RunWriter::from_writer(Vec::new(), layout(), &options).unwrap();
    let mut f = osid_capture::TickFrame::new();
    for k in 0..ticks {
        f.clear();
        fill(&mut f, k, DT);
        w.write_tick(&f).unwrap();
    }
    w.finish_into_inner().unwrap().1
}

#[test]
fn cut_anywhere_reads_a_prefix() {
    let bytes = small_log(0.05, 400); // a chunk every 50 ticks
    let full = LogReader::from_bytes(&bytes).unwrap();
    assert!(!full.truncated());
    assert_eq!(check_prefix(&full), vec![400; 6]);
    let mut last_n = 0;
    let step = (bytes.len() / 300).max(1);
    let mut cut = 0;
    while cut < bytes.len() {
        let r =
            LogReader::from_bytes(&bytes[..cut]).unwrap_or_else(|e| panic!("cut at {cut}: {e}"));
        assert!(r.truncated(), "cut at {cut} of {}", bytes.len());
        let n = *check_prefix(&r).iter().min().unwrap();
        assert!(n >= last_n, "a longer prefix never holds fewer ticks");
        last_n = n;
        cut += step;
    }
    assert!(last_n >= 300, "the last cuts keep most ticks ({last_n})");
}

#[test]
fn corrupt_chunk_stops_the_read_there() {
    let bytes = small_log(0.05, 400);
    // Flip one byte in the middle of the file: the chunk holding it fails its CRC (or does not
    // decompress), so reading stops before it and keeps the chunks before.
    let mut bad = bytes.clone();
    let at = bytes.len() / 2;
    bad[at] ^= 0x5a;
    let r = LogReader::from_bytes(&bad).unwrap();
    assert!(r.truncated());
    assert!(r.stop_reason().is_some());
    let n = *check_prefix(&r).iter().min().unwrap();
    assert!(n > 50 && n < 400, "{n}");
}
