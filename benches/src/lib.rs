//! Shared helpers of the osid benchmarks: locating the benchmark robots and seeded states.
use osid_rbd::{Model, UrdfOptions};
use rand::SeedableRng;
use std::path::{Path, PathBuf};

/// Repository root (benches/ is one level below).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// example-robot-data's `robots/` directory: `$OSID_ERD_DIR`, else the one in the repo's `.venv`.
pub fn erd_dir() -> Option<PathBuf> {
    if let Ok(d) = std::env::var("OSID_ERD_DIR") {
        return Some(PathBuf::from(d));
    }
    let lib = repo_root().join(".venv").join("lib");
    for e in std::fs::read_dir(lib).ok()?.flatten() {
        let p = e.path().join("site-packages/cmeel.prefix/share/example-robot-data/robots");
        if p.is_dir() {
            return Some(p);
        }
    }
    None
}

/// The benchmark robots: hrp2c, TALOS (talos_reduced) and Romeo (romeo.urdf, with an armature of
/// 0.01 on the actuated dofs because its 24 finger bodies are massless; compare_pinocchio.py sets
/// the same armature in Pinocchio). TALOS and Romeo are skipped if example-robot-data is absent.
pub fn robots() -> Vec<(&'static str, Model)> {
    let mut out = Vec::new();
    let root = repo_root();
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], allow_massless_bodies: false };
    out.push(("hrp2c", Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts).expect("hrp2c")));
    if let Some(erd) = erd_dir() {
        let o = UrdfOptions { free_flyer: true, package_dirs: vec![erd.clone()], allow_massless_bodies: true };
        if let Ok(m) = Model::from_urdf_file(erd.join("talos_data/robots/talos_reduced.urdf"), &o) {
            out.push(("talos", m));
        }
        if let Ok(m) = Model::from_urdf_file(erd.join("romeo_description/urdf/romeo.urdf"), &o) {
            let mut arm = vec![0.01; m.nv];
            arm[..6].fill(0.0);
            out.push(("romeo", m.with_armature(&arm).unwrap()));
        }
    } else {
        eprintln!("example-robot-data not found (set OSID_ERD_DIR): benchmarking hrp2c only");
    }
    out
}

/// `n` seeded states `(q, v, a, tau)`; configuration `k` is `random_configuration` with seed `k`,
/// exactly what `osid.random_configuration(model, seed=k)` gives in Python.
pub fn states(m: &Model, n: usize) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
    use rand::Rng;
    (0..n)
        .map(|k| {
            let q = osid_rbd::random_configuration(m, &mut rand_chacha::ChaCha8Rng::seed_from_u64(k as u64));
            let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(1000 + k as u64);
            let mut g = |_| r.random::<f64>() * 2.0 - 1.0;
            let v = (0..m.nv).map(&mut g).collect();
            let a = (0..m.nv).map(&mut g).collect();
            let t = (0..m.nv).map(&mut g).collect();
            (q, v, a, t)
        })
        .collect()
}
