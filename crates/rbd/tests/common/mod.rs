//! Shared helpers of the osid-rbd integration tests: the test models (hrp2c and two synthetic
//! URDFs), seeded random states, configuration-space helpers and error norms.
#![allow(dead_code)]
use nalgebra::{DMatrix, DVector};
use osid_rbd::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// Synthetic tree: non-axis-aligned revolute axes, continuous, prismatic, fixed joints with
/// massive fixed children, a massless moving link with a massive child.
pub const SYNTH_URDF: &str = include_str!("../urdf/synth.urdf");
/// Fixed-base chain welded to a `world` link.
pub const CHAIN_URDF: &str = include_str!("../urdf/chain.urdf");

pub fn robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

pub fn hrp2c_path() -> PathBuf {
    robots_dir().join("hrp2c/hrp2c.urdf")
}

pub fn hrp2c() -> Model {
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![robots_dir()], ..Default::default() };
    Model::from_urdf_file(hrp2c_path(), &opts).expect("load hrp2c")
}

pub fn synth(free_flyer: bool) -> Model {
    Model::from_urdf_str(SYNTH_URDF, &UrdfOptions { free_flyer, ..Default::default() }).expect("load synth")
}

pub fn chain() -> Model {
    Model::from_urdf_str(CHAIN_URDF, &UrdfOptions::default()).expect("load chain")
}

/// All test models: (name, model).
pub fn models() -> Vec<(&'static str, Model)> {
    vec![("hrp2c", hrp2c()), ("synth_ff", synth(true)), ("synth_fixed", synth(false)), ("chain_fixed", chain())]
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Uniform in [-s, s]^n.
pub fn rand_vec(rng: &mut ChaCha8Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| s * (2.0 * rng.random::<f64>() - 1.0)).collect()
}

/// Random spatial force with components in [-s, s].
pub fn rand_force(rng: &mut ChaCha8Rng, s: f64) -> Force {
    Force::from_slice(&rand_vec(rng, 6, s))
}

/// `q ⊕ v` (allocating).
pub fn integ(m: &Model, q: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.nq];
    integrate(m, q, v, &mut out).expect("integrate");
    out
}

/// `q1 ⊖ q0` (allocating).
pub fn diff(m: &Model, q0: &[f64], q1: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; m.nv];
    difference(m, q0, q1, &mut out).expect("difference");
    out
}

/// `a · x` for a vector slice.
pub fn scaled(x: &[f64], a: f64) -> Vec<f64> {
    x.iter().map(|v| v * a).collect()
}

/// `x + a · y`.
pub fn axpy(x: &[f64], a: f64, y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).map(|(x, y)| x + a * y).collect()
}

pub fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

pub fn dist(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len());
    x.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt()
}

pub fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

pub fn dvec(x: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(x)
}

pub fn m6(m: &Motion) -> [f64; 6] {
    let v = m.to_vec6();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

pub fn f6(f: &Force) -> [f64; 6] {
    let v = f.to_vec6();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// Asserts `‖got − want‖ ≤ tol · max(1, ‖want‖)` with a readable message.
#[track_caller]
pub fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    let e = dist(got, want);
    let s = norm(want).max(1.0);
    assert!(e <= tol * s, "{what}: error {e:.3e} > {tol:.1e} · {s:.3e}\n got  {got:?}\n want {want:?}");
}

/// A random state (q, v) on a model: q from `random_configuration`, v uniform in [-s, s].
pub fn random_state(m: &Model, rng: &mut ChaCha8Rng, s: f64) -> (Vec<f64>, Vec<f64>) {
    let q = random_configuration(m, rng);
    let v = rand_vec(rng, m.nv, s);
    (q, v)
}

/// Frames to check on a model: every frame that is attached to a moving joint (all of them on
/// the small models; every 3rd on hrp2c to keep runtime modest), plus the last frame.
pub fn test_frames(m: &Model) -> Vec<usize> {
    let step = if m.frames.len() > 40 { 3 } else { 1 };
    let mut v: Vec<usize> = (0..m.frames.len()).filter(|&k| m.frames[k].parent_joint > 0).step_by(step).collect();
    let last = m.frames.len() - 1;
    if !v.contains(&last) {
        v.push(last);
    }
    v
}
