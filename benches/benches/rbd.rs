//! Rigid-body dynamics timings on hrp2c, TALOS and Romeo (criterion). `compare_pinocchio.py`
//! runs this bench and Pinocchio on the same models and configurations and prints the ratios.
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use osid_benches::{robots, states};
use osid_rbd::{self as rbd, ReferenceFrame};
use std::hint::black_box;

const N_STATES: usize = 32;

fn bench(c: &mut Criterion) {
    for (name, m) in robots() {
        let mut d = m.create_data();
        let st = states(&m, N_STATES);
        let frame = m.frame_id(match name {
            "hrp2c" => "r_wrist",
            "talos" => "gripper_right_joint",
            _ => "RWristPitch",
        }).unwrap_or(m.frames.len() - 1);
        let mut g = c.benchmark_group(name);
        let mut k = 0usize;
        let mut next = || {
            k = (k + 1) % N_STATES;
            &st[k]
        };
        g.bench_function(BenchmarkId::from_parameter("forward_kinematics_q"), |b| b.iter(|| {
            let s = next();
            rbd::forward_kinematics(&m, &mut d, black_box(&s.0)).unwrap();
        }));
        g.bench_function(BenchmarkId::from_parameter("forward_kinematics_qva"), |b| b.iter(|| {
            let s = next();
            rbd::forward_kinematics_va(&m, &mut d, black_box(&s.0), &s.1, &s.2).unwrap();
        }));
        g.bench_function(BenchmarkId::from_parameter("rnea"), |b| b.iter(|| {
            let s = next();
            black_box(rbd::rnea(&m, &mut d, black_box(&s.0), &s.1, &s.2, None).unwrap());
        }));
        g.bench_function(BenchmarkId::from_parameter("crba"), |b| b.iter(|| {
            let s = next();
            black_box(rbd::crba(&m, &mut d, black_box(&s.0)).unwrap());
        }));
        g.bench_function(BenchmarkId::from_parameter("aba"), |b| b.iter(|| {
            let s = next();
            black_box(rbd::aba(&m, &mut d, black_box(&s.0), &s.1, &s.3, None).unwrap());
        }));
        g.bench_function(BenchmarkId::from_parameter("nonlinear_effects"), |b| b.iter(|| {
            let s = next();
            black_box(rbd::nonlinear_effects(&m, &mut d, black_box(&s.0), &s.1).unwrap());
        }));
        let mut jac = nalgebra::DMatrix::zeros(6, m.nv);
        g.bench_function(BenchmarkId::from_parameter("frame_jacobian"), |b| b.iter(|| {
            // Pinocchio: computeJointJacobians(q) + getFrameJacobian (placements included).
            let s = next();
            rbd::forward_kinematics(&m, &mut d, black_box(&s.0)).unwrap();
            rbd::frame_jacobian_into(&m, &d, frame, ReferenceFrame::LocalWorldAligned, jac.as_view_mut());
            black_box(&jac);
        }));
        g.bench_function(BenchmarkId::from_parameter("com_and_jacobian"), |b| b.iter(|| {
            // Pinocchio: centerOfMass(q) + jacobianCenterOfMass(q).
            let s = next();
            black_box(rbd::jacobian_center_of_mass(&m, &mut d, black_box(&s.0)).unwrap());
        }));
        g.bench_function(BenchmarkId::from_parameter("centroidal_map"), |b| b.iter(|| {
            let s = next();
            black_box(rbd::centroidal_map(&m, &mut d, black_box(&s.0)).unwrap());
        }));
        g.bench_function(BenchmarkId::from_parameter("crba_ltdl"), |b| b.iter(|| {
            let s = next();
            rbd::crba_ltdl(&m, &mut d, black_box(&s.0)).unwrap();
        }));
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_millis(1200)).sample_size(30);
    targets = bench
}
criterion_main!(benches);
