//! Dynamic retargeting (thesis §4.2) in the native simulator, torque control, judged on the
//! plant (its sensed contacts, the base height, the joints):
//!
//! * CMU 02_05's overhead strikes (clip 1–5 s), tracked by the stack with both feet as contacts,
//!   stay up, both soles loaded on every tick, forces unilateral, the joint limits respected;
//! * the same `q*(t)` replayed by a stiff joint servo alone falls, once its legs have lifted a
//!   foot: the geometric retargeting's soles slide and sink relative to each other;
//! * an edit, the right hand's task following `q*(t)`'s wrist, improves that wrist's tracking
//!   against the posture alone, and the frequency analysis (Fig. 4.16) finds the oscillation the
//!   posture alone lost and that the edit restores it;
//! * another edit, a target point, takes the left hand there and back to the recording.
mod common;
use common::*;
use osid_scenario::{RunSummary, Scenario, Session, SessionOptions};

const IMITATE: &str = "scenarios/imitate_02_05.toml";
const REPLAY: &str = "scenarios/replay_02_05.toml";

fn tracked(s: &RunSummary, frame: &str) -> (f64, f64) {
    let t = s.imitation.as_ref().unwrap().tracked.iter().find(|t| t.frame == frame).unwrap();
    (t.rms, t.max)
}

