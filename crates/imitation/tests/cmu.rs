//! The geometric retargeting of the six CMU recordings onto hrp2c (every 4th frame, 30 fps):
//! the error per body stays within stated bounds, the joint bounds are never crossed, and the
//! robot follows the motion (its hand rises in 02_05's overhead strikes). Bad calibrations are
//! typed errors naming the node or frame.
use osid_imitation::*;
use osid_mocap::{Bvh, Skeleton, WorldConvention};
use osid_rbd::{Model, UrdfOptions};
use std::sync::Arc;

fn hrp2c() -> Arc<Model> {
    let repo = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![repo.join("robots")], ..Default::default() };
    Arc::new(Model::from_urdf_file(repo.join("robots/hrp2c/hrp2c.urdf"), &opts).unwrap())
}

fn clip(name: &str) -> Skeleton {
    let path = osid_mocap::data_dir().join(format!("{name}.bvh"));
    let bvh = Bvh::from_file(&path).unwrap_or_else(|e| panic!("{e} (set {} to the recordings' folder)", osid_mocap::DATA_DIR_VAR));
    Skeleton::new(bvh, WorldConvention::cmu()).unwrap()
}

fn run(m: &Arc<Model>, s: &Skeleton) -> Retargeted {
    let q0 = standing(m, "r_sole").unwrap();
    let calib = Calibration::new(s, m, hrp2c_cmu_links(), 1, &q0).unwrap();
    retarget(s, m, &calib, &q0, &RetargetOptions { stride: 4, ..Default::default() }).unwrap()
}

fn body<'a>(r: &'a Retargeted, node: &str) -> &'a BodyError {
    r.bodies.iter().find(|b| b.node == node).unwrap()
}

#[test]
fn six_recordings_within_the_error_bounds_and_the_joint_bounds() {
    let m = hrp2c();
    for name in ["05_12", "02_05", "05_02", "05_04", "08_07", "06_03"] {
        let s = clip(name);
        let r = run(&m, &s);
        assert_eq!(r.q.len(), (s.bvh.frames() - 1).div_ceil(4), "{name}");
        // The joint bounds, at every frame (the mode keeps a 1e-9 rad margin for rounding).
        for (k, q) in r.q.iter().enumerate() {
            for j in 2..m.njoints {
                let iq = m.idx_q[j];
                let (lo, hi) = (m.lower_position_limit[iq], m.upper_position_limit[iq]);
                assert!(q[iq] >= lo && q[iq] <= hi, "{name} frame {k}: joint {} at {} outside [{lo}, {hi}]", m.names[j], q[iq]);
            }
        }
        for b in &r.bodies {
            eprintln!("{name} {:<13} pos rms {:?} max {:?}  angle rms {:?} max {:?}", b.node, b.position_rms, b.position_max, b.angle_rms, b.angle_max);
            // Measured (see README): position RMS 0.01–0.23 m, the largest the lifted, pointed
            // left foot of 05_02; maxima up to 0.43 m.
            if let (Some(rms), Some(max)) = (b.position_rms, b.position_max) {
                assert!(rms < 0.25 && max < 0.5, "{name} {}: position rms {rms:.3} max {max:.3}", b.node);
            }
            if let Some(rms) = b.angle_rms {
                assert!(rms < 1.2, "{name} {}: angle rms {rms:.3}", b.node);
            }
        }
        // The wrists are what imitation is about: within 7 cm RMS in every recording.
        for hand in ["LeftHand", "RightHand"] {
            let rms = body(&r, hand).position_rms.unwrap();
            assert!(rms < 0.07, "{name} {hand}: {rms:.3} m RMS");
        }
    }
}

#[test]
fn the_robot_follows_the_overhead_strikes() {
    let m = hrp2c();
    let s = clip("02_05");
    let r = run(&m, &s);
    // Planted feet: the ankles' error stays small.
    for foot in ["LeftFoot", "RightFoot"] {
        assert!(body(&r, foot).position_rms.unwrap() < 0.07, "{foot}");
    }
    let f = m.frame_id("RARM_JOINT5").unwrap();
    let mut d = m.create_data();
    let z: Vec<f64> = r
        .q
        .iter()
        .map(|q| {
            osid_rbd::forward_kinematics(&m, &mut d, q).unwrap();
            osid_rbd::frame_placement(&m, &d, f).translation.z
        })
        .collect();
    let (lo, hi) = z.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    eprintln!("02_05 right wrist height {lo:.3}..{hi:.3} m");
    assert!(hi - lo > 0.4, "the right wrist moved only {:.3} m up and down", hi - lo);
}

#[test]
fn unknown_nodes_and_frames_are_named() {
    let m = hrp2c();
    let s = clip("08_07");
    let q0 = standing(&m, "r_sole").unwrap();
    let mut links = hrp2c_cmu_links();
    links.push(Link::position("LeftPinky", "l_wrist"));
    match Calibration::new(&s, &m, links, 1, &q0) {
        Err(ImitationError::UnknownNode { node, .. }) => assert_eq!(node, "LeftPinky"),
        other => panic!("expected an unknown node, got {other:?}"),
    }
    let links = vec![Link::pose("LeftFoot", "l_sole", Orientation::Heading { from: "LeftFoot".into(), to: "LeftToe".into() }, 0.5)];
    let e = Calibration::new(&s, &m, links, 1, &q0).unwrap_err();
    assert!(e.to_string().contains("\"LeftToe\""), "{e}");
    let e = Calibration::new(&s, &m, vec![Link::position("LeftHand", "l_hand")], 1, &q0).unwrap_err();
    assert_eq!(e, ImitationError::UnknownFrame { link: "LeftHand -> l_hand".into(), frame: "l_hand".into() });
    assert!(matches!(Calibration::new(&s, &m, vec![Link::position("LeftHand", "l_wrist")], 100_000, &q0), Err(ImitationError::Mocap(_))));
    let bad_weight = vec![Link::pose("LeftFoot", "l_sole", Orientation::None, 0.0)];
    assert!(matches!(Calibration::new(&s, &m, bad_weight, 1, &q0), Err(ImitationError::Invalid(_))));
}
