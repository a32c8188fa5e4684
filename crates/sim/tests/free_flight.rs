//! Free flight of a tumbling hrp2c (no gravity, no contact, zero torques): momentum and energy.
mod common;
use common::*;
use osid_sim::*;

/// Runs 10 s at 1 ms; returns (max relative momentum error, max relative energy drift).
fn run(integrator: Integrator) -> (f64, f64, f64) {
    let model = hrp2c(true);
    let opts = SimOptions { gravity: Some([0.0; 3]), integrator, ..Default::default() };
    let mut sim = Simulator::new(model.clone(), &Scene::empty(), opts).unwrap();
    let mut q = hrp2c_standing_q(&model);
    for i in 7..model.nq {
        q[i] = 0.3 * (((i * 7) % 5) as f64 - 2.0) / 2.0;
    }
    let mut v = vec![0.0; model.nv];
    v[0] = 0.2;
    v[1] = -0.1;
    v[3] = 0.8; // tumbling base
    v[4] = -0.5;
    v[5] = 1.2;
    for i in 6..model.nv {
        v[i] = 0.5 * (((i * 3) % 7) as f64 - 3.0) / 3.0;
    }
    sim.set_state(&q, &v).unwrap();
    let h0 = sim.momentum().unwrap().to_vec6();
    let e0 = sim.energy().unwrap();
    let mut max_h: f64 = 0.0;
    let mut max_e: f64 = 0.0;
    let tau = vec![0.0; sim.n_actuated()];
    for k in 0..10_000 {
        sim.step(&tau).unwrap();
        if k % 10 == 9 {
            let h = sim.momentum().unwrap().to_vec6();
            max_h = max_h.max((h - h0).amax() / h0.amax());
            max_e = max_e.max((sim.energy().unwrap() - e0).abs() / e0.abs());
        }
    }
    (max_h, max_e, e0)
}

#[test]
fn free_flight_momentum_and_energy() {
    let (h_rk, e_rk, e0) = run(Integrator::Rk4WhenContactFree);
    println!("free flight 10 s, 1 ms, RKMK4: max rel. momentum error {h_rk:.2e}, max rel. energy drift {e_rk:.2e} (E0 = {e0:.4} J)");
    let (h_se, e_se, _) = run(Integrator::SemiImplicitEuler);
    println!("free flight 10 s, 1 ms, semi-implicit Euler: max rel. momentum error {h_se:.2e}, max rel. energy drift {e_se:.2e}");
    assert!(h_rk <= 1e-9, "{h_rk}");
    assert!(e_rk <= 1e-5, "{e_rk}");
    // Semi-implicit Euler is first order: documented bound (README), not the 1e-5 target.
    assert!(e_se <= 5e-2 && h_se <= 5e-2);
}
