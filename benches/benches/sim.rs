//! Simulator throughput: hrp2c standing on two feet (8 contact points) on flat ground at 1 ms,
//! under a joint PD + gravity-compensation controller (as in crates/sim/tests/standing.rs).
//! Reports the time per 1 ms step; steps/s = 1e9 / ns, real-time factor = steps/s / 1000.
//! Groups: `sim_step/native`, `sim_step/rapier`.
use criterion::{Criterion, criterion_group, criterion_main};
use osid_rbd::{Model, UrdfOptions};
use osid_sim::{RapierOptions, RapierSim, Scene, SimOptions, Simulator};
use std::hint::black_box;

fn hrp2c() -> Model {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/hrp2c/hrp2c.urdf");
    Model::from_urdf_file(p, &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap()
}

struct Pd {
    model: Model,
    data: osid_rbd::Data,
    q0: Vec<f64>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    zero: Vec<f64>,
}

impl Pd {
    fn new(model: &Model, q0: &[f64]) -> Pd {
        let mut d = model.create_data();
        let m = osid_rbd::crba(model, &mut d, q0).unwrap().clone();
        let (mut kp, mut kd) = (vec![], vec![]);
        for j in 2..model.njoints {
            let i = model.idx_v[j];
            if model.names[j].contains("LEG") || model.names[j].contains("CHEST") {
                kp.push(3000.0);
                kd.push(30.0);
            } else {
                kp.push(m[(i, i)] * 400.0);
                kd.push(m[(i, i)] * 40.0);
            }
        }
        Pd { model: model.clone(), data: d, q0: q0.to_vec(), kp, kd, zero: vec![0.0; model.nv] }
    }
    fn torque(&mut self, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let g = osid_rbd::rnea(&self.model, &mut self.data, q, &self.zero, &self.zero, None).unwrap();
        for i in 0..tau.len() {
            tau[i] = g[6 + i] + self.kp[i] * (self.q0[7 + i] - q[7 + i]) - self.kd[i] * v[6 + i];
        }
    }
}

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
