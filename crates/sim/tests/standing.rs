//! hrp2c standing on flat ground for 10 s under a joint PD around the initial posture plus
//! gravity compensation (g(q) from RNEA at zero velocity/acceleration), in both backends.
mod common;
use common::*;
use osid_sim::*;

const CORNERS: [&str; 8] = ["r_sole_fl", "r_sole_fr", "r_sole_bl", "r_sole_br", "l_sole_fl", "l_sole_fr", "l_sole_bl", "l_sole_br"];

fn upright(q: &[f64]) -> f64 {
    // z component of the base z axis.
    let r = osid_rbd::spatial::quat_to_matrix(q[3], q[4], q[5], q[6]);
    r[(2, 2)]
}

#[test]
fn hrp2c_stands_native() {
    let model = hrp2c(true);
    let q0 = hrp2c_standing_q(&model);
    let mg = model.total_mass() * 9.81;
    let mut sim = Simulator::new(model.clone(), &Scene::flat(0.8), SimOptions::default()).unwrap();
    sim.set_state(&q0, &vec![0.0; model.nv]).unwrap();
    let mut pd = Pd::new(&model, &q0);
    let mut sum_fn = 0.0;
    let mut n_avg = 0;
    let mut max_iter = 0;
    let steps = 10_000;
    sim.rollout(
        steps,
        |_, q, v, tau| pd.torque(q, v, tau),
        |info| {
            max_iter = max_iter.max(info.solver_iterations);
            true
        },
    )
    .unwrap();
    // Average over a last extra second.
    let mut tau = vec![0.0; sim.n_actuated()];
    for _ in 0..1000 {
        pd.torque(&sim.q().to_vec(), &sim.v().to_vec(), &mut tau);
        sim.step(&tau).unwrap();
        sum_fn += sim.contacts().iter().map(|c| c.normal_force()).sum::<f64>();
        n_avg += 1;
    }
    let fn_avg = sum_fn / n_avg as f64;
    let rel = (fn_avg - mg).abs() / mg;
    let corners = sim.touching_corners(&CORNERS).unwrap();
    let wr = sim.ankle_wrench("r_ankle").unwrap();
    let wl = sim.ankle_wrench("l_ankle").unwrap();
    println!(
        "native standing 11 s: base z {:.5} (start 0.705), upright {:.6}, Σf_n = {fn_avg:.3} N vs m g = {mg:.3} N (rel. err {rel:.2e}), contacts {}, max PGS sweeps {max_iter}",
        sim.q()[2],
        upright(sim.q()),
        sim.contacts().len()
    );
    println!("  corners touching {corners:?}; ankle wrenches r {:?} l {:?}", wr.linear.as_slice(), wl.linear.as_slice());
    assert!(sim.q()[2] > 0.65 && upright(sim.q()) > 0.99);
    assert!(rel < 0.005);
    assert!(corners.iter().all(|&c| c));
    assert!(((wr.linear.z + wl.linear.z) - mg).abs() / mg < 0.02);
}

#[test]
fn hrp2c_stands_rapier() {
    let model = hrp2c(true);
    let q0 = hrp2c_standing_q(&model);
    let mg = model.total_mass() * 9.81;
    let mut sim = RapierSim::new(model.clone(), &Scene::flat(0.8), RapierOptions::default()).unwrap();
    sim.set_state(&q0, &vec![0.0; model.nv]).unwrap();
    let mut pd = Pd::new(&model, &q0);
    let mut tau = vec![0.0; sim.n_actuated()];
    let mut sum_fn = 0.0;
    let steps = 10_000;
    for k in 0..steps + 1000 {
        pd.torque(&sim.q().to_vec(), &sim.v().to_vec(), &mut tau);
        sim.step(&tau).unwrap();
        if k >= steps {
            sum_fn += sim.contacts().iter().map(|c| c.force.dot(&c.normal)).sum::<f64>();
        }
    }
    let fn_avg = sum_fn / 1000.0;
    let rel = (fn_avg - mg).abs() / mg;
    let bodies: std::collections::BTreeSet<usize> = sim.contacts().iter().map(|c| c.joint).collect();
    println!(
        "rapier standing 11 s: base z {:.5}, upright {:.6}, Σf_n = {fn_avg:.3} N vs m g = {mg:.3} N (rel. err {rel:.2e}), {} contact points on bodies {:?}",
        sim.q()[2],
        upright(sim.q()),
        sim.contacts().len(),
        bodies.iter().map(|j| &model.names[*j]).collect::<Vec<_>>()
    );
    assert!(sim.q()[2] > 0.65 && upright(sim.q()) > 0.99);
    assert!(rel < 0.005);
}
