//! The six CMU recordings (read from `osid_mocap::data_dir()`: `$OSID_MOCAP_DIR`, default
//! `../shared/data/mocap` beside the repository) against the data folder's README, measured
//! there independently: frame counts, the head's height, and the step detection (4.6) against
//! the clips' described contacts: 02_05's planted feet, the two walks' steps, 05_02's and
//! 05_04's one-leg stances, 05_12's slide.
use osid_mocap::{Bvh, Skeleton, StepPhase, WorldConvention, data_dir, detect_steps};

/// Each foot: its ankle (the footprint) and its toe.
const FEET: &[&[&str]] = &[&["LeftFoot", "LeftToeBase"], &["RightFoot", "RightToeBase"]];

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
    let steps = |name: &str| {
        let p = detect_steps(&load(name), FEET).unwrap();
        [stepping(&p[0], 0.0), stepping(&p[1], 0.0)]
    };
    // 02_05: the feet stay planted through the punches (neither rises more than about 4 cm).
    let p = steps("02_05");
    assert!(p[0].is_empty() && p[1].is_empty(), "02_05 {p:?}");
    // 08_07: 4 steps in 2.5 s, the feet in turn; 06_03: about 7 steps in 4.4 s.
    let p = steps("08_07");
    assert!(p[0].len() == 2 && p[1].len() == 2, "08_07 {p:?}");
    let mut all: Vec<(f64, f64)> = p.concat();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(all.windows(2).all(|w| w[1].0 > w[0].0 + 0.3), "08_07 steps overlap: {all:?}");
    let n = steps("06_03").iter().map(|f| f.len()).sum::<usize>();
    assert!((7..=9).contains(&n), "06_03: {n} steps");
    // 05_02: on the right foot from 6.90 to 8.82 s, the left foot lifted.
    let p = steps("05_02");
    assert!(p[0].iter().any(|&(a, b)| a < 7.1 && b > 8.6), "05_02 left foot {:?}", p[0]);
    assert!(p[1].iter().all(|&(a, b)| b < 6.9 || a > 8.82), "05_02 right foot {:?}", p[1]);
    // 05_04: the turning step (4.5–7 s) moves both feet; on the right foot from 7.92 to 9.09 s.
    let p = steps("05_04");
    assert!(p.iter().all(|f| f.iter().any(|&(a, b)| a < 7.0 && b > 4.5)), "05_04 {p:?}");
    assert!(p[0].iter().any(|&(a, b)| a < 8.0 && b > 9.0), "05_04 left foot {:?}", p[0]);
    assert!(p[1].iter().all(|&(a, b)| b < 7.92 || a > 9.09), "05_04 right foot {:?}", p[1]);
    // 05_12: the left foot slides out to the pointe tendue from about 1.2 s.
    let p = steps("05_12");
    assert!(p[0].iter().any(|&(a, b)| a < 1.4 && b > 1.8), "05_12 left foot {:?}", p[0]);
}

#[test]
fn the_thesis_s_threshold_reads_planted_and_standing_feet_as_stepping() {
    // (4.6) as printed (threshold 0.1, every moving phase a step), the same feet and floors:
    // 02_05's planted feet step, and 08_07's stance feet never stand for a whole stance.
    use osid_mocap::StepDetector;
    let phases = |name: &str| {
        let s = load(name);
        let t: Vec<Vec<_>> = FEET.iter().map(|f| f.iter().map(|n| s.trajectory(n).unwrap()).collect()).collect();
        let p: Vec<Vec<&[_]>> = t.iter().map(|f| f.iter().map(|x| x.as_slice()).collect()).collect();
        let feet: Vec<&[&[_]]> = p.iter().map(|x| x.as_slice()).collect();
        StepDetector::thesis().phases_of_points(&feet, s.bvh.frame_time).unwrap()
    };
    let p = phases("02_05");
    let moving: f64 = p.iter().flatten().filter(|x| x.stepping).map(|x| x.end - x.start).sum();
    assert!(moving > 5.0, "02_05: {moving} s of stepping");
    let p = phases("08_07");
    let longest = p.iter().flatten().filter(|x| !x.stepping).map(|x| x.end - x.start).fold(0.0, f64::max);
    assert!(longest < 0.3, "08_07: a stance of {longest} s");
}

