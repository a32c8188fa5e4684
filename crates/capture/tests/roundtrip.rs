//! Write a synthetic run, read it back, compare.

mod common;

use common::*;
use osid_capture::foxglove::messages::{self as fx, SceneUpdate};
use osid_capture::{
    CaptureError, Compression, Event, EventKind, LogReader, Recorder, RecorderOptions, RunWriter,
    topics,
};

const N: usize = 2500; // 2.5 s at 1 ms: crosses two flush boundaries and scene intervals
const DT: f64 = 1e-3;

fn write_with_recorder(
    path: &std::path::Path,
    options: RecorderOptions,
) -> osid_capture::RecordStats {
    let mut rec = Recorder::create(path, layout(), options).expect("create");
    rec.event(Event::new(0.0, EventKind::Phase, "stand", "start"))
        .unwrap();
    for k in 0..N {
        let mut f = rec.frame();
        fill(&mut f, k, DT);
        assert!(rec.submit(f).expect("submit"), "blocking mode never drops");
        if k == 1200 {
            rec.event(Event::new(
                k as f64 * DT,
                EventKind::ContactAdded,
                "l_sole",
                "4 points",
            ))
            .unwrap();
            rec.event(Event::new(
                k as f64 * DT,
                EventKind::Warning,
                "hand",
                "joint limit near",
            ))
            .unwrap();
        }
    }
    rec.event(Event::new((N - 1) as f64 * DT, EventKind::End, "", ""))
        .unwrap();
    rec.finish().expect("finish")
}

