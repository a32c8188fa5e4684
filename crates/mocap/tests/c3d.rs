//! C3D marker files: files of known content, built byte by byte below for the three processor
//! formats (Intel, DEC, MIPS) with integer and float data, read back to their values in metres;
//! the markers made nodes with their gaps filled; malformed files as errors.
//! `tests/python/test_c3d.py` reads files written by ezc3d and by the `c3d` package, two
//! independent implementations of the format, and retargets one.
use nalgebra::Vector3;
use osid_mocap::{MarkerNodes, Markers, MocapError, NodeMap, ReadOptions, Recording, Up, WorldConvention, open};
use std::path::PathBuf;

const RATE: f32 = 100.0;

/// Marker `m` at frame `f` (mm): every marker moves along x, y and z at its own rate.
fn position(f: usize, m: usize) -> [f32; 3] {
    [100.0 * m as f32 + 2.0 * f as f32, -50.0 * m as f32 + f as f32, 1000.0 + 10.0 * m as f32 - 0.5 * f as f32]
}

#[derive(Clone, Copy, PartialEq)]
enum Proc {
    Intel,
    Dec,
    Mips,
}

/// The bytes of a C3D file as the format describes it (header block, one parameter block,
/// the point data from block 3): markers `labels` over `frames` frames at `position`, the
/// frames of `missing` with a residual word of −1; integer data at scale 0.1 or float data.
fn build(labels: &[&str], frames: usize, missing: &[(usize, usize)], integer: bool, units: &str, pr: Proc) -> Vec<u8> {
    let i16b = |v: i16| if pr == Proc::Mips { v.to_be_bytes() } else { v.to_le_bytes() };
    let f32b = |v: f32| match pr {
        Proc::Intel => v.to_le_bytes(),
        Proc::Mips => v.to_be_bytes(),
        Proc::Dec => {
            let b = (v * 4.0).to_le_bytes();
            [b[2], b[3], b[0], b[1]]
        }
    };
    let scale: f32 = if integer { 0.1 } else { -1.0 };
    let mut h = vec![0u8; 512];
    h[0] = 2;
    h[1] = 0x50;
    let mut put = |h: &mut Vec<u8>, w: usize, b: &[u8]| h[2 * w..2 * w + b.len()].copy_from_slice(b);
    put(&mut h, 1, &i16b(labels.len() as i16));
    put(&mut h, 3, &i16b(1));
    put(&mut h, 4, &i16b(frames as i16));
    put(&mut h, 6, &f32b(scale));
    put(&mut h, 8, &i16b(3));
    put(&mut h, 10, &f32b(RATE));
    // Parameters: the POINT group (id 1) and its records.
    let mut p = vec![1u8, 0x50, 1, match pr { Proc::Intel => 84, Proc::Dec => 85, Proc::Mips => 86 }];
    let mut record = |name: &str, gid: i8, body: Vec<u8>| {
        p.push(name.len() as u8);
        p.push(gid as u8);
        p.extend(name.as_bytes());
        p.extend(i16b(body.len() as i16 + 2));
        p.extend(body);
    };
    record("POINT", -1, vec![0]);
    let param = |kind: i8, dims: &[u8], data: Vec<u8>| {
        let mut b = vec![kind as u8, dims.len() as u8];
        b.extend(dims);
        b.extend(data);
        b.push(0);
        b
    };
    record("USED", 1, param(2, &[], i16b(labels.len() as i16).to_vec()));
    record("SCALE", 1, param(4, &[], f32b(scale).to_vec()));
    record("RATE", 1, param(4, &[], f32b(RATE).to_vec()));
    record("DATA_START", 1, param(2, &[], i16b(3).to_vec()));
    record("FRAMES", 1, param(2, &[], i16b(frames as i16).to_vec()));
    let width = labels.iter().map(|l| l.len()).max().unwrap_or(1).max(4);
    let mut names = vec![];
    for l in labels {
        names.extend(format!("{l:<width$}").bytes());
    }
    record("LABELS", 1, param(-1, &[width as u8, labels.len() as u8], names));
    record("UNITS", 1, param(-1, &[units.len() as u8], units.as_bytes().to_vec()));
    p.extend([0, 0]);
    p.resize(512, 0);
    h.extend(p);
    for f in 0..frames {
        for m in 0..labels.len() {
            let res: f32 = if missing.contains(&(f, m)) { -1.0 } else { 2.0 };
            let [x, y, z] = position(f, m);
            for v in [x, y, z] {
                if integer {
                    h.extend(i16b((v / scale).round() as i16));
                } else {
                    h.extend(f32b(v));
                }
            }
            if integer {
                h.extend(i16b(res as i16));
            } else {
                h.extend(f32b(res));
            }
        }
    }
    h
}

