//! What the stack reads: the phases and the step in progress per tick, the plan's footsteps,
//! events in order, footprints the stack corrects, measured-CoM resets.
mod common;
use common::*;
use osid_walking::{Event, Footstep, Phase, Side};

#[test]
fn phases_swing_and_plan_follow_the_schedule() {
    let mut w = standing_walker();
    assert_eq!(w.reference().phase, Phase::Standing);
    assert!(w.reference().swing.is_none() && w.plan().footsteps.is_empty());
    w.set_command(cmd(0.2, 0.0, 0.0)).unwrap();
    let (mut lifts, mut lands) = (0, 0);
    for tick in 0..6000 {
        let r = *w.tick(0.001).unwrap();
        if r.t > 0.1 + 1e-9 {
            let s = r.swing.expect("a step is in progress while walking");
            let expected = if r.t < s.t_lift - 1e-9 { Phase::Double } else { Phase::Single { stance: s.side.other() } };
            assert_eq!(r.phase, expected, "t = {}", r.t);
            assert!(s.t_land - s.t_lift > 0.69 && s.t_land > r.t);
            assert_eq!(s.from, if s.side == Side::Left { r.left } else { r.right });
            assert!(w.plan().footsteps.len() >= 2, "two footsteps planned ahead");
            assert_eq!(w.plan().footsteps[0].side, s.side);
            assert_eq!(w.plan().footsteps[0].position(), s.to.position());
        }
        for e in w.drain_events() {
            match e {
                Event::Lift { t, .. } => {
                    lifts += 1;
                    assert!((t - r.t).abs() < 1e-9);
                }
                Event::Land { side, at, t } => {
                    lands += 1;
                    assert_eq!(at.side, side);
                    assert_eq!(if side == Side::Left { r.left } else { r.right }, at);
                    assert!((t - r.t).abs() < 1e-9 && lands <= lifts);
                }
                Event::Stopped { .. } => panic!("no stop at tick {tick}"),
            }
        }
        assert_eq!(w.plan().zmp.len(), 16);
        assert_eq!(w.plan().com.len(), 16);
    }
    assert!(lifts >= 7 && lands >= 6, "{lifts} lifts, {lands} landings in 6 s");
}

#[test]
fn a_corrected_footprint_is_where_later_plans_start() {
    let mut w = standing_walker();
    w.set_command(cmd(0.2, 0.0, 0.0)).unwrap();
    let mut landed = None;
    while landed.is_none() {
        w.tick(0.01).unwrap();
        landed = w.drain_events().find_map(|e| if let Event::Land { side, at, .. } = e { Some((side, at)) } else { None });
    }
    let (side, at) = landed.unwrap();
    let real = Footstep { x: at.x - 0.02, y: at.y + 0.01, yaw: at.yaw + 0.05, ..at };
    w.set_footprint(side, real);
    assert_eq!(if side == Side::Left { w.reference().left } else { w.reference().right }, real);
    w.tick(0.1).unwrap();
    // the next footstep is within reach of the corrected one, in its (turned) frame
    let next = w.plan().footsteps[0];
    let (s, c) = real.yaw.sin_cos();
    let d = [next.x - real.x, next.y - real.y];
    let lateral = -s * d[0] + c * d[1];
    let p = w.params().clone();
    assert!(next.side.sign() * lateral >= p.step_min_width - 1e-9);
    assert!((next.yaw - real.yaw).abs() <= p.step_max_yaw + 1e-12);
    assert!(level0_violation(&w) < 1e-9);
}

#[test]
fn a_measured_com_is_where_the_reference_continues() {
    let mut w = standing_walker();
    w.set_command(cmd(0.2, 0.0, 0.0)).unwrap();
    for _ in 0..250 {
        w.tick(0.01).unwrap();
    }
    let r = *w.reference();
    let com = [r.com[0] + 0.01, r.com[1] - 0.005];
    w.reset_com(com, r.com_vel, r.com_acc).unwrap();
    assert_eq!(w.reference().com, com);
    let next = *w.tick(0.001).unwrap();
    assert!((next.com[0] - com[0] - r.com_vel[0] * 0.001).abs() < 1e-5);
    // 9 more ms, so that 10 ms ticks land on the period boundaries again
    for _ in 0..9 {
        w.tick(0.001).unwrap();
    }
    for _ in 0..300 {
        w.tick(0.01).unwrap();
        assert!(level0_violation(&w) < 1e-9);
    }
}