fn check_log(r: &LogReader) {
    assert!(!r.truncated(), "{:?}", r.stop_reason());
    assert!(r.library().starts_with("osid-capture "));
    // Topics: schema names and encodings.
    let topics = r.topics();
    let find = |t: &str| {
        topics
            .iter()
            .find(|x| x.topic == t)
            .unwrap_or_else(|| panic!("no {t}"))
    };
    for (t, schema) in [
        (topics::TF, "foxglove.FrameTransforms"),
        (topics::SCENE_ROBOT, "foxglove.SceneUpdate"),
        (topics::SCENE_ENVIRONMENT, "foxglove.SceneUpdate"),
        (topics::SCENE_MARKERS, "foxglove.SceneUpdate"),
        (topics::LOG, "foxglove.Log"),
    ] {
        let i = find(t);
        assert_eq!(i.schema_name, schema, "{t}");
        assert_eq!(i.schema_encoding, "protobuf", "{t}");
        assert_eq!(i.message_encoding, "protobuf", "{t}");
    }
    for (t, schema) in [
        (topics::MODEL, "osid.Model"),
        (topics::JOINT_STATES, "osid.JointState"),
        (topics::STATE, "osid.State"),
        (topics::CONTROLLER, "osid.Controller"),
        (topics::CONTACTS, "osid.Contacts"),
        (topics::EVENTS, "osid.Event"),
    ] {
        let i = find(t);
        assert_eq!(i.schema_name, schema, "{t}");
        assert_eq!(i.schema_encoding, "jsonschema", "{t}");
        assert_eq!(i.message_encoding, "json", "{t}");
    }
    // Every tick on every every-tick topic, at its time.
    for t in topics::EVERY_TICK {
        assert_eq!(find(t).count, N as u64, "{t}");
        let times: Vec<u64> = r.messages(t).map(|m| m.log_time_ns).collect();
        for (k, &ns) in times.iter().enumerate() {
            assert_eq!(ns, (k as f64 * DT * 1e9).round() as u64, "{t} tick {k}");
        }
    }
    assert_eq!(find(topics::MODEL).count, 1);
    // Scenes at t = 0, 1, 2 s.
    for t in [topics::SCENE_ROBOT, topics::SCENE_ENVIRONMENT] {
        let times: Vec<f64> = r.messages(t).map(|m| m.t).collect();
        assert_eq!(times, vec![0.0, 1.0, 2.0], "{t}");
    }
    assert_eq!(find(topics::EVENTS).count, 4);
    assert_eq!(find(topics::LOG).count, 4);

    // Series equal what was written.
    let (t, pos) = r.series(topics::JOINT_STATES, "position[1]").unwrap();
    assert_eq!(t.len(), N);
    for k in 0..N {
        assert!(close(t[k], k as f64 * DT));
        assert_eq!(pos[k], joint_position(k, 1), "tick {k}");
    }
    let (_, tot) = r.series(topics::CONTROLLER, "timings.total_us").unwrap();
    assert_eq!(tot, (0..N).map(total_us).collect::<Vec<_>>());
    let (th, en) = r
        .series(topics::CONTROLLER, "tasks.hand.error_norm")
        .unwrap();
    let expect: Vec<(f64, f64)> = (0..N)
        .filter(|k| k % 100 != 99)
        .map(|k| {
            let e = hand_error(k);
            (
                k as f64 * DT,
                (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt(),
            )
        })
        .collect();
    assert_eq!(
        th.len(),
        expect.len(),
        "ticks without the hand task are skipped"
    );
    for (i, (tk, v)) in expect.iter().enumerate() {
        assert!(
            close(th[i], *tk) && close(en[i], *v),
            "{i}: {} {} vs {tk} {v}",
            th[i],
            en[i]
        );
    }
    let (_, fzs) = r.series(topics::CONTACTS, "controller.l_sole.fz").unwrap();
    assert_eq!(fzs, (0..N).map(fz).collect::<Vec<_>>());
    let (_, simfz) = r.series(topics::CONTACTS, "sim.l_foot.fz").unwrap();
    assert!(simfz.iter().all(|&v| v == 250.0));
    let (_, npts) = r.series(topics::CONTACTS, "sim.l_foot.n_points").unwrap();
    assert!(npts.iter().all(|&v| v == 2.0));
    let (tz, _) = r.series(topics::STATE, "zmp[0]").unwrap();
    assert_eq!(tz.len(), N.div_ceil(2), "null zmp is skipped");
    let (_, cap) = r.series(topics::CONTACTS, "controller.l_sole.cap").unwrap();
    assert_eq!(cap.len(), 10);
    let (_, poly) = r.series(topics::STATE, "support_polygon[2][1]").unwrap();
    assert!(poly.iter().all(|&v| v == -0.1));
    assert!(matches!(
        r.series(topics::CONTROLLER, "tasks.nope.error_norm"),
        Err(CaptureError::NotFound(_))
    ));
    assert!(matches!(
        r.series("/nope", "x"),
        Err(CaptureError::NotFound(_))
    ));
    assert!(matches!(r.json(topics::TF), Err(CaptureError::Decode(_))));

    // Whole JSON messages.
    let js = r.json(topics::JOINT_STATES).unwrap();
    assert_eq!(js[5].1["name"], serde_json::json!(JOINTS));
    assert_eq!(
        js[1500].1["timestamp"],
        serde_json::json!({"sec": 1, "nsec": 500_000_000})
    );
    let ctl = r.json(topics::CONTROLLER).unwrap();
    assert_eq!(ctl[3].1["status"], "optimal");
    assert_eq!(ctl[3].1["levels"][0]["tasks"], serde_json::json!(["hand"]));
    assert_eq!(ctl[99].1["levels"][0]["tasks"], serde_json::json!(["com"]));
    assert!(ctl[99].1["tasks"].get("hand").is_none());
    let ev = r.json(topics::EVENTS).unwrap();
    let kinds: Vec<&str> = ev
        .iter()
        .map(|(_, v)| v["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["phase", "contact_added", "warning", "end"]);
    assert_eq!(ev[1].1["name"], "l_sole");
    assert!(close(ev[1].0, 1.2));

    // /tf: one transform per link, parent world.
    let tf = r.frame_transforms().unwrap();
    assert_eq!(tf.len(), N);
    for (k, (t, trs)) in tf.iter().enumerate() {
        assert!(close(*t, k as f64 * DT));
        let ids: Vec<&str> = trs.iter().map(|x| x.child_frame_id.as_str()).collect();
        assert_eq!(ids, LINKS);
        for (l, tr) in trs.iter().enumerate() {
            assert_eq!(tr.parent_frame_id, "world");
            let p = tr.translation.unwrap();
            assert_eq!([p.x, p.y, p.z], link_translation(k, l), "tick {k} link {l}");
            let q = tr.rotation.unwrap();
            assert_eq!([q.z, q.w], [(0.1 * l as f64).sin(), (0.1 * l as f64).cos()]);
            let ts = tr.timestamp.unwrap();
            assert_eq!(ts.total_nanos(), (k as f64 * DT * 1e9).round() as u64);
        }
    }

    // Markers: contact points, force arrows, CoM / CP / ZMP, support polygon.
    let markers = r.decode::<SceneUpdate>(topics::SCENE_MARKERS).unwrap();
    for (k, (_, m)) in markers.iter().enumerate().take(4) {
        assert_eq!(m.entities.len(), 1);
        let e = &m.entities[0];
        assert_eq!((e.id.as_str(), e.frame_id.as_str()), ("markers", "world"));
        let zmp = usize::from(k % 2 == 0);
        assert_eq!(e.spheres.len(), 4 + 2 + 2 + zmp, "tick {k}");
        assert_eq!(e.arrows.len(), 4 + 2);
        let a = &e.arrows[0];
        let f = [1.0, 0.0, fz(k) / 4.0];
        let norm = (f[0] * f[0] + f[2] * f[2]).sqrt();
        assert!(close(a.shaft_length, norm / 500.0));
        // The arrow's +x axis is along the force.
        let q = a.pose.unwrap().orientation.unwrap();
        let x = osid_capture::Pose::new([0.0; 3], [q.x, q.y, q.z, q.w]).rotate([1.0, 0.0, 0.0]);
        for i in 0..3 {
            assert!((x[i] - f[i] / norm).abs() < 1e-12);
        }
        assert_eq!(e.lines.len(), 1);
        assert_eq!(e.lines[0].r#type, fx::line_primitive::Type::LineLoop as i32);
        assert_eq!(e.lines[0].points.len(), 4);
        let com = e.spheres[6].pose.unwrap().position.unwrap();
        assert_eq!(com.z, 0.75 + 1e-5 * k as f64);
    }

    // Robot and environment scenes.
    let robot = r.decode::<SceneUpdate>(topics::SCENE_ROBOT).unwrap();
    let e = &robot[0].1.entities;
    let ids: Vec<&str> = e.iter().map(|x| x.id.as_str()).collect();
    assert_eq!(ids, ["robot/base", "robot/l_foot", "robot/r_hand"]);
    assert!(
        e.iter()
            .all(|x| x.frame_locked && x.id.ends_with(&x.frame_id))
    );
    assert_eq!((e[0].cubes.len(), e[0].spheres.len()), (1, 1));
    assert_eq!(e[1].models[0].url, "file:///robots/toy/foot.stl");
    assert_eq!((e[2].cylinders.len(), e[2].spheres.len()), (1, 2));
    let env = r.decode::<SceneUpdate>(topics::SCENE_ENVIRONMENT).unwrap();
    let e = &env[0].1.entities;
    assert_eq!(
        e.iter().map(|x| x.id.as_str()).collect::<Vec<_>>(),
        ["env/ground", "env/ramp"]
    );
    assert_eq!(
        e[1].triangles[0].indices,
        vec![0, 1, 2],
        "out-of-range triangle skipped"
    );
    let logs = r.decode::<fx::Log>(topics::LOG).unwrap();
    assert_eq!(logs[2].1.level, fx::log::Level::Warning as i32);
    assert_eq!(logs[2].1.message, "warning hand: joint limit near");

    // /model.
    let m = r.model().unwrap();
    assert_eq!(m["robot"], "toy");
    assert_eq!(m["nq"], 9);
    assert_eq!(m["joints"][1]["name"], "j_elbow");
    assert_eq!(m["joints"][1]["effort"], 40.0);
    assert_eq!(m["links"], serde_json::json!(LINKS));
    assert_eq!(m["contact_frames"], serde_json::json!(["l_sole"]));
    assert_eq!(m["force_scale"], 1.0 / 500.0);
    assert_eq!(m["controller"], "reduced", "extra merged");
}

#[test]
fn recorder_roundtrip() {
    let path = temp_path("roundtrip");
    let stats = write_with_recorder(&path, RecorderOptions { scene_interval: 1.0, ..RecorderOptions::exact() });
    assert_eq!(stats.ticks, N as u64);
    assert_eq!(stats.dropped, 0);
    assert_eq!(stats.bytes, std::fs::metadata(&path).unwrap().len());
    // model + 6 per tick + 2 scenes × 3 + 4 events × 2
    assert_eq!(stats.messages, 1 + 6 * N as u64 + 6 + 8);
    let r = LogReader::open(&path).unwrap();
    check_log(&r);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn run_writer_roundtrip_all_compressions() {
    for compression in [Compression::Zstd, Compression::Lz4, Compression::None] {
        let options = RecorderOptions {
            compression,
            scene_interval: 1.0,
            ..RecorderOptions::exact()
        };
        let mut w = RunWriter::from_writer(Vec::new(), layout(), &options).unwrap();
        w.write_event(&Event::new(0.0, EventKind::Phase, "stand", "start"))
            .unwrap();
        let mut f = osid_capture::TickFrame::new();
        for k in 0..N {
            f.clear();
            fill(&mut f, k, DT);
            w.write_tick(&f).unwrap();
            if k == 1200 {
                w.write_event(&Event::new(
                    1.2,
                    EventKind::ContactAdded,
                    "l_sole",
                    "4 points",
                ))
                .unwrap();
                w.write_event(&Event::new(
                    1.2,
                    EventKind::Warning,
                    "hand",
                    "joint limit near",
                ))
                .unwrap();
            }
        }
        w.write_event(&Event::new((N - 1) as f64 * DT, EventKind::End, "", ""))
            .unwrap();
        let (stats, bytes) = w.finish_into_inner().unwrap();
        assert_eq!(stats.bytes, bytes.len() as u64);
        let r = LogReader::from_bytes(&bytes).unwrap();
        check_log(&r);
    }
}

#[test]
fn drop_without_finish_finishes_the_file() {
    let path = temp_path("dropped");
    {
        let mut rec = Recorder::create(&path, layout(), RecorderOptions::exact()).unwrap();
        for k in 0..1500 {
            let mut f = rec.frame();
            fill(&mut f, k, DT);
            rec.submit(f).unwrap();
        }
    } // dropped: writes the queue, the summary and the footer
    let r = LogReader::open(&path).unwrap();
    assert!(!r.truncated(), "{:?}", r.stop_reason());
    assert_eq!(r.messages(topics::TF).count(), 1500);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn empty_run_has_model() {
    let path = temp_path("empty");
    let rec = Recorder::create(&path, layout(), RecorderOptions::exact()).unwrap();
    let stats = rec.finish().unwrap();
    assert_eq!((stats.ticks, stats.messages), (0, 1));
    let r = LogReader::open(&path).unwrap();
    assert!(!r.truncated());
    assert_eq!(r.model().unwrap()["robot"], "toy");
    assert_eq!(r.frame_transforms().unwrap().len(), 0);
    assert_eq!(r.series(topics::CONTROLLER, "t").unwrap().0.len(), 0);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let path = temp_path("badinput");
    let mut rec = Recorder::create(&path, layout(), RecorderOptions::exact()).unwrap();
    let mut f = rec.frame();
    f.t = f64::NAN;
    assert!(matches!(rec.submit(f), Err(CaptureError::InvalidInput(_))));
    let mut f = rec.frame();
    f.t = -1.0;
    assert!(matches!(rec.submit(f), Err(CaptureError::InvalidInput(_))));
    assert!(matches!(
        rec.event(Event::new(f64::INFINITY, EventKind::Error, "x", "")),
        Err(CaptureError::InvalidInput(_))
    ));
    // Mismatched sizes (more poses than links, no joints, non-finite values) are written as given.
    let mut f = rec.frame();
    f.t = 0.5;
    f.link_poses = vec![osid_capture::Pose::IDENTITY; 7];
    f.com = [f64::NAN, f64::INFINITY, 0.0];
    f.push_contact("c").forces.push([f64::NAN, 0.0, 1.0]); // no points: no arrow
    f.push_sim_contact("b", [0.0; 3], [0.0, 0.0, 1.0], [0.0; 3]); // zero force: no arrow
    assert!(rec.submit(f).unwrap());
    rec.finish().unwrap();
    let r = LogReader::open(&path).unwrap();
    let tf = r.frame_transforms().unwrap();
    assert_eq!(tf[0].1.len(), 3);
    let st = r.json(topics::STATE).unwrap();
    assert!(st[0].1["com"][0].is_null(), "non-finite floats become null");

    // Invalid options.
    for o in [
        RecorderOptions {
            flush_interval: 2.0,
            ..RecorderOptions::exact()
        },
        RecorderOptions {
            flush_interval: 0.0,
            ..RecorderOptions::exact()
        },
        RecorderOptions {
            scene_interval: f64::NAN,
            ..RecorderOptions::exact()
        },
        RecorderOptions {
            queue_capacity: 0,
            ..RecorderOptions::exact()
        },
    ] {
        let p = temp_path("badopts");
        assert!(matches!(
            Recorder::create(&p, layout(), o),
            Err(CaptureError::InvalidOptions(_))
        ));
        assert!(!p.exists());
    }
}

#[test]
fn existing_file_needs_overwrite() {
    let path = temp_path("exists");
    std::fs::write(&path, b"precious").unwrap();
    match Recorder::create(&path, layout(), RecorderOptions::exact()) {
        Err(CaptureError::Exists(p)) => assert_eq!(p, path),
        Err(e) => panic!("expected Exists, got {e}"),
        Ok(_) => panic!("expected Exists, got a recorder"),
    }
    assert_eq!(std::fs::read(&path).unwrap(), b"precious", "file untouched");
    let options = RecorderOptions {
        overwrite: true,
        ..RecorderOptions::exact()
    };
    let mut rec = Recorder::create(&path, layout(), options).expect("overwrite");
    let mut f = rec.frame();
    fill(&mut f, 0, DT);
    rec.submit(f).unwrap();
    rec.finish().unwrap();
    let r = LogReader::open(&path).unwrap();
    assert!(!r.truncated());
    assert_eq!(r.messages(topics::TF).count(), 1);
    // A missing directory is an I/O error.
    let bad = path.with_file_name("no-such-dir").join("x.mcap");
    assert!(matches!(
        Recorder::create(&bad, layout(), RecorderOptions::exact()),
        Err(CaptureError::Io { .. })
    ));
}

#[test]
fn non_blocking_mode_drops_and_counts() {
    // A writer thread slowed down by a slow byte sink, a tiny queue: ticks are dropped, counted,
    // and every written tick is intact; events are never dropped.
    struct Slow(Vec<u8>);
    impl std::io::Write for Slow {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            std::thread::sleep(std::time::Duration::from_millis(2));
            self.0.extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let options = RecorderOptions {
        queue_capacity: 2,
        block_when_full: false,
        flush_interval: 0.01,
        ..RecorderOptions::exact()
    };
    let mut rec = Recorder::from_writer(Slow(Vec::new()), layout(), options).unwrap();
    let mut accepted = 0;
    for k in 0..400 {
        let mut f = rec.frame();
        fill(&mut f, k, DT);
        if rec.submit(f).unwrap() {
            accepted += 1;
        }
        if k % 50 == 0 {
            rec.event(Event::new(
                k as f64 * DT,
                EventKind::Phase,
                format!("p{k}"),
                "",
            ))
            .unwrap();
        }
    }
    let dropped = rec.dropped();
    let stats = rec.finish().unwrap();
    assert!(dropped > 0, "the slow sink must make the queue overflow");
    assert_eq!(stats.dropped, dropped);
    assert_eq!(stats.ticks, accepted);
    assert_eq!(accepted + dropped, 400);
    // /model, 6 per tick, 8 events × 2 topics, the two scenes once (0.4 s of ticks: only at the
    // first written tick).
    assert_eq!(stats.messages, 1 + 6 * accepted + 2 * 8 + 2);
}

/// The default options: the 3D topics at 100 Hz, plot numbers with 6 significant digits, sim
/// times in full.
#[test]
fn default_rates_and_digits() {
    let write = |options: &RecorderOptions| {
        let mut w = RunWriter::from_writer(Vec::new(), layout(), options).unwrap();
        let mut f = osid_capture::TickFrame::new();
        for k in 0..N {
            f.clear();
            fill(&mut f, k, DT);
            f.t = k as f64 * DT + 1e-10; // a time stamp that 6 digits would round
            w.write_tick(&f).unwrap();
        }
        let (_, bytes) = w.finish_into_inner().unwrap();
        LogReader::from_bytes(&bytes).unwrap()
    };
    let (small, exact) = (write(&RecorderOptions::default()), write(&RecorderOptions::exact()));
    for t in [topics::TF, topics::SCENE_MARKERS] {
        let times: Vec<f64> = small.messages(t).map(|m| m.t).collect();
        assert_eq!(times.len(), N / 10, "{t}");
        for (k, s) in times.iter().enumerate() {
            assert!((s - k as f64 * 0.01).abs() < 1e-9, "{t} message {k} at {s}");
        }
        assert_eq!(exact.messages(t).count(), N, "{t}");
    }
    for t in [topics::JOINT_STATES, topics::STATE, topics::CONTROLLER, topics::CONTACTS] {
        assert_eq!(small.messages(t).count(), N, "{t}");
    }
    let (t_small, q_small) = small.series(topics::STATE, "q[7]").unwrap();
    let (t_exact, q_exact) = exact.series(topics::STATE, "q[7]").unwrap();
    assert_eq!(t_small, t_exact, "sim times are written in full");
    let mut rounded = 0;
    for (a, b) in q_small.iter().zip(&q_exact) {
        assert_eq!(*a, osid_capture::round_significant(*b, 6));
        assert!((a - b).abs() <= 5e-6 * b.abs());
        rounded += (a != b) as usize;
    }
    assert!(rounded > N / 2, "the values were rounded ({rounded} of {N})");
    let (_, t_field) = small.series(topics::STATE, "t").unwrap();
    assert_eq!(t_field[N - 1], (N - 1) as f64 * DT + 1e-10);
}

/// A mesh file's bytes travel in the log: after the log moves to another directory and the
/// mesh file is gone, `/scene/robot` still holds the model's bytes with its media type.
#[test]
fn meshes_travel_with_the_log() {
    use osid_capture::foxglove::Decode;
    let dir = std::env::temp_dir().join(format!("osid-capture-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    let mesh = dir.join("meshes").join("foot.STL");
    // A binary STL with one triangle: 80-byte header, count, normal + 3 vertices, attribute.
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&1u32.to_le_bytes());
    for v in [[0.0f32, 0.0, 1.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]] {
        for x in v {
            stl.extend_from_slice(&x.to_le_bytes());
        }
    }
    stl.extend_from_slice(&[0, 0]);
    std::fs::write(&mesh, &stl).unwrap();
    let mut lay = layout();
    for g in &mut lay.robot_geometry {
        if let osid_capture::Shape::Mesh { url, package_url, .. } = &mut g.shape {
            *url = mesh.display().to_string();
            *package_url = Some("package://toy/meshes/foot.stl".into());
        }
    }
    let write = |embed_meshes_up_to: u64, name: &str| {
        let path = dir.join(name);
        let options = RecorderOptions { embed_meshes_up_to, overwrite: true, ..RecorderOptions::default() };
        let mut w = RunWriter::create(&path, lay.clone(), &options).unwrap();
        let mut f = osid_capture::TickFrame::new();
        fill(&mut f, 0, DT);
        w.write_tick(&f).unwrap();
        w.finish().unwrap();
        path
    };
    // 134 bytes: embedded by default; not when the limit is below, or 0.
    let (with, without, over) = (write(RecorderOptions::default().embed_meshes_up_to, "run.mcap"), write(0, "bare.mcap"), write(133, "over.mcap"));
    std::fs::remove_dir_all(dir.join("meshes")).unwrap();
    let elsewhere = std::env::temp_dir().join(format!("osid-capture-mesh-moved-{}", std::process::id()));
    std::fs::create_dir_all(&elsewhere).unwrap();
    let moved = elsewhere.join("run.mcap");
    std::fs::rename(&with, &moved).unwrap();

    let models = |path: &std::path::Path| {
        let r = LogReader::open(path).unwrap();
        let m = r.messages(topics::SCENE_ROBOT).next().unwrap();
        let su = SceneUpdate::decode(m.data).unwrap();
        su.entities.into_iter().flat_map(|e| e.models).collect::<Vec<_>>()
    };
    let m = models(&moved);
    assert_eq!(m.len(), 1);
    assert_eq!(m[0].media_type, "model/stl");
    assert_eq!(m[0].url, "", "Foxglove loads a non-empty url instead of the data");
    assert_eq!(&m[0].data[..], &stl[..], "the mesh's bytes are in the log");
    for path in [&without, &over] {
        let bare = models(path);
        assert!(bare[0].data.is_empty(), "not embedded");
        assert_eq!(bare[0].url, "package://toy/meshes/foot.stl", "the package URI, not a file of this machine");
    }
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&elsewhere).unwrap();
}
