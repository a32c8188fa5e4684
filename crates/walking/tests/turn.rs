//! A turn really turns: 0.3 rad/s for 8 s, in place and while walking, turns the feet by more
//! than 90° (∫wz = 2.4 rad), with every plan's ZMP and reach rows satisfied.
mod common;
use common::*;
use osid_walking::{Event, Phase, Reference};

/// Turns at `wz` with forward speed `vx` for `periods` MPC periods, then stops; returns the
/// final reference and the landings.
fn turn(vx: f64, wz: f64, periods: usize) -> (Reference, usize) {
    let mut w = standing_walker();
    let mut landings = 0;
    let mut worst: f64 = 0.0;
    for period in 0..periods + 30 {
        let c = if period < periods { cmd(vx, 0.0, wz) } else { cmd(0.0, 0.0, 0.0) };
        w.set_command(c).unwrap();
        w.tick(0.1).unwrap();
        worst = worst.max(level0_violation(&w));
        landings += w.drain_events().filter(|e| matches!(e, Event::Land { .. })).count();
    }
    assert!(worst < 1e-9, "level-0 violation {worst:.3e}");
    (*w.reference(), landings)
}

#[test]
fn turning_in_place_turns_by_more_than_90_degrees() {
    let (r, landings) = turn(0.0, 0.3, 80);
    println!("in place: heading {:.3}, feet {:.3} {:.3}, {landings} landings", r.heading, r.left.yaw, r.right.yaw);
    assert_eq!(r.phase, Phase::Standing);
    assert!(r.left.yaw >= std::f64::consts::FRAC_PI_2 && r.right.yaw >= std::f64::consts::FRAC_PI_2);
    // the feet lead the integrated heading by up to a step's turn when the stop comes mid-turn
    assert!((r.left.yaw - 2.4).abs() < 0.15 && (r.left.yaw - r.right.yaw).abs() < 1e-12);
}

#[test]
fn turning_while_walking_turns_right_too() {
    let (r, _) = turn(0.15, -0.3, 80);
    println!("walking: heading {:.3}, feet {:.3} {:.3}", r.heading, r.left.yaw, r.right.yaw);
    assert!(r.left.yaw <= -std::f64::consts::FRAC_PI_2 && r.right.yaw <= -std::f64::consts::FRAC_PI_2);
    assert!((r.right.yaw + 2.4).abs() < 0.15);
}

/// Sideways walking moves sideways, but tracks only about 40 % of the lateral command with the
/// default weights (see the README's limits): 0.0875 m/s (clipped) gives about 0.035 m/s.
#[test]
fn sideways_walking_moves_left() {
    let mut w = standing_walker();
    w.set_command(cmd(0.0, 0.1, 0.0)).unwrap();
    for _ in 0..80 {
        w.tick(0.1).unwrap();
        assert!(level0_violation(&w) < 1e-9);
    }
    let r = *w.reference();
    println!("sideways: CoM {:?}, feet y {:.3} {:.3}", r.com, r.left.y, r.right.y);
    assert!(r.com[1] > 0.2, "moved {:.3} m left in 8 s", r.com[1]);
    assert!(r.left.y > r.right.y + 0.15);
}

/// Backwards, a stop cancelled during its step, a stop to standing, and walking again.
#[test]
fn backwards_stop_and_restart() {
    let mut w = standing_walker();
    let mut events = Vec::new();
    let script = |p: usize| match p {
        0..40 => cmd(-0.1, 0.0, 0.0),
        40..43 => cmd(0.0, 0.0, 0.0), // a stop, cancelled before its step lands
        43..60 => cmd(-0.1, 0.0, 0.0),
        60..90 => cmd(0.0, 0.0, 0.0),
        _ => cmd(0.15, 0.0, 0.0),
    };
    for period in 0..130 {
        w.set_command(script(period)).unwrap();
        w.tick(0.1).unwrap();
        assert!(level0_violation(&w) < 1e-9);
        events.extend(w.drain_events());
        if period == 50 {
            assert_ne!(w.reference().phase, Phase::Standing, "the cancelled stop kept walking");
            assert!(w.reference().com[0] < -0.3, "walked backwards: {:?}", w.reference().com);
        }
        if period == 89 {
            assert_eq!(w.reference().phase, Phase::Standing);
        }
    }
    let stops = events.iter().filter(|e| matches!(e, Event::Stopped { .. })).count();
    assert_eq!(stops, 1, "{events:?}");
    let r = w.reference();
    assert_ne!(r.phase, Phase::Standing);
    assert!(r.com_vel[0] > 0.05, "walking forwards again: {:?}", r.com_vel);
}
