//! The 12.5 s test walk (0.2 m/s straight, a 0.3 rad/s turn, straight, stop): every solve
//! against Clarabel, the ZMP in its polygons, reachability, alternation, heading, velocity
//! tracking, and the stop.
mod common;
use common::*;
use osid_walking::polygon::{rectangle_corners, Polygon};
use osid_walking::{Event, Footstep, Phase, Reference, Side, Walker};

const DT: f64 = 0.005;
const TICKS_PER_PERIOD: usize = 20;
const PERIODS: usize = 125;

/// Everything the walk produced, for the checks.
struct Walk {
    refs: Vec<Reference>,
    events: Vec<Event>,
    /// The largest |x_active_set − x_clarabel| over every solve, and the solves compared.
    max_clarabel_diff: f64,
    compared: usize,
    /// The largest level-0 violation over every plan.
    max_constraint_violation: f64,
    walker: Walker,
}

fn check_solve(w: &Walker, walk: &mut Walk) {
    let (h, x) = (w.mpc().hierarchy(), w.mpc().solution());
    walk.max_constraint_violation = walk.max_constraint_violation.max(level0_violation(w));
    let c = clarabel_qp(h, 1e-10).expect("Clarabel solves the MPC's QP");
    let d = x.iter().zip(&c.polished).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    walk.max_clarabel_diff = walk.max_clarabel_diff.max(d);
    walk.compared += 1;
}

fn run_walk() -> Walk {
    let w = standing_walker();
    let mut walk = Walk { refs: vec![*w.reference()], events: Vec::new(), max_clarabel_diff: 0.0, compared: 0, max_constraint_violation: 0.0, walker: w };
    let mut w = std::mem::replace(&mut walk.walker, standing_walker());
    check_solve(&w, &mut walk);
    for period in 0..PERIODS {
        w.set_command(scripted_command(period)).unwrap();
        for _ in 0..TICKS_PER_PERIOD {
            walk.refs.push(*w.tick(DT).unwrap());
            walk.events.extend(w.drain_events());
        }
        check_solve(&w, &mut walk);
    }
    walk.walker = w;
    walk
}

fn sole(p: &osid_walking::WalkingParams, f: &Footstep) -> [[f64; 2]; 4] {
    rectangle_corners(f.position(), f.yaw, p.foot_length / 2.0 - p.zmp_margin, p.foot_width / 2.0 - p.zmp_margin)
}

/// The polygon the ZMP must be in during the phase of `r` (the stance sole, or the hull of both).
fn polygon_of(p: &osid_walking::WalkingParams, r: &Reference) -> Polygon {
    match r.phase {
        Phase::Single { stance } => Polygon::hull(&sole(p, if stance == Side::Left { &r.left } else { &r.right })),
        _ => {
            let mut pts = [[0.0; 2]; 8];
            pts[..4].copy_from_slice(&sole(p, &r.left));
            pts[4..].copy_from_slice(&sole(p, &r.right));
            Polygon::hull(&pts)
        }
    }
}

fn in_frame(of: &Footstep, f: &Footstep) -> [f64; 2] {
    let (s, c) = of.yaw.sin_cos();
    let d = [f.x - of.x, f.y - of.y];
    [c * d[0] + s * d[1], -s * d[0] + c * d[1]]
}

fn landings(walk: &Walk) -> Vec<(Side, Footstep, f64)> {
    walk.events.iter().filter_map(|e| if let Event::Land { side, at, t } = e { Some((*side, *at, *t)) } else { None }).collect()
}

fn ref_at(walk: &Walk, t: f64) -> &Reference {
    walk.refs.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs())).unwrap()
}

