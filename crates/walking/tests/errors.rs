//! Bad input: typed errors or clipping, never a panic.
mod common;
use common::*;
use osid_walking::{Footstep, Side, VelocityCommand, Walker, WalkingError, WalkingParams};

type Setter = fn(&mut WalkingParams, f64);

/// Every float field of the parameters, with a setter.
fn fields() -> Vec<(&'static str, Setter)> {
    vec![
        ("com_height", |p, v| p.com_height = v),
        ("gravity", |p, v| p.gravity = v),
        ("mpc_period", |p, v| p.mpc_period = v),
        ("single_support", |p, v| p.single_support = v),
        ("double_support", |p, v| p.double_support = v),
        ("initial_double_support", |p, v| p.initial_double_support = v),
        ("foot_length", |p, v| p.foot_length = v),
        ("foot_width", |p, v| p.foot_width = v),
        ("zmp_margin", |p, v| p.zmp_margin = v),
        ("step_max_forward", |p, v| p.step_max_forward = v),
        ("step_max_backward", |p, v| p.step_max_backward = v),
        ("step_min_width", |p, v| p.step_min_width = v),
        ("step_max_width", |p, v| p.step_max_width = v),
        ("step_nominal_width", |p, v| p.step_nominal_width = v),
        ("step_max_yaw", |p, v| p.step_max_yaw = v),
        ("weight_jerk", |p, v| p.weight_jerk = v),
        ("weight_velocity", |p, v| p.weight_velocity = v),
        ("weight_zmp", |p, v| p.weight_zmp = v),
    ]
}

#[test]
fn nan_inf_and_negative_parameters_are_invalid() {
    let (l, r) = feet();
    for (name, set) in fields() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0] {
            let mut p = WalkingParams::default();
            set(&mut p, bad);
            let e = p.validate().expect_err(name);
            assert!(matches!(e, WalkingError::InvalidParameter { .. }), "{name} = {bad}: {e:?}");
            assert!(Walker::new(p, l, r, [0.0; 2]).is_err());
        }
    }
    assert!(WalkingParams::default().validate().is_ok());
}

