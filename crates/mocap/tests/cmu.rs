//! The six CMU recordings (read from `osid_mocap::data_dir()`: `$OSID_MOCAP_DIR`, default
//! `../shared/data/mocap` beside the repository) against the data folder's README, measured
//! there independently: frame counts, the head's height, and the step detection (4.6) against
//! the clips' described contacts: 05_02's one-leg balance. The detector is not yet reliable on
//! the others (02_05's planted feet and 08_07's walk read as stepping; see the crate's README).
use osid_mocap::{Bvh, Skeleton, StepPhase, WorldConvention, data_dir, detect_steps};

fn load(name: &str) -> Skeleton {
    let path = data_dir().join(format!("{name}.bvh"));
    assert!(path.exists(), "{} not found: set OSID_MOCAP_DIR to the folder of the CMU recordings", path.display());
    let mut b = Bvh::from_file(&path).unwrap();
    b.skip_frames(1); // the conversion's synthetic T-pose
    Skeleton::new(b, WorldConvention::cmu()).unwrap()
}

fn stepping(phases: &[StepPhase], min: f64) -> Vec<(f64, f64)> {
    phases.iter().filter(|p| p.stepping && p.end - p.start >= min).map(|p| (p.start, p.end)).collect()
}

#[test]
fn frame_counts_and_head_height() {
    for (name, frames) in [("05_12", 1355), ("02_05", 1855), ("05_02", 1124), ("05_04", 1200), ("08_07", 303), ("06_03", 528)] {
        let s = load(name);
        assert_eq!(s.bvh.frames(), frames - 1, "{name}");
        assert_eq!(s.bvh.joints.len(), 31);
        assert!((s.bvh.frame_time - 1.0 / 120.0).abs() < 1e-6);
        let head = s.trajectory("Head").unwrap();
        let floor = s.trajectory("LeftToeBase").unwrap().iter().chain(s.trajectory("RightToeBase").unwrap().iter()).map(|p| p.z).fold(f64::INFINITY, f64::min);
        let mut h: Vec<f64> = head.iter().map(|p| p.z - floor).collect();
        h.sort_by(f64::total_cmp);
        let median = h[h.len() / 2];
        assert!((1.15..1.5).contains(&median), "{name}: head {median:.3} m above the floor (the README: about 1.3 m)");
    }
}

#[test]
fn steps_where_the_recordings_step() {
    // 05_02: on the right foot from 6.90 to 8.82 s, the left foot lifted
    let s = load("05_02");
    let p = detect_steps(&s, &["LeftFoot", "RightFoot"]).unwrap();
    let left = stepping(&p[0], 0.2);
    assert!(left.iter().any(|&(a, b)| a < 7.1 && b > 8.6), "left foot {left:?}");
    assert!(stepping(&p[1], 0.2).iter().all(|&(a, b)| b < 6.9 || a > 8.82), "right foot {:?}", stepping(&p[1], 0.2));
}