#[test]
fn test_walk() {
    let walk = run_walk();
    let p = walk.walker.params().clone();
    // 1. every solve agrees with Clarabel on the same QP
    println!("Clarabel: {} solves compared, max |Δx| = {:.3e}", walk.compared, walk.max_clarabel_diff);
    assert_eq!(walk.compared, PERIODS + 1);
    assert!(walk.max_clarabel_diff < 1e-6, "x differs from Clarabel's by {:.3e}", walk.max_clarabel_diff);
    // 2. the ZMP: every sample of every plan within its polygon (level 0 of the QP) …
    println!("largest ZMP/reach row violation over every plan: {:.3e}", walk.max_constraint_violation);
    assert!(walk.max_constraint_violation < 1e-9);
    // … and the realized ZMP at every sample instant in the polygon of the phase that ends there
    let mut checked = 0;
    for pair in walk.refs.windows(2) {
        let (before, at) = (&pair[0], &pair[1]);
        let boundary = (at.t / 0.1).round() * 0.1;
        if (at.t - boundary).abs() < 1e-9 {
            assert!(polygon_of(&p, before).contains(at.zmp, 1e-9), "ZMP {:?} outside at t = {}", at.zmp, at.t);
            checked += 1;
        }
    }
    assert_eq!(checked, PERIODS);
    // 3. reachability and alternation of the landed footsteps
    let lands = landings(&walk);
    assert!(lands.len() >= 10, "{} landings", lands.len());
    let (mut left, mut right) = feet();
    let mut last_side: Option<Side> = None;
    for (side, at, _) in &lands {
        assert_ne!(Some(*side), last_side, "footsteps alternate");
        last_side = Some(*side);
        let other = if *side == Side::Left { right } else { left };
        let d = in_frame(&other, at);
        assert!(d[0] <= p.step_max_forward + 1e-9 && d[0] >= -p.step_max_backward - 1e-9, "forward {d:?}");
        let lateral = side.sign() * d[1];
        assert!(lateral >= p.step_min_width - 1e-9 && lateral <= p.step_max_width + 1e-9, "lateral {d:?}");
        if *side == Side::Left { left = *at } else { right = *at }
    }
    // 4. the heading and the feet after the turn: ∫wz = 0.3 rad/s × 4 s
    let end = walk.refs.last().unwrap();
    let turned = 0.3 * 4.0;
    println!("heading {:.4}, feet yaw {:.4} {:.4}, ∫wz {turned}", end.heading, end.left.yaw, end.right.yaw);
    assert!((end.heading - turned).abs() < 1e-9);
    assert!((end.left.yaw - turned).abs() < 3f64.to_radians() && (end.right.yaw - turned).abs() < 3f64.to_radians());
    // 5. the mean CoM velocity over whole steps of the first straight part, within 10 %
    let straight: Vec<_> = lands.iter().filter(|l| l.2 <= 4.05).collect();
    let (a, b) = (ref_at(&walk, straight[1].2), ref_at(&walk, straight[straight.len() - 1].2));
    let v = (b.com[0] - a.com[0]) / (b.t - a.t);
    println!("mean forward CoM velocity {v:.4} m/s from t = {:.1} to {:.1}", a.t, b.t);
    assert!((v - 0.2).abs() < 0.02);
    // 6. the stop: standing, feet parallel at the nominal width, the CoM in the middle
    assert_eq!(end.phase, Phase::Standing);
    assert!(walk.events.iter().any(|e| matches!(e, Event::Stopped { .. })));
    let d = in_frame(&end.right, &end.left);
    println!("final feet: left in right's frame {d:?}, yaws {} {}", end.left.yaw, end.right.yaw);
    assert!((end.left.yaw - end.right.yaw).abs() < 1e-12);
    assert!(d[0].abs() < 1e-9 && (d[1] - p.step_nominal_width).abs() < 1e-9);
    let mid = [(end.left.x + end.right.x) / 2.0, (end.left.y + end.right.y) / 2.0];
    let off = (end.com[0] - mid[0]).hypot(end.com[1] - mid[1]);
    println!("CoM {:.4?} vs middle {:.4?}: {off:.2e} m, speed {:.2e}", end.com, mid, end.com_vel[0].hypot(end.com_vel[1]));
    assert!(off < 5e-3);
}
