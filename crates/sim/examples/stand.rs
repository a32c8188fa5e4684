//! hrp2c standing for 2 s on flat ground with a joint PD + gravity compensation; prints the
//! contact forces by body and the ankle wrenches. `cargo run --release -p osid-sim --example stand`
use osid_rbd::{Model, UrdfOptions};
use osid_sim::*;

fn main() -> Result<()> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer: true, ..Default::default() })?;
    let scene = Scene::from_file(root.join("crates/sim/scenes/flat.toml"))?;
    let mut q0 = osid_rbd::neutral(&model);
    q0[2] = 0.705;
    let mut data = model.create_data();
    let (kp, kd): (Vec<f64>, Vec<f64>) = (2..model.njoints)
        .map(|j| if model.names[j].contains("LEG") || model.names[j].contains("CHEST") { (3000.0, 30.0) } else { (100.0, 2.0) })
        .unzip();
    let mut sim = Simulator::new(model.clone(), &scene, SimOptions::default())?;
    sim.set_state(&q0, &vec![0.0; model.nv])?;
    let zero = vec![0.0; model.nv];
    sim.rollout(
        2000,
        |_, q, v, u| {
            let g = osid_rbd::rnea(&model, &mut data, q, &zero, &zero, None).unwrap();
            for i in 0..u.len() {
                u[i] = g[6 + i] + kp[i] * (q0[7 + i] - q[7 + i]) - kd[i] * v[6 + i];
            }
        },
        |info| {
            if info.step % 500 == 0 {
                println!("t = {:.1} s: {} contacts, {} PGS sweeps", info.time, info.contacts, info.solver_iterations);
            }
            true
        },
    )?;
    for (body, f) in sim.contact_forces_by_body() {
        println!("{body}: f = [{:.2}, {:.2}, {:.2}] N", f.x, f.y, f.z);
    }
    for fr in ["r_ankle", "l_ankle"] {
        let w = sim.ankle_wrench(fr)?;
        println!("{fr}: force {:.2?} torque {:.3?}", w.linear.as_slice(), w.angular.as_slice());
    }
    println!("corners {:?}", sim.touching_corners(&["r_sole_fl", "r_sole_fr", "r_sole_bl", "r_sole_br"])?);
    Ok(())
}
