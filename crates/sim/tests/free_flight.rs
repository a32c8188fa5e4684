//! Free flight of a tumbling hrp2c (no gravity, no contact, zero torques): momentum and energy.
mod common;
use common::*;
use osid_sim::*;

/// Runs 10 s at the step `dt`; returns (max relative momentum error, max relative energy drift, E0).
fn run(integrator: Integrator, dt: f64) -> (f64, f64, f64) {
    let model = hrp2c(true);
    let opts = SimOptions { gravity: Some([0.0; 3]), integrator, dt, ..Default::default() };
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
    let steps = (10.0 / dt).round() as usize;
    let every = (0.01 / dt).round() as usize;
    for k in 0..steps {
        sim.step(&tau).unwrap();
        if k % every == every - 1 {
            let h = sim.momentum().unwrap().to_vec6();
            max_h = max_h.max((h - h0).amax() / h0.amax());
            max_e = max_e.max((sim.energy().unwrap() - e0).abs() / e0.abs());
        }
    }
    (max_h, max_e, e0)
}

#[test]
fn free_flight_momentum_and_energy() {
    let (h_rk, e_rk, e0) = run(Integrator::Rk4WhenContactFree, 1e-3);
    println!("free flight 10 s, 1 ms, RKMK4: max rel. momentum error {h_rk:.2e}, max rel. energy drift {e_rk:.2e} (E0 = {e0:.4} J)");
    let (h_se, e_se, _) = run(Integrator::SemiImplicitEuler, 1e-3);
    println!("free flight 10 s, 1 ms, semi-implicit Euler: max rel. momentum error {h_se:.2e}, max rel. energy drift {e_se:.2e}");
    let (h_se2, e_se2, _) = run(Integrator::SemiImplicitEuler, 5e-4);
    println!("free flight 10 s, 0.5 ms, semi-implicit Euler: max rel. momentum error {h_se2:.2e}, max rel. energy drift {e_se2:.2e}");
    assert!(h_rk <= 1e-9, "{h_rk}");
    assert!(e_rk <= 1e-5, "{e_rk}");
    // Semi-implicit Euler is first order: bounded (README: momentum 3.5e-2, energy 5.7e-2 at 1 ms),
    // not the 1e-5 target, and a step halved divides both errors by at least 1.5 (measured 3.3;
    // 1 ms is not yet in the asymptotic regime of the ratio 2).
    assert!(e_se <= 8e-2 && h_se <= 8e-2, "{e_se} {h_se}");
    for (a, b, what) in [(e_se, e_se2, "energy"), (h_se, h_se2, "momentum")] {
        assert!(a / b >= 1.5, "{what}: error ratio 1 ms / 0.5 ms = {} (first order: ≥ 2 asymptotically)", a / b);
    }
}
