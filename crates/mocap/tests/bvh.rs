//! The BVH reader and the skeleton's forward kinematics on a small hand-written file (every
//! number checked by hand), and malformed files as errors naming their line.
use nalgebra::Vector3;
use osid_mocap::{Bvh, Channel, MocapError, Skeleton, WorldConvention};

const TWO_LINKS: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation
  JOINT Knee
  {
    OFFSET 0 -2 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 0 -3 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.01
1 5 0  0 0 0  0 0 0
1 5 0  90 0 0  0 0 90
";

fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
    (a - b).norm() < 1e-12
}

#[test]
fn parses_hierarchy_channels_and_frames() {
    let b = Bvh::parse(TWO_LINKS).unwrap();
    assert_eq!(b.joints.len(), 2);
    assert_eq!(b.joints[1].parent, Some(0));
    assert_eq!(b.joints[0].channels[3], Channel::Zrotation);
    assert_eq!(b.joints[1].first_channel, 6);
    assert_eq!((b.frames(), b.channels(), b.frame_time), (2, 9, 0.01));
    assert_eq!(b.joints[1].end_site, Some(Vector3::new(0.0, -3.0, 0.0)));
}

#[test]
fn forward_kinematics_by_hand() {
    let s = Skeleton::new(Bvh::parse(TWO_LINKS).unwrap(), WorldConvention::identity()).unwrap();
    let p0 = s.pose(0).unwrap();
    assert!(close(p0.joints[1].translation.vector, Vector3::new(1.0, 3.0, 0.0)));
    assert!(close(p0.end_sites[1].unwrap(), Vector3::new(1.0, 0.0, 0.0)));
    // frame 1: the hips turn 90° about z, so the knee's offset (0, −2, 0) becomes (2, 0, 0); the
    // knee turns 90° about x, so the end site's (0, −3, 0) becomes (0, 0, −3) in the hips' frame
    // before the hips' turn, which leaves z alone
    let p1 = s.pose(1).unwrap();
    assert!(close(p1.joints[1].translation.vector, Vector3::new(3.0, 5.0, 0.0)), "{:?}", p1.joints[1].translation);
    assert!(close(p1.end_sites[1].unwrap(), Vector3::new(3.0, 5.0, -3.0)), "{:?}", p1.end_sites[1]);
}

#[test]
fn the_cmu_convention_puts_y_up_on_z_in_metres() {
    let s = Skeleton::new(Bvh::parse(TWO_LINKS).unwrap(), WorldConvention::cmu()).unwrap();
    let p0 = s.pose(0).unwrap();
    let k = 2.54 / 45.0;
    assert!(close(p0.joints[1].translation.vector, Vector3::new(0.0, k, 3.0 * k)));
}

#[test]
fn malformed_files_name_their_line() {
    let cases = [
        (TWO_LINKS.replace("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"), 9, "unknown channel `Wrotation`"),
        (TWO_LINKS.replace("OFFSET 0 -2 0", "OFFSET 0 nan 0"), 8, "expected a finite number"),
        (TWO_LINKS.replace("Frames: 2", "Frames: 3"), 20, "the file ends"),
        (TWO_LINKS.replace("Frame Time: 0.01", "Frame Time: 0"), 18, "must be positive"),
        (TWO_LINKS.replace("  }\n}\nMOTION", "  }\nMOTION"), 15, "expected JOINT, End Site or `}`"),
        (TWO_LINKS.replace("1 5 0  90 0 0  0 0 90", "1 5 0  90 0 0  0 0 90 7"), 20, "values after the 2 frames"),
        ("HIERARCHY\nJOINT x".to_string(), 2, "expected `ROOT`"),
    ];
    for (text, line, message) in cases {
        match Bvh::parse(&text) {
            Err(MocapError::Parse { line: l, message: m }) => {
                assert_eq!(l, line, "{m}");
                assert!(m.contains(message), "{m}");
            }
            other => panic!("expected a parse error for {message:?}, got {other:?}"),
        }
    }
    let b = Bvh::parse(TWO_LINKS).unwrap();
    assert_eq!(b.frame(2), Err(MocapError::FrameOutOfRange { frame: 2, frames: 2 }));
    assert_eq!(b.joint_index("Elbow"), Err(MocapError::UnknownJoint("Elbow".into())));
    assert!(matches!(Bvh::from_file("/nonexistent.bvh"), Err(MocapError::Io { .. })));
}
