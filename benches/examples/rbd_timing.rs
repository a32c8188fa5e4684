//! rbd's side of `benches/compare_pinocchio_native.py`: times each algorithm on hrp2c, TALOS and
//! Romeo exactly as `benches/pinocchio_native/bench.cpp` times Pinocchio (the median over
//! `--reps` batches of the mean time per call over the same 32 states), and prints one JSON
//! line per robot with the times (µs) and a checksum per algorithm, so that the driver can check
//! that both sides computed the same thing.
//!
//! ```sh
//! cargo run --release -p osid-benches --example rbd_timing -- --states DIR [--write] [--reps N] [--only ALGO] [--robot NAME]
//! ```
//! `--only crba` times one algorithm (for `perf` or an A/B of two builds), `--robot talos` one
//! robot (the driver alternates the two sides robot by robot).
//! `--write` stores the states as `DIR/<robot>.states` (little-endian f64: `n, nq, nv`, then per
//! state q, v, a, τ) for the C++ side to read.
use osid_benches::{robots, states};
use osid_rbd::{self as rbd, Data, Model, ReferenceFrame};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

const N_STATES: usize = 32;

type State = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// What an algorithm works in: rbd's data, the hand frame and the Jacobian's storage.
struct Work {
    d: Data,
    frame: usize,
    jac: nalgebra::DMatrix<f64>,
}

/// One algorithm: runs it on a state and returns its output's checksum.
type Algo = fn(&Model, &mut Work, &State) -> f64;

/// The last joint's world translation, summed.
fn last_placement(d: &Data) -> f64 {
    d.oMi.last().map_or(0.0, |p| p.translation.sum())
}

/// The sum of `x` in eight running sums, as Eigen's vectorised `sum()` on the C++ side adds (a
/// single running sum is a chain of dependent additions that would time the checksum, not the
/// algorithm: 0.3 µs for a 6 × 36 Jacobian).
fn sum(x: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let chunks = x.chunks_exact(8);
    let rest: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for k in 0..8 {
            acc[k] += c[k];
        }
    }
    acc.iter().sum::<f64>() + rest
}

/// The sum of M's upper triangle (Pinocchio's CRBA fills only that half), column by column in
/// eight running sums as the C++ side sums each column with Eigen (one running sum over the
/// triangle cost about 0.45 µs of either side's CRBA time).
fn upper_sum(m: &nalgebra::DMatrix<f64>) -> f64 {
    let (n, s) = (m.nrows(), m.as_slice());
    (0..m.ncols()).map(|j| sum(&s[j * n..j * n + j + 1])).sum()
}

/// The algorithms, named as the C++ side names them; the comments give Pinocchio's calls.
const ALGOS: [(&str, Algo); 10] = [
    ("forward_kinematics_q", |m, w, s| {
        rbd::forward_kinematics(m, &mut w.d, &s.0).unwrap();
        last_placement(&w.d)
    }),
    ("forward_kinematics_qva", |m, w, s| {
        rbd::forward_kinematics_va(m, &mut w.d, &s.0, &s.1, &s.2).unwrap();
        last_placement(&w.d)
    }),
    ("rnea", |m, w, s| sum(rbd::rnea(m, &mut w.d, &s.0, &s.1, &s.2, None).unwrap())),
    ("crba", |m, w, s| upper_sum(rbd::crba(m, &mut w.d, &s.0).unwrap())),
    ("aba", |m, w, s| sum(rbd::aba(m, &mut w.d, &s.0, &s.1, &s.3, None).unwrap())),
    ("nonlinear_effects", |m, w, s| sum(rbd::nonlinear_effects(m, &mut w.d, &s.0, &s.1).unwrap())),
    // computeJointJacobians(q) + getFrameJacobian(LOCAL_WORLD_ALIGNED)
    ("frame_jacobian", |m, w, s| {
        rbd::forward_kinematics(m, &mut w.d, &s.0).unwrap();
        rbd::frame_jacobian_into(m, &w.d, w.frame, ReferenceFrame::LocalWorldAligned, w.jac.as_view_mut());
        sum(w.jac.as_slice())
    }),
    // centerOfMass(q) + jacobianCenterOfMass(q)
    ("com_and_jacobian", |m, w, s| sum(rbd::jacobian_center_of_mass(m, &mut w.d, &s.0).unwrap().as_slice())),
    ("centroidal_map", |m, w, s| sum(rbd::centroidal_map(m, &mut w.d, &s.0).unwrap().as_slice())),
    // crba(q) + cholesky::decompose; no checksum (the factors' layouts differ)
    ("crba_ltdl", |m, w, s| {
        rbd::crba_ltdl(m, &mut w.d, &s.0).unwrap();
        0.0
    }),
];

/// The hand frame whose Jacobian is timed.
fn hand_frame(m: &Model, robot: &str) -> usize {
    let name = match robot {
        "hrp2c" => "r_wrist",
        "talos" => "gripper_right_joint",
        _ => "RWristPitch",
    };
    m.frame_id(name).unwrap_or(m.frames.len() - 1)
}

/// Median over `reps` batches of the mean time per call (µs) over all states.
fn time_us(algo: Algo, m: &Model, w: &mut Work, st: &[State], reps: usize) -> f64 {
    let mut batches: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            for s in st {
                black_box(algo(m, w, black_box(s)));
            }
            t0.elapsed().as_secs_f64() * 1e6 / st.len() as f64
        })
        .collect();
    batches.sort_by(f64::total_cmp);
    batches[batches.len() / 2]
}

fn write_states(path: &Path, m: &Model, st: &[State]) -> std::io::Result<()> {
    let mut b = Vec::new();
    for x in [st.len(), m.nq, m.nv] {
        b.extend_from_slice(&(x as f64).to_le_bytes());
    }
    for s in st {
        for v in [&s.0, &s.1, &s.2, &s.3] {
            v.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
        }
    }
    std::fs::write(path, b)
}

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1).cloned())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(arg(&args, "--states").unwrap_or_else(|| "target/pinocchio_native".into()));
    let reps: usize = arg(&args, "--reps").and_then(|s| s.parse().ok()).unwrap_or(200);
    let write = args.iter().any(|a| a == "--write");
    let only = arg(&args, "--only");
    let robot_filter = arg(&args, "--robot");
    for (robot, m) in robots().into_iter().filter(|(r, _)| robot_filter.as_deref().is_none_or(|f| f == *r)) {
        let st = states(&m, N_STATES);
        if write {
            std::fs::create_dir_all(&dir).expect("states directory");
            write_states(&dir.join(format!("{robot}.states")), &m, &st).expect("write states");
        }
        let mut w = Work { d: m.create_data(), frame: hand_frame(&m, robot), jac: nalgebra::DMatrix::zeros(6, m.nv) };
        let mut times = Vec::new();
        let mut checks = Vec::new();
        for (name, algo) in ALGOS.into_iter().filter(|(n, _)| only.as_deref().is_none_or(|o| o == *n)) {
            times.push(format!("\"{name}\": {:.4}", time_us(algo, &m, &mut w, &st, reps)));
            let c: f64 = st.iter().map(|s| algo(&m, &mut w, s)).sum();
            checks.push(format!("\"{name}\": {c:e}"));
        }
        println!("{{\"robot\": \"{robot}\", \"nv\": {}, \"us\": {{{}}}, \"checksum\": {{{}}}}}", m.nv, times.join(", "), checks.join(", "));
    }
}
