//! Prints a walk planned by the pattern generator alone: every 0.1 s the CoM, the ZMP and the
//! phase, and every lift-off and landing.
//! `cargo run -p osid-walking --example plan [vx] [wz] [weight_zmp] [weight_velocity]`.
use osid_walking::{Footstep, Side, VelocityCommand, Walker, WalkingParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |k: usize, d: f64| std::env::args().nth(k).and_then(|s| s.parse().ok()).unwrap_or(d);
    let (vx, wz) = (arg(1, 0.25), arg(2, 0.0));
    let d = WalkingParams::default();
    let (wzmp, wvel) = (arg(3, d.weight_zmp), arg(4, d.weight_velocity));
    let params = WalkingParams { com_height: 0.84, step_nominal_width: 0.19, weight_zmp: wzmp, weight_velocity: wvel, ..d };
    let left = Footstep { side: Side::Left, x: 0.015, y: 0.095, yaw: 0.0 };
    let right = Footstep { side: Side::Right, x: 0.015, y: -0.095, yaw: 0.0 };
    let mut w = Walker::new(params, left, right, [0.015, 0.0])?;
    w.set_command(VelocityCommand { vx, vy: 0.0, wz })?;
    let dt = 1e-3;
    for k in 0..6000 {
        let r = *w.tick(dt)?;
        if k % 100 == 0 {
            println!("t {:.2}  com ({:.3}, {:.3}) vel ({:.3}, {:.3})  zmp ({:.3}, {:.3})  {:?}", r.t, r.com[0], r.com[1], r.com_vel[0], r.com_vel[1], r.zmp[0], r.zmp[1], r.phase);
        }
        for e in w.drain_events() {
            println!("    {e:?}");
        }
        if k == 4000 {
            w.set_command(VelocityCommand::default())?;
        }
    }
    Ok(())
}