fn write(name: &str, labels: &[&str], frames: usize, missing: &[(usize, usize)], integer: bool, units: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("osid-c3d-{}-{name}.c3d", std::process::id()));
    std::fs::write(&path, build(labels, frames, missing, integer, units, Proc::Intel)).unwrap();
    path
}

fn mm(p: [f32; 3]) -> Vector3<f64> {
    Vector3::new(p[0] as f64, p[1] as f64, p[2] as f64) * 1e-3
}

#[test]
fn a_float_file_reads_back_in_metres_with_its_unseen_markers() {
    let path = write("float", &["LANK", "LTOE", "LKNE"], 50, &[(7, 1)], false, "mm");
    let m = Markers::from_file(&path).unwrap();
    assert_eq!(m.labels, ["LANK", "LTOE", "LKNE"]);
    assert!((m.frame_time - 0.01).abs() < 1e-12);
    assert_eq!(m.frames.len(), 50);
    for (f, frame) in m.frames.iter().enumerate() {
        for (k, p) in frame.iter().enumerate() {
            if (f, k) == (7, 1) {
                assert_eq!(*p, None);
            } else {
                assert!((p.unwrap() - mm(position(f, k))).norm() < 1e-9, "frame {f} marker {k}");
            }
        }
    }
}

#[test]
fn the_dec_and_mips_formats_read_back_as_intel_does() {
    for integer in [false, true] {
        let intel = Markers::from_bytes(&build(&["A", "B"], 12, &[(3, 1)], integer, "mm", Proc::Intel)).unwrap();
        for pr in [Proc::Dec, Proc::Mips] {
            assert_eq!(Markers::from_bytes(&build(&["A", "B"], 12, &[(3, 1)], integer, "mm", pr)).unwrap(), intel);
        }
        assert_eq!(intel.frames[3][1], None);
        assert!((intel.frames[11][0].unwrap() - mm(position(11, 0))).amax() <= 0.05e-3 + 1e-9);
    }
}

#[test]
fn an_integer_file_reads_back_within_its_scale_and_units_other_than_mm_are_honoured() {
    let path = write("int", &["A", "B"], 20, &[], true, "mm");
    let m = Markers::from_file(&path).unwrap();
    for (f, frame) in m.frames.iter().enumerate() {
        for (k, p) in frame.iter().enumerate() {
            // int16 × scale 0.1 mm: within half a step.
            assert!((p.unwrap() - mm(position(f, k))).amax() <= 0.05e-3 + 1e-9, "frame {f} marker {k}");
        }
    }
    let m = Markers::from_file(write("metres", &["A"], 3, &[], false, "m")).unwrap();
    assert!((m.frames[2][0].unwrap() - mm(position(2, 0)) * 1e3).norm() < 1e-9);
    let e = Markers::from_file(write("inches", &["A"], 3, &[], false, "in")).unwrap_err();
    assert!(e.to_string().contains("POINT:UNITS \"in\""), "{e}");
}

#[test]
fn nodes_are_means_of_their_markers_and_gaps_are_filled_linearly_or_held_at_the_ends() {
    let missing = [(10, 0), (11, 0), (12, 0), (0, 1), (1, 1), (29, 1)];
    let m = Markers::from_file(write("nodes", &["LKNE", "LKNM"], 30, &missing, false, "mm")).unwrap();
    let map = NodeMap { nodes: vec![("LeftLeg".into(), vec!["LKNE".into(), "LKNM".into()]), ("LKNE".into(), vec!["LKNE".into()])], bones: vec![("LKNE".into(), "LeftLeg".into())] };
    let n = MarkerNodes::new(&m, &map, WorldConvention::identity(), 0.05).unwrap();
    assert_eq!(n.filled, [3, 3]);
    assert_eq!(n.bones(), [(1, 0)]);
    let knee = n.node_index("LeftLeg").unwrap();
    let lkne = n.node_index("LKNE").unwrap();
    // LKNE moves linearly: its filled frames 10..=12 are exactly on the line.
    for f in 0..30 {
        let p = n.pose(f).unwrap();
        assert!((p.joints[lkne].translation.vector - mm(position(f, 0))).norm() < 1e-9, "frame {f}");
        // LKNM: held at 2 (its first seen frame) over frames 0 and 1, at 28 over 29.
        let held = match f {
            0 | 1 => 2,
            29 => 28,
            _ => f,
        };
        let mean = (mm(position(f, 0)) + mm(position(held, 1))) / 2.0;
        assert!((p.joints[knee].translation.vector - mean).norm() < 1e-9, "frame {f}");
    }
    // A gap longer than max_gap (0.02 s = 2 frames) names the node, the marker and the frames.
    let e = MarkerNodes::new(&m, &map, WorldConvention::identity(), 0.02).unwrap_err();
    assert_eq!(e, MocapError::Gap { node: "LeftLeg".into(), marker: "LKNE".into(), first: 10, last: 12, max: 2 });
    // y up: world z is file y.
    let y = MarkerNodes::new(&m, &map, WorldConvention::y_up(), 0.05).unwrap();
    let (pz, py) = (n.pose(5).unwrap().joints[lkne].translation.vector, y.pose(5).unwrap().joints[lkne].translation.vector);
    assert_eq!((py.x, py.y, py.z), (pz.z, pz.x, pz.y));
}

