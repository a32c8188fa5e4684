//! M-stop bounds (4.14)–(4.17) against closed-loop stops in the native simulator: hrp2c with
//! its joints braked (the simulator's kinematic mode holds every joint acceleration at zero,
//! the free flyer follows the dynamics with contacts) slides forward at speed `v` on a floor of
//! friction 1.5, its soles stop, and it rotates about the soles' front edge. From under the
//! energy bound `v_crit` it stays up; the speed at which it really tips, found by bisection, lies
//! between `v_crit` and the angular-momentum estimate (the bound is conservative, §4.6.3).
mod common;
use common::*;
use nalgebra::Vector3;
use osid_rbd::{Data, Model};
use osid_sim::{ControlMode, Scene, SimOptions, Simulator};
use osid_stability::mstop;

/// The CoM relative to the soles' front edge, `(x0, z0)`, the edge's world point, the mass and
/// the inertia about the edge (from the kinetic energy of a unit rotation about it).
fn geometry(model: &Model, q: &[f64]) -> (f64, f64, f64, f64) {
    let mut data = Data::new(model);
    let com = osid_rbd::center_of_mass(model, &mut data, q, None, None).unwrap();
    osid_rbd::update_frame_placements(model, &mut data);
    let edge = data.oMf[model.frame_id("r_sole_fl").unwrap()].translation;
    let (x0, z0) = (edge.x - com.x, com.z - edge.z);
    // unit pitch rate about the edge line (y axis through the edge): base velocity ω × (p − e)
    let base = Vector3::new(q[0], q[1], q[2]);
    let lin = Vector3::y().cross(&(base - Vector3::new(edge.x, base.y, edge.z)));
    let mut v = vec![0.0; model.nv];
    v[..3].copy_from_slice(lin.as_slice());
    v[4] = 1.0;
    let t = osid_rbd::kinetic_energy(model, &mut data, q, &v).unwrap();
    (x0, z0, model.total_mass(), 2.0 * t)
}

/// Whether the braked robot, sliding at `speed`, tips over within 2.5 s.
fn tips(model: &Model, q0: &[f64], speed: f64) -> bool {
    let options = SimOptions { mode: ControlMode::Kinematic, substeps: 2, ..Default::default() };
    let mut sim = Simulator::new(model.clone(), &Scene::flat(1.5), options).unwrap();
    let mut v = vec![0.0; model.nv];
    v[0] = speed;
    sim.set_state(q0, &v).unwrap();
    let u = vec![0.0; sim.n_actuated()];
    for _ in 0..2500 {
        sim.step(&u).unwrap();
        let r = osid_rbd::spatial::quat_to_matrix(sim.q()[3], sim.q()[4], sim.q()[5], sim.q()[6]);
        if r[(2, 2)] < 0.5 {
            return true;
        }
    }
    false
}

#[test]
fn a_stop_under_the_bound_stays_up_and_the_real_tipping_speed_is_above_it() {
    let model = hrp2c();
    for (name, q0) in [("straight", hrp2c_straight(&model)), ("crouched", hrp2c_crouched(&model, 0.6))] {
        let (x0, z0, m, i_edge) = geometry(&model, &q0);
        let v_crit = mstop::critical_speed(x0, z0).unwrap();
        let v_mom = mstop::critical_speed_momentum(x0, z0, m, i_edge).unwrap();
        assert!(!tips(&model, &q0, 0.95 * v_crit), "{name}: tipped under the bound {v_crit:.3} m/s");
        let (mut lo, mut hi) = (0.95 * v_crit, 2.0 * v_mom);
        assert!(tips(&model, &q0, hi), "{name}: did not tip at {hi:.3} m/s");
        for _ in 0..6 {
            let mid = 0.5 * (lo + hi);
            if tips(&model, &q0, mid) { hi = mid } else { lo = mid }
        }
        let v_sim = 0.5 * (lo + hi);
        println!(
            "{name}: x0 {x0:.4} m, z0 {z0:.4} m, bound v_crit {v_crit:.3} m/s (4.17), momentum estimate {v_mom:.3} m/s, simulated tipping {v_sim:.3} ± {:.3} m/s",
            0.5 * (hi - lo)
        );
        assert!(v_sim >= v_crit, "{name}: the bound {v_crit:.3} is not conservative (tips at {v_sim:.3})");
        assert!((v_sim - v_mom).abs() <= 0.05 * v_mom, "{name}: tips at {v_sim:.3}, the momentum estimate is {v_mom:.3}");
    }
}
