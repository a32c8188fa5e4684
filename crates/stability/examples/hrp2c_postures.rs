//! The CHIMP tools (§4.6) on hrp2c postures taken from closed-loop runs in the native simulator:
//! standing (reach.toml at 0.3 s), seated (armchair.toml at its end) and on the ladder
//! (ladder.toml at 6 s). For each: the support polygon of the plant's sensed contact points
//! (ground projection), the CoM's static margin (4.22) and the most stable point (4.23) by the
//! LP and by the gradient method (4.24), the posture's mobility (4.10) beside `nv − rank J_c`,
//! and the M-stop bounds (4.17), (4.21) forward and backward.
//!
//!   cargo run --release -p osid-stability --example hrp2c_postures [-- standing|armchair|ladder]
use nalgebra::Vector2;
use osid_rbd::{Data, FrameKind, Model};
use osid_scenario::{Scenario, Session, SessionOptions};
use osid_stability::{ContactJoint, GradientOptions, SupportPolygon, chebyshev_centre, gradient_balance_point, mstop, posture_mobility};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let which: Vec<String> = std::env::args().skip(1).collect();
    for (name, file, t) in [("standing", "reach.toml", Some(0.3)), ("armchair", "armchair.toml", None), ("ladder", "ladder.toml", Some(6.0))] {
        if !which.is_empty() && !which.iter().any(|w| w == name) {
            continue;
        }
        let sc = Scenario::from_file(root.join("scenarios").join(file))?;
        let mut session = Session::new(sc, SessionOptions { duration: t, ..Default::default() })?;
        while session.step()? {}
        report(name, &session)?;
    }
    Ok(())
}

/// Sensed contact points (force above 1 N) grouped by the robot body they act on.
fn support_points(session: &Session) -> BTreeMap<usize, Vec<[f64; 3]>> {
    let mut by_body: BTreeMap<usize, Vec<[f64; 3]>> = BTreeMap::new();
    for c in session.plant().contacts().unwrap_or(&[]) {
        if c.force.norm() > 1.0 {
            by_body.entry(c.joint).or_default().push([c.point.x, c.point.y, c.point.z]);
        }
    }
    by_body
}

/// A body touching at three or more points is welded; at one or two, each point is a ball joint
/// (its body frame stands for it).
fn contact_joints(model: &Model, bodies: &BTreeMap<usize, Vec<[f64; 3]>>) -> Vec<ContactJoint> {
    let frame_of = |j: usize| model.frames.iter().find(|f| f.parent_joint == j && f.kind == FrameKind::Body).map(|f| f.name.clone());
    bodies
        .iter()
        .filter_map(|(&j, pts)| frame_of(j).map(|f| if pts.len() >= 3 { vec![ContactJoint::Weld(f)] } else { vec![ContactJoint::Point(f); pts.len()] }))
        .flatten()
        .collect()
}

fn report(name: &str, session: &Session) -> Result<(), Box<dyn std::error::Error>> {
    let model = session.model();
    let bodies = support_points(session);
    let pts: Vec<[f64; 2]> = bodies.values().flatten().map(|p| [p[0], p[1]]).collect();
    let poly = SupportPolygon::hull(&pts)?;
    let mut data = Data::new(model);
    let com = osid_rbd::center_of_mass(model, &mut data, session.q(), None, None)?;
    let c = Vector2::new(com.x, com.y);
    let lp = chebyshev_centre(&poly)?;
    let t0 = std::time::Instant::now();
    let gm = gradient_balance_point(&poly, &GradientOptions::default())?;
    let t_grad = t0.elapsed();
    let joints = contact_joints(model, &bodies);
    let mob = posture_mobility(model, session.q(), &joints)?;
    let ground = bodies.values().flatten().map(|p| p[2]).fold(f64::INFINITY, f64::min);
    let z0 = com.z - ground;
    println!("{name} at t = {:.2} s: {} sensed points on {} bodies, support polygon {} vertices, area {:.4} m²", session.time(), pts.len(), bodies.len(), poly.vertices().len(), poly.area());
    println!("  CoM ({:.3}, {:.3}, {:.3}) m, static margin C = {:.4} m (4.22)", com.x, com.y, com.z, poly.margin(c));
    println!("  most stable point: LP ({:.4}, {:.4}) C = {:.4} m in {} iterations; gradient ({:.4}, {:.4}) C = {:.4} m in {} iterations ({:?})", lp.point.x, lp.point.y, lp.margin, lp.iterations, gm.point.x, gm.point.y, gm.margin, gm.iterations, t_grad);
    println!("  mobility (4.10): Grübler {} with {} contact joints; nv − rank J_c = {}", mob.grubler, joints.len(), mob.instantaneous);
    if poly.margin(c) >= 0.0 {
        let fwd = mstop::speed_limit(&poly, c, z0, Vector2::new(1.0, 0.0))?;
        let back = mstop::speed_limit(&poly, c, z0, Vector2::new(-1.0, 0.0))?;
        println!("  M-stop speed limits (4.17): forward {fwd:.3} m/s, backward {back:.3} m/s; the thesis's heuristic v_crit/3: {:.3} m/s", fwd.min(back) / 3.0);
        let rear = poly.vertices().iter().map(|v| v.x).fold(f64::INFINITY, f64::min);
        println!("  initial acceleration limit (4.21): {:.2} m/s² forward", mstop::acceleration_limit(com.x - rear, z0)?);
    } else {
        println!("  the CoM is outside the ground projection of the contacts: the posture hangs on its upper contacts");
    }
    Ok(())
}