#[test]
fn the_leg_length_of_marker_nodes_is_the_median_distance() {
    let m = Markers::from_file(write("leg", &["A", "B"], 31, &[], false, "mm")).unwrap();
    let n = MarkerNodes::new(&m, &NodeMap::same_names(&["A", "B"]), WorldConvention::identity(), 0.0).unwrap();
    // A and B keep a constant distance: 100, −50, 10 mm.
    let d = Vector3::<f64>::new(0.1, -0.05, 0.01).norm();
    let l: f64 = n.segment_length(0, 1).unwrap();
    assert!((l - d).abs() < 1e-9, "{l} against {d}");
}

#[test]
fn open_reads_a_c3d_by_its_extension_and_unknown_markers_are_named() {
    let path = write("open", &["LANK", "LTOE"], 10, &[], false, "mm");
    let r = open(&path, &ReadOptions::default()).unwrap();
    assert_eq!((r.frames(), r.node_index("LTOE").unwrap()), (10, 1));
    assert!((r.frame_time() - 0.01).abs() < 1e-12);
    let map = NodeMap { nodes: vec![("LeftFoot".into(), vec!["LANK".into(), "LHEE".into()])], bones: vec![] };
    let e = open(&path, &ReadOptions { nodes: Some(map), up: Up::Z, max_gap: 0.1, ..Default::default() }).err().unwrap();
    assert_eq!(e, MocapError::UnknownMarker("LHEE".into()));
    let r = open(&path, &ReadOptions::default()).unwrap();
    assert!(matches!(r.node_index("Hips"), Err(MocapError::UnknownJoint(_))));
    // Markers named after CMU joints are drawn with the CMU bones, to the nearest node present.
    let cmu = write("cmu", &["Hips", "LeftUpLeg", "LeftLeg", "LANK", "Spine1", "LeftArm"], 5, &[], false, "mm");
    let r = open(&cmu, &ReadOptions::default()).unwrap();
    assert_eq!(r.bones(), [(1, 0), (2, 1), (4, 0), (5, 4)]);
}

#[test]
fn truncated_corrupt_and_missing_files_are_errors_not_panics() {
    let path = write("whole", &["A", "B", "C"], 40, &[], false, "mm");
    let bytes = std::fs::read(&path).unwrap();
    let cuts = [0, 1, 100, 511, 512, 600, 1023, 1024, 1500, bytes.len() - 17, bytes.len() - 1];
    for cut in cuts {
        assert!(matches!(Markers::from_bytes(&bytes[..cut]), Err(MocapError::C3d(_))), "cut at {cut} of {}", bytes.len());
    }
    // Every byte corrupted in turn, three ways: an error or a file, never a panic.
    for i in 0..bytes.len() {
        for flip in [0xFF, 0x80, 0x01] {
            let mut b = bytes.clone();
            b[i] ^= flip;
            if let Ok(m) = Markers::from_bytes(&b) {
                assert!(m.frames.iter().all(|f| f.len() == m.labels.len()));
            }
        }
    }
    let text = std::env::temp_dir().join(format!("osid-c3d-{}-text.c3d", std::process::id()));
    std::fs::write(&text, "HIERARCHY\nROOT Hips\n").unwrap();
    let e = Markers::from_file(&text).unwrap_err();
    assert!(matches!(&e, MocapError::C3d(m) if m.contains("text.c3d")), "{e}");
    assert!(matches!(Markers::from_file("/nonexistent/x.c3d"), Err(MocapError::Io { .. })));
}
