//! Controller per-tick time (state update + formulation + solve, warm), closed loop by kinematic
//! integration at 1 kHz:
//! * `talos_stand_reach/{reduced,full}`: two planar feet, joint position and velocity limits,
//!   CoM, right-hand SE3 on a 1 Hz sinusoid, posture — 5 strict levels (+ the contact level);
//! * `hrp2c_armchair/{reduced,full}`: four planar contacts (2 soles, 2 gripper patches), joint
//!   position and velocity limits, hand, gaze, waist (height + pitch) and posture levels.
//! After criterion, each scenario also runs 2,000 ticks and prints the median, 99th percentile
//! and max of the controller's own tick time, and the iteration counts.
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use osid_benches::stacks;
use osid_rbd::Model;
use osid_tasks::*;
use std::sync::Arc;

struct Scenario {
    m: Arc<Model>,
    ctrl: Controller,
    q: Vec<f64>,
    v: Vec<f64>,
    t: f64,
}

impl Scenario {
    fn tick(&mut self) -> f64 {
        let dt = 1e-3;
        let out = self.ctrl.solve(&self.q, &self.v, self.t).expect("solve");
        let qdd: DVector<f64> = out.qdd.clone();
        let us = out.timings.total_us;
        for i in 0..self.m.nv {
            self.v[i] += qdd[i] * dt;
        }
        let dq: Vec<f64> = self.v.iter().map(|x| x * dt).collect();
        let mut q2 = vec![0.0; self.m.nq];
        osid_rbd::integrate(&self.m, &self.q, &dq, &mut q2).unwrap();
        self.q = q2;
        self.t += dt;
        us
    }
}

fn talos(form: Formulation) -> Option<Scenario> {
    let m = stacks::talos_model()?;
    let q = stacks::talos_initial_q(&m);
    let ctrl = stacks::talos_stand_reach(&m, &q, form);
    let nv = m.nv;
    Some(Scenario { m, ctrl, q, v: vec![0.0; nv], t: 0.0 })
}

fn hrp2c_armchair(form: Formulation) -> Scenario {
    let m = stacks::hrp2c_model();
    let q = stacks::hrp2c_armchair_q(&m);
    let ctrl = stacks::hrp2c_armchair(&m, &q, form);
    let nv = m.nv;
    Scenario { m, ctrl, q, v: vec![0.0; nv], t: 0.0 }
}

fn stats(name: &str, s: &mut Scenario) {
    let mut ts = Vec::with_capacity(2000);
    let mut its = Vec::with_capacity(2000);
    for _ in 0..2000 {
        ts.push(s.tick());
        its.push(s.ctrl.output().iterations);
    }
    ts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    its.sort_unstable();
    let o = s.ctrl.output();
    println!(
        "{name:<28} n = {:>3}  tick median {:>7.1} µs  p99 {:>7.1} µs  max {:>7.1} µs  (rbd {:.1}, formulation {:.1}, solve {:.1} µs last)  iterations median {} max {}",
        o.n_variables, ts[1000], ts[1980], ts[1999], o.timings.rbd_us, o.timings.formulation_us, o.timings.solve_us, its[1000], its[1999]
    );
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("controller_tick");
    let mut summary = vec![];
    for form in [Formulation::Reduced, Formulation::Full] {
        let tag = if form == Formulation::Reduced { "reduced" } else { "full" };
        if let Some(mut s) = talos(form) {
            for _ in 0..50 {
                s.tick();
            }
            g.bench_function(format!("talos_stand_reach/{tag}"), |b| b.iter(|| s.tick()));
            summary.push((format!("talos_stand_reach/{tag}"), s));
        }
        let mut s = hrp2c_armchair(form);
        for _ in 0..50 {
            s.tick();
        }
        g.bench_function(format!("hrp2c_armchair/{tag}"), |b| b.iter(|| s.tick()));
        summary.push((format!("hrp2c_armchair/{tag}"), s));
    }
    g.finish();
    println!();
    for (name, mut s) in summary {
        stats(&name, &mut s);
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2)).sample_size(20);
    targets = bench
}
criterion_main!(benches);