/// Runs scenario text (paths relative to the repository root), noting when each sole first
/// carries less than 1 N in the plant.
fn run_watching_soles(text: &str) -> (RunSummary, Vec<(&'static str, f64)>) {
    let mut s = Session::new(parse(text).unwrap(), SessionOptions::default()).unwrap();
    let mut lifted = vec![];
    while s.step().unwrap() {
        let m = s.model().clone();
        let sensed = s.plant().contacts().unwrap_or(&[]);
        for f in ["l_sole", "r_sole"] {
            let j = m.frames[m.frame_id(f).unwrap()].parent_joint;
            let fz: f64 = sensed.iter().filter(|c| c.joint == j).map(|c| c.force.z).sum();
            if fz < 1.0 && !lifted.iter().any(|(n, _)| *n == f) {
                lifted.push((f, s.time()));
            }
        }
    }
    (s.finish().unwrap(), lifted)
}

fn text_of(file: &str) -> String {
    std::fs::read_to_string(root().join(file)).unwrap().replace("\"../", "\"")
}

#[test]
fn the_dynamic_retargeting_of_02_05_stays_up() {
    let s = run_file(IMITATE);
    let im = s.imitation.as_ref().unwrap();
    eprintln!("{} retargeted frames; tracked {:?}", im.frames, im.tracked);
    assert_eq!(im.frames, 121);
    assert!(s.failure.is_none() && s.passed(), "{}", s.report());
    assert!((s.t_end - 5.0).abs() < 1e-9);
    // The plant's forces are unilateral, both soles loaded on every tick, the limits held.
    for name in ["normal forces ≥ 0", "l_sole always in contact", "r_sole always in contact", "joint limits respected", "did not fall"] {
        assert!(check(&s, name).passed, "{name}: {}", check(&s, name).detail);
    }
    // The hands follow q*(t)'s wrists (measured 3.8 and 1.3 cm RMS).
    let (r, l) = (tracked(&s, "RARM_JOINT5"), tracked(&s, "LARM_JOINT5"));
    assert!(r.0 < 0.05 && l.0 < 0.03, "wrists RMS {:.3} / {:.3} m", r.0, l.0);
}

#[test]
fn the_kinematic_replay_of_02_05_falls_after_lifting_a_foot() {
    let (s, lifted) = run_watching_soles(&text_of(REPLAY));
    eprintln!("{}\nsoles lifted: {lifted:?}", s.report());
    let failure = s.failure.clone().unwrap_or_default();
    assert!(failure.contains("fell"), "the replay did not fall: {}", s.report());
    assert!(!check(&s, "did not fall").passed);
    // Measured: the left sole leaves the floor at 1.04 s, as the blend into q*(1.0 s) ends; the
    // robot then stands on its right sole and falls at 2.03 s.
    let (foot, t_lift) = lifted[0];
    let t_fall = s.t_end;
    assert_eq!(foot, "l_sole");
    assert!((0.8..1.3).contains(&t_lift), "left sole lifted at {t_lift}");
    assert!(t_fall > t_lift + 0.3 && t_fall < 3.0, "fell at {t_fall}");
}

#[test]
fn the_servo_holds_the_initial_posture_and_q_star_s_feet_do_not_fit_the_floor() {
    // The servo itself stands: the reference left at the initial posture (a 1000 s blend).
    let text = text_of(REPLAY).replace("blend = 1.0", "blend = 1000.0").replace("duration = 5.0", "duration = 3.0");
    let s = Session::new(parse(&text).unwrap(), SessionOptions::default()).unwrap().run(|_| {}).unwrap();
    assert!(s.failure.is_none(), "{}", s.report());
    // q*(t)'s soles over the window (README): the left one 12–15 cm ahead of the right, down to
    // 4 cm below the floor, the left sliding sideways by 8.6 cm.
    use osid_imitation::*;
    use osid_mocap::*;
    let m = std::sync::Arc::new(osid_rbd::Model::from_urdf_file(root().join("robots/hrp2c/hrp2c.urdf"), &osid_rbd::UrdfOptions { free_flyer: true, package_dirs: vec![root().join("robots")], ..Default::default() }).unwrap());
    let sk = Skeleton::new(Bvh::from_file(data_dir().join("02_05.bvh")).unwrap(), WorldConvention::cmu()).unwrap();
    let q0 = standing(&m, "r_sole").unwrap();
    let c = Calibration::new(&sk, &m, hrp2c_cmu_links(), 1, &q0).unwrap();
    let r = retarget(&sk, &m, &c, &q0, &RetargetOptions { first: 120, end: Some(601), stride: 4, ..Default::default() }).unwrap();
    let mut d = m.create_data();
    let (l, rs) = (m.frame_id("l_sole").unwrap(), m.frame_id("r_sole").unwrap());
    let (mut ahead, mut z, mut ly) = ((f64::INFINITY, 0.0f64), (f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
    for q in &r.q {
        osid_rbd::forward_kinematics(&m, &mut d, q).unwrap();
        let (pl, pr) = (osid_rbd::frame_placement(&m, &d, l).translation, osid_rbd::frame_placement(&m, &d, rs).translation);
        ahead = (ahead.0.min(pl.x - pr.x), ahead.1.max(pl.x - pr.x));
        z = (z.0.min(pl.z.min(pr.z)), z.1.max(pl.z.max(pr.z)));
        ly = (ly.0.min(pl.y), ly.1.max(pl.y));
    }
    eprintln!("q*: left sole ahead by {ahead:?} m, soles' heights {z:?} m, left sole y {ly:?}");
    assert!(ahead.0 > 0.12 && ahead.1 < 0.16, "{ahead:?}");
    assert!(z.0 < -0.03 && z.1 < 0.005, "{z:?}");
    assert!(ly.1 - ly.0 > 0.07, "{ly:?}");
}

#[test]
fn the_replay_of_q_star_frozen_at_1_s_falls_too() {
    // The clip frozen at 1.0 s: the replay falls without any of the strikes' dynamics, so the
    // cause is the legs' kinematics (the soles 14 cm apart along x in q*, 1.7 and 3.9 cm below
    // the floor), not the arms' momentum.
    let (s, lifted) = run_watching_soles(&text_of(REPLAY).replace("end = 5.0", "end = 1.01"));
    assert!(s.failure.as_deref().unwrap_or("").contains("fell"), "{}", s.report());
    assert!(!lifted.is_empty());
}

/// A frame's path in a run: per tick the time, its position (the robot's) and `q*(t)`'s.
type FramePath = Vec<(f64, nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)>;

/// Runs scenario text, recording `frame`'s path.
fn frame_path(text: &str, frame: &str) -> (RunSummary, FramePath) {
    let mut s = Session::new(parse(text).unwrap(), SessionOptions::default()).unwrap();
    let m = s.model().clone();
    let f = m.frame_id(frame).unwrap();
    let mut d = m.create_data();
    let mut out = vec![];
    while s.step().unwrap() {
        let q = s.q().to_vec();
        osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
        out.push((s.time(), osid_rbd::frame_placement(&m, &d, f).translation, s.imitation().unwrap().target(f)));
    }
    (s.finish().unwrap(), out)
}

/// Runs scenario text; per tick (after the blend) the time, `q*(t)`'s right wrist height and the
/// robot's.
fn wrist_heights(text: &str) -> (RunSummary, Vec<[f64; 3]>) {
    let (sum, path) = frame_path(text, "RARM_JOINT5");
    (sum, path.iter().filter(|x| x.0 >= 1.0).map(|x| [x.0, x.2.z, x.1.z]).collect())
}

/// The right wrist's height against time: `q*(t)`'s, the robot's before and after the edit.
fn edit_figure(before: &[[f64; 3]], after: &[[f64; 3]], path: &std::path::Path) {
    use osid_capture::figures::{Dash, Figure, Item, Mark, Panel, Style};
    let line = |v: &[[f64; 3]], k: usize| Mark::Line(v.iter().map(|x| (x[0], x[k])).collect());
    let panel = Panel {
        x_label: "t (s)".into(),
        y_label: "right wrist height (m)".into(),
        items: vec![
            Item::new(line(after, 1), Style::line((0, 0, 0), 1.5).dash(Dash::Dashed), "q*(t) (geometric retargeting)"),
            Item::new(line(before, 2), Style::line((214, 39, 40), 1.5), "posture only"),
            Item::new(line(after, 2), Style::line((31, 119, 180), 1.5), "with the hand task (edit)"),
        ],
        ..Default::default()
    };
    Figure::single("02_05: the right wrist before and after the edit".into(), panel).write_svg(path).unwrap();
    assert!(std::fs::metadata(path).unwrap().len() > 1000);
}

#[test]
fn the_hand_task_improves_the_wrist_tracking() {
    // Before the edit: the right wrist follows q*(t) through the posture only (its task
    // removed, the wrist still tracked); after: the position-masked SE(3) task on the wrist.
    let after = text_of(IMITATE);
    let i = after.find("[[tasks]]\nname = \"right_hand\"").unwrap();
    let j = i + after[i..].find("\n\n").unwrap();
    let before = format!("{}{}", &after[..i], &after[j + 2..])
        .replace("follow = [{ task = \"right_hand\", frame = \"RARM_JOINT5\" }, ", "track = [\"RARM_JOINT5\"]\nfollow = [");
    let (b, zb) = wrist_heights(&before);
    let (a, za) = wrist_heights(&after);
    edit_figure(&zb, &za, &std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("imitation_edit_02_05.svg"));
    let (eb, ea) = (tracked(&b, "RARM_JOINT5"), tracked(&a, "RARM_JOINT5"));
    eprintln!("right wrist against q*(t): before RMS {:.3} max {:.3} m, after RMS {:.3} max {:.3} m", eb.0, eb.1, ea.0, ea.1);
    assert!(b.failure.is_none() && a.failure.is_none(), "{}\n{}", b.report(), a.report());
    assert!(ea.0 < 0.5 * eb.0, "RMS {:.3} → {:.3} m", eb.0, ea.0);
    // The wrist's up-and-down swing (README: q*'s 0.42 m, the posture alone 0.22 m, the edit 0.47 m).
    let swing = |v: &[[f64; 3]], k: usize| v.iter().map(|x| x[k]).fold(f64::NEG_INFINITY, f64::max) - v.iter().map(|x| x[k]).fold(f64::INFINITY, f64::min);
    let (sq, sb, sa) = (swing(&za, 1), swing(&zb, 2), swing(&za, 2));
    eprintln!("swing: q* {sq:.3} m, posture only {sb:.3} m, edit {sa:.3} m");
    assert!(sb < 0.6 * sq && (sa - sq).abs() < 0.15 * sq, "swing q* {sq:.3}, before {sb:.3}, after {sa:.3}");
    // The frequency analysis (Fig. 4.16) finds what the posture smoothed out, and that the edit
    // restores it: the wrist's height at 100 Hz, 0.5–10 Hz.
    let at_100_hz = |v: &[[f64; 3]], k: usize| v.iter().step_by(10).map(|x| x[k]).collect::<Vec<f64>>();
    let scales = osid_imitation::scales_for(100.0, 0.5, 10.0, 60).unwrap();
    let detect = osid_imitation::Detection::default();
    let demo = at_100_hz(&za, 1);
    let lost_before = osid_imitation::lost_oscillations(&demo, &at_100_hz(&zb, 2), 100.0, &scales, &detect).unwrap();
    let lost_after = osid_imitation::lost_oscillations(&demo, &at_100_hz(&za, 2), 100.0, &scales, &detect).unwrap();
    eprintln!("lost with the posture only: {lost_before:?}\nlost with the edit: {lost_after:?}");
    assert!(lost_after.is_empty(), "{lost_after:?}");
    let [l] = lost_before[..] else { panic!("{lost_before:?}") };
    assert!(l.end - l.start > 1.5 && l.frequency > 0.4 && l.frequency < 1.2 && l.kept < 0.65, "{l:?}");
    // The same window and scale with the edit: the wrist keeps nearly all of it.
    let s = scales.iter().position(|&a| a == l.scale).unwrap();
    let window = (l.start * 100.0).round() as usize..(l.end * 100.0).round() as usize;
    let power = |x: &[f64]| osid_imitation::Scalogram::new(x, 100.0, &scales).unwrap().amplitude(s)[window.clone()].iter().map(|a| a * a).sum::<f64>();
    let kept_after = (power(&at_100_hz(&za, 2)) / power(&demo)).sqrt();
    eprintln!("kept at {:.2} Hz over {:.2}–{:.2} s: posture only {:.2}, with the edit {kept_after:.2}", l.frequency, l.start, l.end, l.kept);
    assert!(kept_after > 0.9, "{kept_after}");
    let signals = [("q*(t)", demo), ("posture only", at_100_hz(&zb, 2)), ("with the hand task", at_100_hz(&za, 2))];
    scalogram_figure(&signals, &scales, &l, &std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("imitation_scalogram_02_05.svg"));
}

/// Fig. 4.16's kind: the amplitude scalograms (time × frequency) of the right wrist's height,
/// `q*(t)`'s and the robot's before and after the edit, on one colour scale, the lost window
/// outlined. Cells of 0.1 s by every other scale; the cone of influence left white.
fn scalogram_figure(signals: &[(&str, Vec<f64>); 3], scales: &[f64], lost: &osid_imitation::LostOscillation, path: &std::path::Path) {
    use osid_capture::figures::{Figure, Item, Mark, Panel, Style};
    let grams: Vec<_> = signals.iter().map(|(_, x)| osid_imitation::Scalogram::new(x, 100.0, scales).unwrap()).collect();
    let amps: Vec<Vec<Vec<f64>>> = grams.iter().map(|w| (0..scales.len()).map(|s| w.amplitude(s)).collect()).collect();
    let top = amps[0].iter().flatten().fold(0.0f64, |m, a| m.max(*a));
    let colour = |v: f64| {
        let stops = [(255.0, 255.0, 255.0), (31.0, 119.0, 180.0), (255.0, 127.0, 14.0), (214.0, 39.0, 40.0)];
        let x = v.clamp(0.0, 1.0) * 3.0;
        let (i, f) = ((x.floor() as usize).min(2), x - (x.floor()).min(2.0));
        let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
        (mix(stops[i].0, stops[i + 1].0), mix(stops[i].1, stops[i + 1].1), mix(stops[i].2, stops[i + 1].2))
    };
    let n = signals[0].1.len();
    let panels = signals
        .iter()
        .zip(&amps)
        .zip(&grams)
        .map(|(((name, _), amp), w)| {
            let mut items = vec![];
            for s in (0..scales.len()).step_by(2) {
                // Scales s and s + 1, ratio r apart: from f(s + 1)/√r to f(s)·√r.
                let r = scales[1] / scales[0];
                let (f0, f1) = (w.frequency(s) / r.powf(1.5), w.frequency(s) * r.sqrt());
                for b0 in (0..n).step_by(10) {
                    let b1 = (b0 + 10).min(n);
                    if b0 < w.cone(s) || b1 + w.cone(s) > n {
                        continue;
                    }
                    let v = amp[s][b0..b1].iter().sum::<f64>() / (b1 - b0) as f64 / top;
                    let (t0, t1) = (1.0 + b0 as f64 / 100.0, 1.0 + b1 as f64 / 100.0);
                    items.push(Item::plain(Mark::Fill(vec![(t0, f0), (t1, f0), (t1, f1), (t0, f1)]), Style::line(colour(v), 0.0)));
                }
            }
            let (t0, t1, f) = (1.0 + lost.start, 1.0 + lost.end, lost.frequency);
            items.push(Item::new(Mark::Line(vec![(t0, f / 1.3), (t1, f / 1.3), (t1, f * 1.3), (t0, f * 1.3), (t0, f / 1.3)]), Style::line((0, 0, 0), 1.5), "lost with the posture only"));
            Panel { title: Some((*name).into()), x_label: "t (s)".into(), y_label: "frequency (Hz)".into(), items, log_y: true, y_range: Some((0.5, 10.0)), ..Default::default() }
        })
        .collect();
    let figure = Figure { title: "02_05: right wrist height, wavelet amplitude (white 0, red the largest of q*(t))".into(), panels, size: (1500, 500) };
    figure.write_svg(path).unwrap();
    assert!(std::fs::metadata(path).unwrap().len() > 10_000);
}

#[test]
fn bad_imitation_sections_are_errors_naming_the_line() {
    let base = text_of(IMITATE);
    for (from, to, says) in [
        ("clip = \"02_05.bvh\"", "clip = \"nope.bvh\"", "imitation.clip"),
        ("end = 5.0", "end = 50.0", "imitation.end"),
        ("posture = \"posture\"\nfollow", "posture = \"com\"\nfollow", "not a posture task"),
        ("{ task = \"left_hand\", frame = \"LARM_JOINT5\" }", "{ task = \"left_hand\", frame = \"LARM_JOINT9\" }", "LARM_JOINT9"),
        ("{ task = \"left_hand\", frame", "{ task = \"lefthand\", frame", "lefthand"),
        ("{ task = \"left_hand\", frame = \"LARM_JOINT5\" }", "{ task = \"left_hand\", frame = \"LARM_JOINT5\", scale = 0.5 }", "needs `relative = true`"),
        ("{ task = \"left_hand\", frame = \"LARM_JOINT5\" }", "{ task = \"left_hand\", frame = \"LARM_JOINT5\", relative = true, scale = nan }", "imitation.follow: scale"),
        ("joint_limits = true", "joint_limits = true\nmin_leg_distance = 0.005", "needs a [walking] section"),
        ("posture = \"posture\"\nfollow", "walk = true\nposture = \"posture\"\nfollow", "imitation.walk needs a [walking] section"),
        ("posture = \"posture\"\nfollow", "rate = 0.0\nposture = \"posture\"\nfollow", "imitation.rate"),
        ("joint_limits = true", "joint_limits = true\nmin_leg_distance = 0.005\nlegs = [\"l_sole\", \"r_shoe\"]", "unknown frame `r_shoe`"),
        ("clip = \"02_05.bvh\"", "clip = \"02_05.bvh\"\nup = \"x\"", "imitation.up \"x\""),
        ("clip = \"02_05.bvh\"", "clip = \"/nonexistent/trial.c3d\"", "cannot read /nonexistent/trial.c3d"),
        ("clip = \"02_05.bvh\"", "clip = \"02_05.bvh\"\nnodes = 3", "expected a map"),
    ] {
        let text = base.replace(from, to);
        assert_ne!(text, base, "{from}");
        let e = match Scenario::from_str(&text, std::path::Path::new("test.toml"), &root()).and_then(|sc| Session::new(sc, SessionOptions::default())) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("{to}: accepted"),
        };
        assert!(e.contains(says) && e.contains("test.toml:"), "{to}: {e}");
    }
    let e = load(&base.replace("end = 5.0", "end = 0.5")).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("window"), "{e}");
    let walk = text_of("scenarios/imitate_06_03_walk.toml");
    let e = load(&walk.replace("step_max_forward = 0.22\n", "step_max_forward = 0.22\ncommands = [{ at = 1.0, vx = 0.1 }]\n")).err().map(|e| e.to_string()).unwrap_or_default();
    assert!(e.contains("come from the recording") && e.contains("test.toml:"), "{e}");
}

/// A right-foot stance's run, from the end of the left foot's force ramp (1.6 s): seconds in
/// single support, the plant's largest force on the left foot, the left sole's lowest height and
/// ticks above 2 cm, and the CoM's largest distance from the right sole's centre (x, y).
struct Stance {
    sum: RunSummary,
    single: f64,
    max_left_force: f64,
    min_lift: f64,
    lifted: usize,
    max_com_offset: [f64; 2],
}

fn right_foot_stance(text: &str) -> Stance {
    let mut s = Session::new(parse(text).unwrap(), SessionOptions::default()).unwrap();
    let m = s.model().clone();
    let (l, r) = (m.frame_id("l_sole").unwrap(), m.frame_id("r_sole").unwrap());
    let lj = m.frames[l].parent_joint;
    let mut d = m.create_data();
    let mut st = Stance { sum: RunSummary::default(), single: 0.0, max_left_force: 0.0, min_lift: f64::INFINITY, lifted: 0, max_com_offset: [0.0; 2] };
    while s.step().unwrap() {
        if s.time() < 1.6 {
            continue;
        }
        let fz: f64 = s.plant().contacts().unwrap_or(&[]).iter().filter(|c| c.joint == lj).map(|c| c.force.z).sum();
        st.max_left_force = st.max_left_force.max(fz);
        let q = s.q().to_vec();
        let c = osid_rbd::center_of_mass(&m, &mut d, &q, None, None).unwrap();
        let (pl, pr) = (osid_rbd::frame_placement(&m, &d, l).translation, osid_rbd::frame_placement(&m, &d, r).translation);
        st.min_lift = st.min_lift.min(pl.z);
        st.lifted += (pl.z > 0.02) as usize;
        st.max_com_offset = [st.max_com_offset[0].max((c.x - pr.x).abs()), st.max_com_offset[1].max((c.y - pr.y).abs())];
        st.single += 1e-3;
    }
    st.sum = s.finish().unwrap();
    eprintln!("{:?}", st.sum.imitation.as_ref().unwrap().tracked);
    eprintln!(
        "{}\nsingle support {:.2} s: left force ≤ {:.2} N, left sole ≥ {:.3} m ({} ticks above 2 cm), CoM within ({:.3}, {:.3}) m of the right sole",
        st.sum.report(), st.single, st.max_left_force, st.min_lift, st.lifted, st.max_com_offset[0], st.max_com_offset[1]
    );
    st
}

/// Every check passes, at least 2 s on the right foot alone with the left one off the floor
/// (above 2 cm on 80 % of the ticks), and the CoM inside the right sole (0.24 × 0.136 m) with a
/// margin.
fn assert_stance_held(st: &Stance) {
    assert!(st.sum.failure.is_none() && st.sum.passed(), "{}", st.sum.report());
    assert!(st.single >= 2.0, "{}", st.single);
    assert!(st.max_left_force < 1.0, "the left foot carries {} N", st.max_left_force);
    assert!(st.min_lift > 0.0 && st.lifted as f64 > 0.8 * st.single * 1e3, "left sole down to {}, {} ticks lifted", st.min_lift, st.lifted);
    assert!(st.max_com_offset[0] < 0.09 && st.max_com_offset[1] < 0.05, "CoM offset {:?}", st.max_com_offset);
}

#[test]
fn the_05_02_right_foot_stance_is_held_for_more_than_2_s() {
    assert_stance_held(&right_foot_stance(&text_of("scenarios/imitate_05_02_stance.toml")));
}

#[test]
fn the_05_04_stance_after_the_turn_is_held_with_the_support_turned() {
    // CMU 05_04's right-foot stance after its 180° turning step, the left foot lifted 12 cm in
    // place: 2.4 s on the right foot, every check passing.
    let text = text_of("scenarios/imitate_05_04_stance.toml");
    assert_stance_held(&right_foot_stance(&text));
    // `support_yaw`, on the variant whose left sole follows q*(t)'s displacement instead, without
    // the self-collision task and the legs' check: that foot goes behind the right one and the
    // feet pass through each other (the native simulator has no self-collision; with the task
    // the arms go to their velocity bounds and the CoM leaves the sole by 4 s), which is why the
    // scenario lifts the foot in place. With `support_yaw` it balances on the right foot; without
    // it the free foot and the CoM pattern move in the recording's turned axes, and the robot
    // falls before 3.5 s (measured: at 3.26 s).
    let (i, j) = (text.find("[[tasks]]\nname = \"self_collision\"").unwrap(), text.find("[[tasks]]\nname = \"velocity_limits\"").unwrap());
    let follow = format!("{}{}", &text[..i], &text[j..])
        .replace("set_target = [{ task = \"left_foot\", position = [0.015, 0.075, 0.12], duration = 0.8 }]\n", "")
        .replace("follow = []", "follow = [{ task = \"left_foot\", frame = \"l_sole\", relative = true }]")
        .replace("min_leg_distance = 0.005\nlegs = [\"l_sole\", \"r_sole\"]\n", "");
    assert_stance_held(&right_foot_stance(&follow));
    let unturned = run(&follow.replace("support_yaw = true\n", ""));
    assert!(unturned.failure.is_some() && unturned.t_end < 3.5, "{}", unturned.report());
}

#[test]
fn a_target_point_edit_takes_the_hand_there_and_back_to_the_recording() {
    // The edit of §4.2.2 "a new target point, without a trajectory", from the timeline's
    // vocabulary: at 2.0 s the left hand's follow task gives way to a task on the same frame
    // that goes to a fixed point (10 cm ahead of and 10 cm above where the wrist is then, over
    // 0.5 s), and at 3.5 s the follow task comes back (its 0.5 s ramp from where the wrist is).
    let base = text_of(IMITATE);
    let (plain, path) = frame_path(&base, "LARM_JOINT5");
    let at = |v: &FramePath, t: f64| v.iter().find(|x| x.0 >= t).unwrap().1;
    let point = at(&path, 2.0) + nalgebra::Vector3::new(0.1, 0.0, 0.1);
    let edit = format!(
        r#"
[[timeline]]
at = 2.0
phase = "left hand to a point"
remove_task = ["left_hand"]
add_task = [{{ name = "left_point", type = "se3", level = 3, frame = "LARM_JOINT5", mask = ["x", "y", "z"], kp = 100.0 }}]
set_target = [{{ task = "left_point", position = [{}, {}, {}], duration = 0.5 }}]

[[timeline]]
at = 3.5
phase = "back to the recording"
remove_task = ["left_point"]
add_task = [{{ name = "left_hand", type = "se3", level = 3, frame = "LARM_JOINT5", mask = ["x", "y", "z"], kp = 100.0 }}]
"#,
        point.x, point.y, point.z
    );
    let i = base.find("[imitation]").unwrap();
    let text = format!("{}{}\n{}", &base[..i], edit, &base[i..]).replace("joint_limits = true", "joint_limits = true\ntimeline_completed = true");
    let (edited, epath) = frame_path(&text, "LARM_JOINT5");
    assert!(edited.failure.is_none() && edited.passed() == plain.passed(), "{}", edited.report());
    // At the point from 2.6 to 3.5 s (within 1 cm); before 2.0 s the same as without the edit.
    let held = epath.iter().filter(|x| x.0 > 2.6 && x.0 < 3.5).map(|x| (x.1 - point).norm()).fold(0.0f64, f64::max);
    let before = epath.iter().zip(&path).filter(|(x, _)| x.0 < 2.0).map(|(x, y)| (x.1 - y.1).norm()).fold(0.0f64, f64::max);
    // Back on q*(t)'s wrist after the ramp: the error against q*(t) from 4.2 s within 2 cm of the
    // unedited run's.
    let err = |v: &FramePath| v.iter().filter(|x| x.0 > 4.2).map(|x| (x.1 - x.2).norm()).fold(0.0f64, f64::max);
    let (back, unedited) = (err(&epath), err(&path));
    eprintln!("at the point within {held:.4} m; before the edit {before:.2e} m from the unedited run; after it {back:.4} m from q*'s wrist (unedited {unedited:.4} m)");
    assert!(held < 0.01 && before < 1e-9 && back < unedited + 0.02, "held {held}, before {before}, back {back} vs {unedited}");
}

#[test]
fn the_05_12_dance_is_tracked_with_both_feet_down() {
    // CMU 05_12, 9.0–11.0 s of the clip (the left arm overhead, the upper body turning): every
    // check on the plant passes (no fall, both soles loaded on every tick, slip, limits, the CoM
    // inside the support), and the wrists follow q*(t) through the posture alone.
    let (sum, path) = frame_path(&text_of("scenarios/imitate_05_12.toml"), "LARM_JOINT5");
    let lowest = path.iter().map(|x| x.1.z).fold(f64::INFINITY, f64::min);
    let highest = path.iter().map(|x| x.1.z).fold(f64::NEG_INFINITY, f64::max);
    let (r, l) = (tracked(&sum, "RARM_JOINT5"), tracked(&sum, "LARM_JOINT5"));
    eprintln!("{}\nwrists against q*(t): right RMS {:.3} max {:.3} m, left RMS {:.3} max {:.3} m; left wrist from {lowest:.3} to {highest:.3} m", sum.report(), r.0, r.1, l.0, l.1);
    assert!(sum.failure.is_none() && sum.passed(), "{}", sum.report());
    // The left arm goes up: the wrist rises by 0.36 m (q*(t)'s by 0.6 m; the posture's PD and
    // the robot's higher pelvis keep the wrists 0.20 and 0.27 m RMS off q*'s).
    assert!(highest - lowest > 0.3, "{lowest} .. {highest}");
    assert!(r.0 < 0.25 && l.0 < 0.3, "{r:?} {l:?}");
}

/// Per tick of a run from `from` s on: the time, the left sole's position and the tilt of its
/// normal from the vertical (rad), `q*(t)`'s left sole, and the plant's normal force on the left
/// foot (N).
type SolePath = Vec<(f64, nalgebra::Vector3<f64>, f64, nalgebra::Vector3<f64>, f64)>;

fn left_sole_path(text: &str, from: f64) -> (RunSummary, SolePath) {
    let mut s = Session::new(parse(text).unwrap(), SessionOptions::default()).unwrap();
    let m = s.model().clone();
    let f = m.frame_id("l_sole").unwrap();
    let j = m.frames[f].parent_joint;
    let mut d = m.create_data();
    let mut out = vec![];
    while s.step().unwrap() {
        if s.time() < from {
            continue;
        }
        let q = s.q().to_vec();
        osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
        let p = osid_rbd::frame_placement(&m, &d, f);
        let tilt = p.rotation[(2, 2)].clamp(-1.0, 1.0).acos();
        let fz: f64 = s.plant().contacts().unwrap_or(&[]).iter().filter(|c| c.joint == j).map(|c| c.force.z).sum();
        out.push((s.time(), p.translation, tilt, s.imitation().unwrap().target(f), fz));
    }
    (s.finish().unwrap(), out)
}

#[test]
fn the_left_foot_slides_on_the_floor_as_the_dancer_s_does() {
    // Foot sliding, thesis (4.5), on CMU 05_12 (clip 0.9–2.6 s): the dancer slides the left foot
    // back (0.56 m in q*(t)). With the support moved onto the right foot, the left contact is
    // removed and the sole held by an SE(3) task masked to (z, rx, ry): flat, 4 mm above the
    // floor, free in x, y and yaw; a task below it follows q*(t)'s x-y displacement, halved.
    let slide = text_of("scenarios/imitate_05_12_slide.toml");
    let (sum, path) = left_sole_path(&slide, 1.6);
    // (4.5) alone: x-y and yaw left to the posture.
    let alone = slide
        .replace("  { name = \"left_foot_xy\", type = \"se3\", level = 3, frame = \"l_sole\", mask = [\"x\", \"y\"], kp = 30.0 },\n", "")
        .replace("follow = [{ task = \"left_foot_xy\", frame = \"l_sole\", relative = true, scale = 0.5 }]", "follow = []");
    let (asum, apath) = left_sole_path(&alone, 1.6);
    // The left foot kept as a contact (no timeline; the CoM pattern moves as before).
    let (i, j) = (slide.find("[[timeline]]").unwrap(), slide.find("[imitation]").unwrap());
    let kept = format!("{}{}", &slide[..i], &slide[j..])
        .replace("follow = [{ task = \"left_foot_xy\", frame = \"l_sole\", relative = true, scale = 0.5 }]", "follow = []")
        .replace("timeline_completed = true", "");
    let (ksum, kpath) = left_sole_path(&kept, 1.6);
    // The sole's x-y displacement from 1.6 s against q*(t)'s, halved (the edit's target).
    let xy = |v: &SolePath| {
        let e: Vec<f64> = v.iter().map(|x| ((x.1 - v[0].1) - (x.3 - v[0].3) * 0.5).xy().norm()).collect();
        (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt()
    };
    let travel = |v: &SolePath| (v.last().unwrap().1 - v[0].1).xy().norm();
    let demo = (path.last().unwrap().3 - path[0].3).xy().norm();
    let (zmin, zmax) = path.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| (a.0.min(x.1.z), a.1.max(x.1.z)));
    let tilt = path.iter().map(|x| x.2).fold(0.0f64, f64::max);
    let force = path.iter().map(|x| x.4).fold(0.0f64, f64::max);
    eprintln!(
        "{}\nleft sole, from 1.6 s: q*(t)'s travels {demo:.3} m; sliding with the x-y task {:.3} m (displacement RMS error {:.3} m), z {zmin:.4}..{zmax:.4} m, tilt ≤ {tilt:.4} rad, plant force ≤ {force:.2} N; (4.5) alone {:.3} m ({:.3}); kept as a contact {:.4} m ({:.3})",
        sum.report(), travel(&path), xy(&path), travel(&apath), xy(&apath), travel(&kpath), xy(&kpath)
    );
    for s in [&sum, &asum] {
        assert!(s.failure.is_none() && s.passed(), "{}", s.report());
    }
    assert!(ksum.failure.is_none(), "{}", ksum.report());
    // The sole slides: with the x-y task, half of q*(t)'s slide; with (4.5) alone the posture
    // (q*(t)'s pointed leg) moves it a few cm; kept as a contact, not at all.
    assert!(travel(&path) > 0.4 * demo && travel(&apath) > 0.02 && travel(&kpath) < 0.005);
    assert!(xy(&path) < 0.2 * xy(&kpath), "{} vs {}", xy(&path), xy(&kpath));
    // On the floor and flat, and the plant does not push on it: it skims.
    assert!(zmin > -1e-3 && zmax < 6e-3 && tilt < 0.01 && force < 5.0, "z {zmin}..{zmax}, tilt {tilt}, {force} N");
}

/// Per tick after the blend: the wrists' heights above the base, the robot's and `q*(t)`'s
/// (right, left), and the base's horizontal position, the robot's and `q*(t)`'s.
type ArmPath = Vec<([f64; 2], [f64; 2], nalgebra::Vector2<f64>, nalgebra::Vector2<f64>)>;

fn wrists_while_walking(text: &str, blend: f64) -> (RunSummary, ArmPath) {
    let mut s = Session::new(parse(text).unwrap(), SessionOptions::default()).unwrap();
    let m = s.model().clone();
    let wrists = [m.frame_id("RARM_JOINT5").unwrap(), m.frame_id("LARM_JOINT5").unwrap()];
    let (mut d, mut dr) = (m.create_data(), m.create_data());
    let mut out = vec![];
    while s.step().unwrap() {
        if s.time() < blend {
            continue;
        }
        let (q, qr) = (s.q().to_vec(), s.imitation().unwrap().reference().to_vec());
        osid_rbd::forward_kinematics(&m, &mut d, &q).unwrap();
        osid_rbd::forward_kinematics(&m, &mut dr, &qr).unwrap();
        let h = |d: &osid_rbd::Data, base: f64| wrists.map(|f| osid_rbd::frame_placement(&m, d, f).translation.z - base);
        out.push((h(&d, q[2]), h(&dr, qr[2]), nalgebra::Vector2::new(q[0], q[1]), nalgebra::Vector2::new(qr[0], qr[1])));
    }
    (s.finish().unwrap(), out)
}

/// Pearson's correlation of two series.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let (va, vb) = (a.iter().map(|x| (x - ma).powi(2)).sum::<f64>(), b.iter().map(|y| (y - mb).powi(2)).sum::<f64>());
    cov / (va * vb).sqrt()
}

