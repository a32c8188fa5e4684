//! The MPC solve of one period: warm (steady walking, the default factored objective on
//! osid-hqp's dual path with the shifted warm start; one period, and the walk going on), cold (the
//! warm start reset), the stacked objective on the active-set solver, fresh solvers, and Clarabel
//! on the same QP (one interior-point solve, and osid-hqp's hierarchical cascade).
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use osid_hqp::{cascade, ActiveSetSolver, DualActiveSet, Options};
use osid_walking::{ObjectiveForm, WarmStart};

#[path = "../tests/common/mod.rs"]
mod common;

/// A walker in steady straight walking (4 s at 0.2 m/s), at a period boundary.
fn steady_walker() -> osid_walking::Walker {
    let mut w = common::standing_walker();
    w.set_command(common::cmd(0.2, 0.0, 0.0)).unwrap();
    for _ in 0..43 {
        w.tick(0.1).unwrap();
    }
    w
}

fn bench(c: &mut Criterion) {
    let w = steady_walker();
    let mut g = c.benchmark_group("walking_mpc");
    let period = |w: &mut osid_walking::Walker| w.tick(0.1).map(|r| r.com[0]);
    // one period of the walker (the default: factored objective, osid-hqp's dual path, shifted
    // warm start): the QP update, the warm-started solve, the plan
    g.bench_function("warm_period", |b| b.iter_batched_ref(|| w.clone(), period, BatchSize::SmallInput));
    // the walk going on: every call is the next period, warm-started from the one before
    let mut walking = w.clone();
    g.bench_function("warm_walk", |b| b.iter(|| period(&mut walking)));
    let mut cold = w.clone();
    cold.set_warm_start(WarmStart::Cold);
    g.bench_function("cold_period", |b| b.iter_batched_ref(|| cold.clone(), period, BatchSize::SmallInput));
    // the stacked objective (96 rows) and the lexicographic active-set solver, shifted warm start
    let mut stacked = w.clone();
    stacked.set_objective_form(ObjectiveForm::Stacked).unwrap();
    for _ in 0..3 {
        stacked.tick(0.1).unwrap(); // warm up the rebuilt solver
    }
    g.bench_function("warm_period_active_set", |b| b.iter_batched_ref(|| stacked.clone(), period, BatchSize::SmallInput));
    let h = w.mpc().hierarchy().clone();
    g.bench_function("fresh_dual", |b| b.iter(|| DualActiveSet::new(&h, Options::default()).solve(&h).map(|s| s.iterations)));
    g.bench_function("fresh_active_set", |b| b.iter(|| ActiveSetSolver::new(&h, Options::default()).solve(&h).map(|s| s.iterations)));
    // Clarabel's setup and interior-point solve of the same QP (its data built outside the loop)
    let qp = common::qp_of(&h);
    g.bench_function("clarabel_qp", |b| b.iter(|| common::clarabel_solve(&qp, 1e-8).map(|s| s.0[0])));
    g.bench_function("clarabel_cascade", |b| b.iter(|| cascade::solve(&h, &Default::default()).map(|s| s.iterations)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
