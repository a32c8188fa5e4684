//! The step detector (4.6) on synthetic feet whose steps are known: the floor plane under a
//! tilted floor, steps that lift or slide, shuffles on the spot, a foot held up, bad input.
use nalgebra::Vector3;
use osid_mocap::StepDetector;

const DT: f64 = 1.0 / 120.0;

/// A foot on the floor `z = 0.02 x + 0.01 y` (ankle 8 cm above it) that takes `steps` steps of
/// 0.4 m forward (0.5 s each, lifted 10 cm, minimum-jerk) with 0.5 s standing between, then
/// stands 1 s, then is held 20 cm up and still for 2 s.
fn walking_foot(steps: usize) -> (Vec<Vector3<f64>>, Vec<(f64, f64)>) {
    let floor = |x: f64, y: f64| 0.02 * x + 0.01 * y + 0.08;
    let (mut out, mut truth, mut x) = (vec![], vec![], 0.0);
    let push = |out: &mut Vec<Vector3<f64>>, x: f64, lift: f64| out.push(Vector3::new(x, 0.1, floor(x, 0.1) + lift));
    let n = |t: f64| (t / DT).round() as usize;
    for _ in 0..steps {
        (0..n(0.5)).for_each(|_| push(&mut out, x, 0.0));
        let t0 = out.len() as f64 * DT;
        for k in 0..n(0.5) {
            let s = k as f64 / n(0.5) as f64;
            let w = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            push(&mut out, x + 0.4 * w, 0.1 * (std::f64::consts::PI * s).sin());
        }
        truth.push((t0, out.len() as f64 * DT));
        x += 0.4;
    }
    (0..n(1.0)).for_each(|_| push(&mut out, x, 0.0));
    let t0 = out.len() as f64 * DT;
    (0..n(2.0)).for_each(|_| push(&mut out, x, 0.2));
    truth.push((t0, out.len() as f64 * DT));
    (out, truth)
}

#[test]
fn the_floor_plane_follows_a_tilted_floor_and_steps_are_found() {
    let (foot, truth) = walking_foot(4);
    let d = StepDetector::default();
    let floor = d.plane_floor(&foot);
    // Standing samples lie on the plane (within 1 mm) even with 2 s held 20 cm up.
    let err = foot.iter().zip(&floor).filter(|(p, _)| (p.z - (0.02 * p.x + 0.01 * p.y + 0.08)).abs() < 1e-12).map(|(p, f)| (p.z - f).abs()).fold(0.0, f64::max);
    assert!(err < 1e-3, "{err}");
    let steps: Vec<(f64, f64)> = d.phases(&[&foot], DT).unwrap()[0].iter().filter(|p| p.stepping).map(|p| (p.start, p.end)).collect();
    assert_eq!(steps.len(), truth.len(), "{steps:?} against {truth:?}");
    for (s, t) in steps.iter().zip(&truth) {
        // Each found within a mean filter's span of where it is (the held foot from its lift).
        assert!((s.0 - t.0).abs() < 0.15 && (s.1 - t.1).abs() < 0.15, "{s:?} against {t:?}");
    }
}

#[test]
fn a_shuffle_on_the_spot_is_not_a_step_and_a_slide_is() {
    let d = StepDetector::default();
    let n = (3.0 / DT) as usize;
    // 2 cm up and down at 2 Hz in place: motion, not a step.
    let shuffle: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(0.0, 0.0, 0.08 + 0.01 * (1.0 - (4.0 * std::f64::consts::PI * i as f64 * DT).cos()))).collect();
    assert!(d.phases(&[&shuffle], DT).unwrap()[0].iter().all(|p| !p.stepping));
    // The same foot sliding 0.3 m along the floor over 0.6 s: a step (as the thesis's sliding foot).
    let slide: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(0.3 * ((i as f64 * DT - 1.0) / 0.6).clamp(0.0, 1.0), 0.0, 0.08)).collect();
    let p = d.phases(&[&slide], DT).unwrap();
    assert_eq!(p[0].iter().filter(|p| p.stepping).count(), 1, "{p:?}");
    // With the thesis's threshold and no step sizes, the shuffle is a step.
    assert!(StepDetector::thesis().phases(&[&shuffle], DT).unwrap()[0].iter().any(|p| p.stepping));
}

#[test]
fn bad_input_is_an_error() {
    let d = StepDetector::default();
    let ok: Vec<Vector3<f64>> = vec![Vector3::zeros(); 10];
    let mut nan = ok.clone();
    nan[3].x = f64::NAN;
    assert!(d.phases(&[&nan], DT).is_err());
    assert!(d.phases(&[&ok[..2]], DT).is_err());
    assert!(d.phases(&[&ok, &ok[..5]], DT).is_err());
    assert!(d.phases(&[&ok], 0.0).is_err());
    assert!(StepDetector { min_lift: -1.0, ..d }.phases(&[&ok], DT).is_err());
    assert!(d.phases_of_points(&[&[]], DT).is_err());
}
