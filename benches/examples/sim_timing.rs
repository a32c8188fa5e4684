//! osid-sim's side of `benches/compare_mujoco.py`: the native simulator's step on hrp2c standing
//! on two feet (8 contact points, 1 ms) under the benches' joint PD + gravity compensation, as
//! `sim_step/native` of `benches/benches/sim.rs` times it, printed as one JSON line so that the
//! driver can alternate it with MuJoCo round by round.
//!
//! ```sh
//! cargo run --release -p osid-benches --example sim_timing -- [--batches 50] [--steps 200] [--settle 3000] [--tol-velocity 1e-9]
//! ```
//! The figure is the median over `--batches` batches of the mean time per step of `--steps`
//! steps, after `--settle` steps (3 s) in which the contacts settle, with the mean PGS sweeps per
//! step and the share of steps the sticking polish solved (`--tol-velocity 0`: without it).
use osid_benches::{StandingPd, hrp2c};
use osid_sim::{Scene, SimOptions, Simulator};
use std::time::Instant;

fn arg(args: &[String], name: &str, default: usize) -> usize {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (batches, steps, settle) = (arg(&args, "--batches", 50), arg(&args, "--steps", 200), arg(&args, "--settle", 3000));
    let model = hrp2c();
    let mut q = osid_rbd::neutral(&model);
    q[2] = 0.705;
    let mut v = vec![0.0; model.nv];
    let mut opts = SimOptions::default();
    if let Some(t) = args.iter().position(|a| a == "--tol-velocity").and_then(|i| args.get(i + 1)) {
        opts.contact.pgs.tol_velocity = t.parse().expect("--tol-velocity: a number (m/s)");
    }
    let mut sim = Simulator::new(model.clone(), &Scene::flat(0.8), opts).expect("simulator");
    sim.set_state(&q, &v).expect("state");
    let mut pd = StandingPd::new(&model, &q);
    let mut tau = vec![0.0; sim.n_actuated()];
    let mut step = |sim: &mut Simulator, q: &mut Vec<f64>, v: &mut Vec<f64>| {
        pd.torque(q, v, &mut tau);
        sim.step(&tau).expect("step");
        q.copy_from_slice(sim.q());
        v.copy_from_slice(sim.v());
    };
    for _ in 0..settle {
        step(&mut sim, &mut q, &mut v);
    }
    let contacts = sim.contacts().len();
    let (mut sweeps, mut polished) = (0usize, 0usize);
    let mut us: Vec<f64> = (0..batches)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..steps {
                step(&mut sim, &mut q, &mut v);
                sweeps += sim.info().solver_iterations;
                polished += sim.info().solver_polished as usize;
            }
            t0.elapsed().as_secs_f64() * 1e6 / steps as f64
        })
        .collect();
    us.sort_by(f64::total_cmp);
    let n = (batches * steps) as f64;
    let (sweeps, polished) = (sweeps as f64 / n, polished as f64 / n);
    println!("{{\"us\": {:.4}, \"contacts\": {contacts}, \"base_z\": {:.4}, \"pgs_sweeps\": {sweeps:.2}, \"polished\": {polished:.3}}}", us[us.len() / 2], q[2]);
}
