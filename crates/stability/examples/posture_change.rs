//! The four-limb to two-limb posture change (§4.6.2, part 1) with hrp2c's dimensions: the torso
//! (waist and chest at q = 0) on its elbows and knees, pitched forward, free to rise; the elbows are moved
//! back in 2 cm steps, the torso pose solved each time by the feasibility descent (4.11)–(4.13),
//! until the CoM is 1 cm inside the rear support (knees and toes). Prints each step.
//!
//!   cargo run --release -p osid-stability --example posture_change
use nalgebra::{Vector2, Vector3, Vector4};
use osid_rbd::{Data, Model, UrdfOptions};
use osid_stability::posture_change::{BackwardMotion, LimbPosture, move_frontal_back};
use osid_stability::SupportPolygon;
use std::path::PathBuf;

/// A joint's origin in the base (BODY) frame at q = 0.
fn origin(model: &Model, data: &Data, joint: &str) -> Vector3<f64> {
    data.oMi[model.joint_id(joint).unwrap()].translation - data.oMi[1].translation
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer: true, ..Default::default() })?;
    let q = osid_rbd::neutral(&model);
    let mut data = Data::new(&model);
    let com = osid_rbd::center_of_mass(&model, &mut data, &q, None, None)? - data.oMi[1].translation;
    // shoulders (front), hips (rear); arm = shoulder → elbow, thigh = hip → knee
    let attach: Vec<Vector3<f64>> = ["RARM_JOINT0", "LARM_JOINT0", "RLEG_JOINT0", "LLEG_JOINT0"].iter().map(|j| origin(&model, &data, j)).collect();
    let arm = (origin(&model, &data, "RARM_JOINT3") - attach[0]).norm();
    let thigh = (origin(&model, &data, "RLEG_JOINT3") - origin(&model, &data, "RLEG_JOINT2")).norm();
    // the four-limb posture: the torso pitched forward by 1.2 rad at 0.45 m, the limbs reaching
    // down and slightly outward; the elbows and knees where those limbs end
    let mut posture = LimbPosture { attach, targets: vec![Vector3::zeros(); 4], lengths: vec![arm, arm, thigh, thigh], torso_fixed: Vector3::zeros(), free_axis: Vector3::z() };
    let start = Vector4::new(0.45, 0.0, 1.2, 0.0);
    let down = [Vector3::new(0.8, -0.1, -0.6), Vector3::new(0.8, 0.1, -0.6), Vector3::new(0.35, -0.1, -1.0), Vector3::new(0.35, 0.1, -1.0)];
    for i in 0..4 {
        posture.targets[i] = posture.attachment(i, &start) + posture.lengths[i] * down[i].normalize();
    }
    // rear support: the knees and the toes 0.3 m behind them (the shins on the ground)
    let k = &posture.targets;
    let rear = SupportPolygon::hull(&[[k[2].x, k[2].y], [k[3].x, k[3].y], [k[2].x - 0.3, k[2].y], [k[3].x - 0.3, k[3].y]])?;
    println!("hrp2c dimensions: arm {arm:.3} m, thigh {thigh:.3} m, CoM in the torso frame ({:.3}, {:.3}, {:.3}) m", com.x, com.y, com.z);
    let motion = BackwardMotion { frontal: vec![0, 1], direction: Vector2::new(-1.0, 0.0), step: 0.02, margin: 0.01, max_steps: 40 };
    let plan = move_frontal_back(&posture, start, com, &rear, &motion)?;
    for s in &plan.steps {
        let x = s.torso.x;
        println!(
            "  elbows back {:.2} m: torso height {:.3} m, roll {:.3} pitch {:.3} yaw {:.3} rad, residual {:.1e} m in {} iterations, CoM margin {:+.3} m",
            s.shift, x[0], x[1], x[2], x[3], s.torso.residual, s.torso.iterations, s.com_margin
        );
    }
    println!("  {:?}", plan.status);
    Ok(())
}
