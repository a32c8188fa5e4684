//! Simulator throughput: hrp2c standing on two feet (8 contact points) on flat ground at 1 ms,
//! under a joint PD + gravity-compensation controller (as in crates/sim/tests/standing.rs).
//! Reports the time per 1 ms step; steps/s = 1e9 / ns, real-time factor = steps/s / 1000.
//! Groups: `sim_step/native`, `sim_step/rapier`.
use criterion::{Criterion, criterion_group, criterion_main};
use osid_benches::{StandingPd as Pd, hrp2c};
use osid_sim::{RapierOptions, RapierSim, Scene, SimOptions, Simulator};
use std::hint::black_box;

fn bench_sim(c: &mut Criterion) {
    let model = hrp2c();
    let mut q0 = osid_rbd::neutral(&model);
    q0[2] = 0.705;
    let v0 = vec![0.0; model.nv];
    let mut g = c.benchmark_group("sim_step");
    {
        let mut sim = Simulator::new(model.clone(), &Scene::flat(0.8), SimOptions::default()).unwrap();
        sim.set_state(&q0, &v0).unwrap();
        let mut pd = Pd::new(&model, &q0);
        let mut tau = vec![0.0; sim.n_actuated()];
        let (mut q, mut v) = (q0.clone(), v0.clone());
        for _ in 0..200 {
            pd.torque(&q, &v, &mut tau);
            sim.step(&tau).unwrap();
            q.copy_from_slice(sim.q());
            v.copy_from_slice(sim.v());
        }
        assert_eq!(sim.contacts().len(), 8);
        g.bench_function("native", |b| {
            b.iter(|| {
                pd.torque(&q, &v, &mut tau);
                black_box(sim.step(black_box(&tau)).unwrap());
                q.copy_from_slice(sim.q());
                v.copy_from_slice(sim.v());
            })
        });
    }
    {
        let mut sim = RapierSim::new(model.clone(), &Scene::flat(0.8), RapierOptions::default()).unwrap();
        sim.set_state(&q0, &v0).unwrap();
        let mut pd = Pd::new(&model, &q0);
        let mut tau = vec![0.0; sim.n_actuated()];
        let (mut q, mut v) = (q0.clone(), v0.clone());
        g.bench_function("rapier", |b| {
            b.iter(|| {
                pd.torque(&q, &v, &mut tau);
                sim.step(black_box(&tau)).unwrap();
                q.copy_from_slice(sim.q());
                v.copy_from_slice(sim.v());
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_sim);
criterion_main!(benches);
