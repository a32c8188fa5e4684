//! Cost of logging an hrp2c-sized tick (35 joints, 40 links, 4 contacts × 4 points, 8 tasks):
//!
//! - `control_path`: what the control thread pays per tick: `frame()` + fill + `submit()` (the
//!   queue never full: batches of 256 ticks, the writer drains between batches, untimed);
//! - `writer/<compression>`: what the writer thread pays per tick: `RunWriter::write_tick`
//!   (JSON + protobuf encoding, compression, writing to `io::sink()`), synchronously.
//!
//! `cargo bench -p osid-capture --bench log_overhead`

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use osid_capture::{
    Compression, Geometry, JointLimits, Pose, Recorder, RecorderOptions, RunLayout, RunWriter,
    Shape, TickFrame,
};

const NJ: usize = 35;
const NL: usize = 40;
const DT: f64 = 1e-3;
const TASKS: [&str; 8] = [
    "com",
    "base_orientation",
    "l_hand",
    "r_hand",
    "gaze",
    "posture",
    "joint_limits",
    "torque",
];
const CONTACTS: [&str; 4] = ["l_sole", "r_sole", "l_hand", "r_hand"];

fn layout() -> RunLayout {
    let links: Vec<String> = (0..NL).map(|i| format!("link_{i:02}")).collect();
    RunLayout {
        robot: "hrp2c".into(),
        scene: "armchair".into(),
        nq: NJ + 7,
        nv: NJ + 6,
        mass: 58.0,
        dt: DT,
        joints: (0..NJ)
            .map(|i| JointLimits {
                name: format!("joint_{i:02}"),
                lower: -2.0,
                upper: 2.0,
                velocity: 6.0,
                effort: 100.0,
            })
            .collect(),
        robot_geometry: links
            .iter()
            .map(|l| Geometry {
                frame: l.clone(),
                name: l.clone(),
                shape: Shape::Mesh {
                    url: format!("/robots/hrp2c/meshes/{l}.stl"),
                    package_url: None,
                    scale: [1.0; 3],
                },
                pose: Pose::IDENTITY,
                color: [0.7, 0.7, 0.7, 1.0],
            })
            .collect(),
        links,
        contact_frames: CONTACTS.iter().map(|s| s.to_string()).collect(),
        environment: vec![Geometry {
            frame: "world".into(),
            name: "ground".into(),
            shape: Shape::Plane { half_extent: 5.0 },
            pose: Pose::IDENTITY,
            color: [0.3, 0.3, 0.3, 1.0],
        }],
        force_scale: 1.0 / 500.0,
        extra: serde_json::Value::Null,
    }
}

/// Fills an hrp2c-sized frame for tick `k` (values vary with `k`) with the allocation-free
/// helpers.
fn fill(f: &mut TickFrame, k: usize) {
    let s = (k as f64 * 1e-3).sin();
    f.t = k as f64 * DT;
    f.q.extend_from_slice(&[0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 1.0]);
    f.v.extend_from_slice(&[0.0; 6]);
    for j in 0..NJ {
        let x = 0.01 * j as f64 + 0.1 * s;
        f.q.push(x);
        f.v.push(0.1 * s);
        f.joint_position.push(x);
        f.joint_velocity.push(0.1 * s);
        f.joint_effort.push(10.0 * s + j as f64);
    }
    for l in 0..NL {
        f.link_poses.push(Pose::new(
            [0.01 * l as f64, 0.1 * s, 0.6 + 0.01 * l as f64],
            [0.0, 0.0, 0.1 * s, (1.0 - 0.01 * s * s).sqrt()],
        ));
    }
    f.base_height = 0.6;
    f.com = [0.01 * s, 0.0, 0.7];
    f.com_vel = [0.01, 0.0, 0.0];
    f.cp = [0.012 * s, 0.0, 0.0];
    f.zmp = Some([0.011 * s, 0.0, 0.0]);
    for (i, name) in CONTACTS.iter().enumerate() {
        let c = f.push_contact(name);
        let x0 = i as f64 * 0.3;
        for (dx, dy) in [(0.1, 0.05), (-0.1, 0.05), (-0.1, -0.05), (0.1, -0.05)] {
            c.points.push([x0 + dx, dy, 0.0]);
            c.forces.push([1.0 * s, 0.0, 70.0 + 5.0 * s]);
            c.normal_forces.push(70.0 + 5.0 * s);
        }
        c.force = [4.0 * s, 0.0, 280.0 + 20.0 * s];
        c.moment = [0.0, 0.5 * s, 0.0];
        c.cap = None;
    }
    for (i, name) in CONTACTS.iter().enumerate().take(2) {
        for p in 0..4 {
            f.push_sim_contact(
                name,
                [i as f64 * 0.3 + 0.05 * p as f64, 0.0, 0.0],
                [0.0, 0.0, 1.0],
                [0.0, 0.0, 70.0 + s],
            );
        }
    }
    for (i, name) in TASKS.iter().enumerate() {
        let e = [1e-3 * s, 2e-3 * s, 3e-3 * s, 0.0, 0.0, 1e-4 * i as f64];
        f.push_task(name, (i / 2) as i32, &e, 1e-6, 6);
    }
    for level in 0..4 {
        f.push_level(
            level,
            1e-6,
            &TASKS[2 * level as usize..2 * level as usize + 2],
        );
    }
    f.set_status("optimal");
    f.iterations = 12;
    f.n_variables = 107;
    f.active_inequalities = 9;
    f.contact_slack = 1e-12;
    f.timings.rbd_us = 15.0 + s;
    f.timings.formulation_us = 30.0;
    f.timings.solve_us = 60.0;
    f.timings.total_us = 105.0 + s;
}

