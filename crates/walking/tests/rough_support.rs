//! What the stack tells the walker on rough ground (§4.4.1): a held double support while a
//! landing foot is still finding the ground, a foot touched down early that stays where it
//! touched, and a stance foot standing on part of its sole, whose hull then bounds the ZMP.
mod common;
use common::*;
use osid_walking::{Event, Footstep, Phase, Side};

/// Walks at 0.2 m/s until the first step has landed and the next double support began; returns
/// the time.
fn walk_to_second_double_support(w: &mut osid_walking::Walker) -> f64 {
    w.set_command(cmd(0.2, 0.0, 0.0)).unwrap();
    let mut landed = false;
    for _ in 0..5000 {
        let r = *w.tick(0.001).unwrap();
        landed |= w.drain_events().any(|e| matches!(e, Event::Land { .. }));
        if landed && r.phase == Phase::Double {
            return r.t;
        }
    }
    panic!("no landing in 5 s");
}

#[test]
fn a_hold_delays_the_lift_off_by_one_period() {
    let mut w = standing_walker();
    let t0 = walk_to_second_double_support(&mut w);
    let lift = w.reference().swing.unwrap().t_lift;
    assert!(w.hold(), "held in double support at {t0}");
    let held = w.reference().swing.unwrap();
    assert!((held.t_lift - lift - 0.1).abs() < 1e-9, "{} -> {}", lift, held.t_lift);
    // no lift-off before the new time, then one at it; the ZMP stays in the stance sole
    let mut lifted = None;
    while w.reference().t < held.t_lift + 0.05 {
        let r = *w.tick(0.001).unwrap();
        for e in w.drain_events() {
            if let Event::Lift { t, .. } = e {
                lifted = Some(t);
            }
        }
        assert!(level0_violation(&w) < 1e-7);
        if r.t < held.t_lift - 1e-9 {
            assert_eq!(r.phase, Phase::Double, "t = {}", r.t);
        }
    }
    assert!((lifted.expect("a lift-off") - held.t_lift).abs() < 1e-9);
    // in single support there is nothing to hold
    assert!(!w.hold());
}

#[test]
fn an_early_touch_stays_where_it_touched() {
    let mut w = standing_walker();
    w.set_command(cmd(0.2, 0.0, 0.0)).unwrap();
    // into the first single support, 0.2 s before its landing
    let mut swing = None;
    for _ in 0..5000 {
        let r = *w.tick(0.001).unwrap();
        if let (Phase::Single { .. }, Some(s)) = (r.phase, r.swing)
            && s.t_land - r.t < 0.2 + 1e-9
        {
            swing = Some(s);
            break;
        }
    }
    let s = swing.expect("a single support");
    let touched = Footstep { side: s.side, x: s.to.x - 0.03, y: s.to.y + 0.01, yaw: s.to.yaw + 0.02 };
    w.set_footprint(s.side, touched);
    let mut landed = None;
    while w.reference().t < s.t_land + 0.05 {
        w.tick(0.001).unwrap();
        assert!(level0_violation(&w) < 1e-7);
        for e in w.drain_events() {
            if let Event::Land { at, .. } = e {
                landed = Some(at);
            }
        }
    }
    assert_eq!(landed.expect("a landing"), touched, "the landing keeps the touched footprint");
    let r = w.reference();
    assert_eq!(if s.side == Side::Left { r.left } else { r.right }, touched);
}

#[test]
fn a_partial_footprint_bounds_the_zmp_to_its_hull() {
    let mut w = standing_walker();
    walk_to_second_double_support(&mut w);
    let r = *w.reference();
    let stance = r.swing.unwrap().side.other();
    let at = if stance == Side::Left { r.left } else { r.right };
    // the front 8 cm of the sole only (an obstacle's edge under the foot)
    let front = [[0.04, -0.06], [0.12, -0.06], [0.12, 0.06], [0.04, 0.06]];
    w.set_partial_footprint(stance, at, &front);
    let (c, s) = (at.yaw.cos(), at.yaw.sin());
    let local = |z: [f64; 2]| {
        let (dx, dy) = (z[0] - at.x, z[1] - at.y);
        [c * dx + s * dy, -s * dx + c * dy]
    };
    let mut checked = 0;
    let lift = r.swing.unwrap().t_lift;
    // the next periods' plans: every ZMP sample while this foot supports inside the hull
    while w.reference().t < lift + 0.3 {
        let t = w.tick(0.001).unwrap().t;
        assert!(level0_violation(&w) < 1e-7, "t = {t}");
        if ((t * 10.0).round() - t * 10.0).abs() < 1e-9 {
            let z = local(w.plan().zmp[0]);
            assert!(z[0] >= 0.04 - 1e-6 && z[0] <= 0.12 + 1e-6 && z[1].abs() <= 0.06 + 1e-6, "ZMP {z:?} at t = {t}");
            checked += 1;
        }
    }
    assert!(checked >= 4, "{checked} plans checked");
    // fewer than three points: the whole sole again
    w.set_partial_footprint(stance, at, &front[..2]);
}