#[test]
fn durations_must_be_multiples_of_the_period() {
    for (name, set) in [("single_support", (|p, v| p.single_support = v) as Setter), ("double_support", |p, v| p.double_support = v), ("initial_double_support", |p, v| p.initial_double_support = v)] {
        let mut p = WalkingParams::default();
        set(&mut p, 0.25);
        match p.validate() {
            Err(WalkingError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    let p = WalkingParams { single_support: 0.0, ..Default::default() };
    assert!(p.validate().is_err());
    let p = WalkingParams { horizon: 0, ..Default::default() };
    assert!(p.validate().is_err());
    let p = WalkingParams { zmp_margin: 0.07, ..Default::default() };
    assert!(p.validate().is_err(), "an empty ZMP polygon");
    let p = WalkingParams { step_min_width: 0.35, ..Default::default() };
    assert!(p.validate().is_err(), "min width above the max");
    // other valid timings: no double support, a short initial one
    let p = WalkingParams { double_support: 0.0, initial_double_support: 0.1, ..Default::default() };
    let (l, r) = feet();
    let mut w = Walker::new(p, l, r, [0.0; 2]).unwrap();
    w.set_command(cmd(0.2, 0.0, 0.0)).unwrap();
    for _ in 0..50 {
        w.tick(0.1).unwrap();
    }
    assert!(w.reference().com[0] > 0.5);
}

#[test]
fn non_finite_inputs_are_errors() {
    let (l, r) = feet();
    let nan_foot = Footstep { side: Side::Left, x: f64::NAN, y: 0.0, yaw: 0.0 };
    assert!(matches!(Walker::new(WalkingParams::default(), nan_foot, r, [0.0; 2]), Err(WalkingError::NonFinite { .. })));
    assert!(matches!(Walker::new(WalkingParams::default(), l, r, [f64::INFINITY, 0.0]), Err(WalkingError::NonFinite { .. })));
    let mut w = standing_walker();
    for bad in [f64::NAN, f64::INFINITY] {
        assert!(matches!(w.set_command(cmd(bad, 0.0, 0.0)), Err(WalkingError::NonFinite { .. })));
        assert!(matches!(w.set_command(cmd(0.0, 0.0, bad)), Err(WalkingError::NonFinite { .. })));
        assert!(w.tick(bad).is_err());
        assert!(w.reset_com([bad, 0.0], [0.0; 2], [0.0; 2]).is_err());
    }
    assert!(w.tick(-0.001).is_err());
    assert!(w.tick(0.0).is_err());
    assert!(w.tick(0.2).is_err(), "longer than a period");
    w.tick(0.03).unwrap();
    assert!(matches!(w.tick(0.08), Err(WalkingError::InvalidParameter { name: "dt", .. })), "crosses a boundary");
    // a non-finite footprint is ignored
    let before = w.reference().left;
    w.set_footprint(Side::Left, nan_foot);
    assert_eq!(w.reference().left, before);
    // the walker still works
    w.tick(0.07).unwrap();
}

#[test]
fn commands_beyond_the_step_limits_are_clipped() {
    let mut w = standing_walker();
    let clip = w.set_command(cmd(2.0, -3.0, 5.0)).unwrap().expect("clipped");
    let p = WalkingParams::default();
    assert_eq!(clip.requested, cmd(2.0, -3.0, 5.0));
    let margin = osid_walking::walker::TRANSLATION_MARGIN;
    assert!((clip.applied.vx - margin * p.step_max_forward / 0.8).abs() < 1e-12);
    assert!((clip.applied.vy + margin * (p.step_max_width - p.step_min_width) / 1.6).abs() < 1e-12);
    assert!((clip.applied.wz - p.step_max_yaw / 0.8).abs() < 1e-12);
    assert!((w.set_command(cmd(-2.0, 0.0, 0.0)).unwrap().unwrap().applied.vx + margin * p.step_max_backward / 0.8).abs() < 1e-12);
    assert_eq!(w.set_command(VelocityCommand { vx: 0.2, vy: 0.0, wz: 0.1 }).unwrap(), None);
    // walking at the clipped maximum keeps every constraint and tracks the clipped speed
    w.set_command(cmd(2.0, 0.0, 0.0)).unwrap();
    for _ in 0..150 {
        w.tick(0.1).unwrap();
        assert!(w.mpc().hqp_solution().slack_norms[1] < 1.0, "the walk diverges");
    }
    let r = w.reference();
    let v = 0.9 * p.step_max_forward / 0.8;
    assert!((r.com[0] - (r.left.x + r.right.x) / 2.0).abs() < 0.3, "the CoM stays with the feet");
    assert!((r.com[0] - v * 15.0).abs() < 0.5, "{:?} after 15 s at {v} m/s", r.com);
    assert!(level0_violation(&w) < 1e-9);
}

#[test]
fn random_parameters_never_panic() {
    let (l, r) = feet();
    let mut seed = 12345u64;
    let mut rnd = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 4.0 - 1.0
    };
    let (mut ok, mut err) = (0, 0);
    for _ in 0..300 {
        let mut p = WalkingParams::default();
        let fs = fields();
        let (_, set) = fs[(rnd().abs() * 17.0) as usize % fs.len()];
        set(&mut p, rnd());
        p.horizon = [1usize, 2, 5, 16, 30][(rnd().abs() * 4.0) as usize % 5];
        match Walker::new(p, l, r, [0.0; 2]) {
            Ok(mut w) => {
                ok += 1;
                w.set_command(cmd(rnd(), rnd(), rnd())).unwrap();
                for _ in 0..30 {
                    if w.tick(w.params().mpc_period).is_err() {
                        break;
                    }
                }
            }
            Err(_) => err += 1,
        }
    }
    println!("{ok} valid, {err} rejected");
    assert!(ok > 0 && err > 0);
}