#[test]
fn the_walking_clips_walk_through_the_pattern_generator_with_the_arms_on_the_recording() {
    // CMU 06_03 (walking while dribbling) and 08_07 (walking with an exaggerated stride), played
    // at a quarter and a fifth of their speed: the pattern generator takes q*(t)'s base velocity
    // per step (clipped to the robot's step limits, with a warning event) and the upper body's
    // posture tracks q*(t). Every walking check passes on the plant (no fall, ≥ 10 steps, stance
    // slip, ZMP in the support, legs apart, a stop in double support), and the wrists' heights
    // above the base follow q*(t)'s (within 7 cm RMS; a wrist that moves, correlated).
    for (file, rate) in [("scenarios/imitate_06_03_walk.toml", 0.25), ("scenarios/imitate_08_07_walk.toml", 0.2)] {
        let (sum, path) = wrists_while_walking(&text_of(file), 1.0);
        let wk = sum.walking.as_ref().unwrap();
        let demo = (path.last().unwrap().3 - path[0].3).norm();
        let mut line = format!("{file}: {} steps, the robot's base travels {:.2} m, q*(t)'s {demo:.2} m; {} commands clipped", wk.landings.len(), (path.last().unwrap().2 - path[0].2).norm(), wk.clipped);
        assert!(sum.failure.is_none() && sum.passed(), "{}", sum.report());
        assert!(wk.landings.len() >= 10 && wk.clipped > 0, "{line}");
        for (k, side) in ["right", "left"].iter().enumerate() {
            let (r, d): (Vec<f64>, Vec<f64>) = path.iter().map(|x| (x.0[k], x.1[k])).unzip();
            let rms = (r.iter().zip(&d).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / r.len() as f64).sqrt();
            let range = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - v.iter().cloned().fold(f64::INFINITY, f64::min);
            let c = correlation(&r, &d);
            line += &format!("; {side} wrist height: RMS {rms:.3} m off q*(t)'s, range {:.3} m (q*'s {:.3}), correlation {c:.3}", range(&r), range(&d));
            // The correlation is asked of a wrist that moves (q*(t)'s height range over 10 cm).
            assert!(rms < 0.07 && (range(&d) < 0.1 || c > 0.8), "{line}");
        }
        eprintln!("{line} (rate {rate})");
    }
}