fn control_path(c: &mut Criterion) {
    let options = RecorderOptions {
        queue_capacity: 1024,
        ..Default::default()
    };
    let mut rec = Recorder::from_writer(std::io::sink(), layout(), options).unwrap();
    let mut k = 0usize;
    // Warm the pool up.
    for _ in 0..2048 {
        let mut f = rec.frame();
        fill(&mut f, k);
        rec.submit(f).unwrap();
        k += 1;
    }
    let drain = |rec: &Recorder, k: usize| {
        let last = (k - 1) as f64 * DT - 1e-9;
        while rec.written_until().is_none_or(|w| w < last) {
            std::thread::sleep(Duration::from_micros(200));
        }
    };
    drain(&rec, k);
    c.bench_function("control_path/frame+fill+submit", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let batch = left.min(256);
                let t0 = Instant::now();
                for _ in 0..batch {
                    let mut f = rec.frame();
                    fill(&mut f, k);
                    black_box(rec.submit(f).unwrap());
                    k += 1;
                }
                total += t0.elapsed();
                left -= batch;
                drain(&rec, k);
            }
            total
        })
    });
    // frame() + submit() of an empty frame (only t set): the queue's own cost.
    c.bench_function("control_path/frame+submit_empty", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let batch = left.min(256);
                let t0 = Instant::now();
                for _ in 0..batch {
                    let mut f = rec.frame();
                    f.t = k as f64 * DT;
                    black_box(rec.submit(f).unwrap());
                    k += 1;
                }
                total += t0.elapsed();
                left -= batch;
                drain(&rec, k);
            }
            total
        })
    });
    // The fill alone (hot cache), to separate it from frame() + submit().
    let mut f = TickFrame::new();
    fill(&mut f, 0);
    c.bench_function("control_path/fill_only", |b| {
        b.iter(|| {
            f.clear();
            fill(&mut f, black_box(7));
        })
    });
    let stats = rec.finish().unwrap();
    assert_eq!(stats.dropped, 0);
}

fn writer(c: &mut Criterion) {
    let frames: Vec<TickFrame> = (0..64)
        .map(|k| {
            let mut f = TickFrame::new();
            fill(&mut f, k * 17);
            f
        })
        .collect();
    for (name, compression) in [
        ("zstd", Compression::Zstd),
        ("lz4", Compression::Lz4),
        ("none", Compression::None),
    ] {
        let options = RecorderOptions {
            compression,
            ..Default::default()
        };
        let mut w = RunWriter::from_writer(std::io::sink(), layout(), &options).unwrap();
        let mut k = 0usize;
        let mut frames = frames.clone();
        c.bench_function(&format!("writer/{name}/write_tick"), |b| {
            b.iter(|| {
                let f = &mut frames[k % 64];
                f.t = k as f64 * DT;
                w.write_tick(f).unwrap();
                k += 1;
            })
        });
        let stats = w.finish().unwrap();
        eprintln!(
            "writer/{name}: {} ticks, {:.0} bytes per tick in the file",
            stats.ticks,
            stats.bytes as f64 / stats.ticks.max(1) as f64
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
    targets = control_path, writer
}
criterion_main!(benches);