#[test]
fn the_kinematic_replay_of_every_recording_loses_its_balance() {
    // The geometric retargeting of each recording's window that a scenario above retargets
    // dynamically, played by replay_02_05.toml's stiff joint servo (no balance, no contacts in
    // the controller): a sole leaves the floor and the run ends early, in a fall (the base below
    // half its height) or in a divergence (at 100 rad/s, a light arm joint of q*(t) whipped by the
    // servo while the robot topples: 05_02, 05_12). The walking clips play at the same rates.
    let template = text_of(REPLAY);
    let mut rows = vec![];
    for (clip, start, end, rate) in [("05_02", 6.5, 7.9, 1.0), ("05_04", 7.5, 9.05, 1.0), ("05_12", 9.0, 11.0, 1.0), ("05_12", 0.9, 2.6, 1.0), ("06_03", 0.1, 4.3, 0.25), ("08_07", 0.1, 2.45, 0.2)] {
        let duration = 1.0 + (end - start) / rate + 1.0;
        let text = template
            .replace("clip = \"02_05.bvh\"", &format!("clip = \"{clip}.bvh\"\nrate = {rate}"))
            .replace("\nstart = 1.0\n", &format!("\nstart = {start}\n"))
            .replace("\nend = 5.0\n", &format!("\nend = {end}\n"))
            .replace("duration = 5.0", &format!("duration = {duration}"));
        let (s, lifted) = run_watching_soles(&text);
        let failure = s.failure.clone().unwrap_or_default();
        rows.push(format!("{clip} {start}–{end} s: soles lifted {lifted:?}, ended at {:.2} s of {duration:.2}: {}", s.t_end, failure.split(';').next().unwrap_or("")));
        assert!((failure.contains("fell") || failure.contains("diverged")) && s.t_end < duration - 1.0, "{}", rows.last().unwrap());
        assert!(lifted.iter().any(|&(_, t)| t < s.t_end), "{}", rows.last().unwrap());
    }
    eprintln!("{}", rows.join("\n"));
}
