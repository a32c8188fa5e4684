//! Shared helpers: models and standing states.
#![allow(dead_code)]
use nalgebra::{DVector, Vector3};
use osid_rbd::{Model, UrdfOptions};
use osid_tasks::*;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use std::sync::Arc;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn hrp2c() -> Arc<Model> {
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![repo().join("robots")], allow_massless_bodies: false, ..Default::default() };
    Arc::new(Model::from_urdf_file(repo().join("robots/hrp2c/hrp2c.urdf"), &opts).unwrap())
}

/// TALOS from example-robot-data in the repo's .venv (or $OSID_ERD_DIR); None if absent.
pub fn talos() -> Option<Arc<Model>> {
    let erd = std::env::var("OSID_ERD_DIR").map(PathBuf::from).ok().or_else(|| {
        let lib = repo().join(".venv/lib");
        std::fs::read_dir(lib).ok()?.flatten().map(|e| e.path().join("site-packages/cmeel.prefix/share/example-robot-data/robots")).find(|p| p.is_dir())
    })?;
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![erd.clone()], allow_massless_bodies: false, ..Default::default() };
    Model::from_urdf_file(erd.join("talos_data/robots/talos_reduced.urdf"), &opts).ok().map(Arc::new)
}

/// hrp2c standing: base at the height that puts the soles on z = 0, knees slightly bent.
pub fn hrp2c_standing(m: &Model) -> Vec<f64> {
    let mut q = osid_rbd::neutral(m);
    let set = |q: &mut Vec<f64>, name: &str, val: f64| {
        let j = m.joint_id(name).unwrap();
        q[m.idx_q[j]] = val;
    };
    for side in ["R", "L"] {
        set(&mut q, &format!("{side}LEG_JOINT2"), -0.3);
        set(&mut q, &format!("{side}LEG_JOINT3"), 0.6);
        set(&mut q, &format!("{side}LEG_JOINT4"), -0.3);
        set(&mut q, &format!("{side}ARM_JOINT3"), -0.5);
    }
    // Put the soles on the ground.
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, &q).unwrap();
    let z = osid_rbd::frame_placement(m, &d, m.frame_id("r_sole").unwrap()).translation.z;
    q[2] -= z;
    q
}

/// TALOS standing: half-sitting-like posture with the soles on the ground and the elbows bent
/// (`arm_*_4_joint` = −0.8, as in the benches). With straight arms (the neutral 0) the 6-D hand
/// task of the exactness stack sits at the arm's singularity: the strict hierarchy then asks for
/// |q̈| ~ 2·10⁴ rad/s² and contact forces ~ 10⁷ N (seed 40), where double precision cannot hold
/// an absolute 1e-8 m/s² on the contact accelerations (rounding alone is ε·‖x‖ ≈ 4e-9).
pub fn talos_standing(m: &Model) -> Vec<f64> {
    let mut q = osid_rbd::neutral(m);
    for (name, val) in [
        ("leg_left_3_joint", -0.4), ("leg_left_4_joint", 0.8), ("leg_left_5_joint", -0.4),
        ("leg_right_3_joint", -0.4), ("leg_right_4_joint", 0.8), ("leg_right_5_joint", -0.4),
        ("arm_left_4_joint", -0.8), ("arm_right_4_joint", -0.8),
    ] {
        let j = m.joint_id(name).unwrap();
        q[m.idx_q[j]] = val;
    }
    let mut d = m.create_data();
    osid_rbd::forward_kinematics(m, &mut d, &q).unwrap();
    let z = osid_rbd::frame_placement(m, &d, m.frame_id("right_sole_link").unwrap()).translation.z;
    q[2] -= z;
    q
}

/// A random state near `q0`: joints perturbed by ±`dq`, velocities uniform in ±`dv`.
pub fn perturbed(m: &Model, q0: &[f64], seed: u64, dq: f64, dv: f64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut q = q0.to_vec();
    for i in 7..m.nq {
        q[i] += dq * (2.0 * rng.random::<f64>() - 1.0);
    }
    let v: Vec<f64> = (0..m.nv).map(|_| dv * (2.0 * rng.random::<f64>() - 1.0)).collect();
    (q, v)
}

/// Residuals of a solve: dynamics (relative to the largest term), contact acceleration, the
/// smallest normal force, and the worst friction-facet violation.
pub struct Residuals {
    pub dynamics: f64,
    pub dynamics_scale: f64,
    pub contact_acc: f64,
    pub min_normal: f64,
}

pub fn residuals(ctrl: &Controller) -> Residuals {
    let out = ctrl.output();
    let m = ctrl.model();
    let d = ctrl.data();
    let nv = m.nv;
    let mut tau_full = DVector::zeros(nv);
    tau_full.rows_mut(6, nv - 6).copy_from(&out.tau);
    let jf = ctrl.last_jf();
    let b = ctrl.last_b();
    let mq = &d.M * &out.qdd;
    let jtf = jf.transpose() * &out.f;
    let r = &mq + b - &tau_full - &jtf;
    let scale = 1.0 + mq.amax().max(b.amax()).max(tau_full.amax()).max(jtf.amax());
    let (c, dd) = ctrl.last_contact_rows();
    let ca = (c * &out.qdd + dd).amax();
    let min_normal = out.contacts.iter().flat_map(|c| c.normal_forces.iter().copied()).fold(f64::INFINITY, f64::min);
    Residuals { dynamics: r.amax(), dynamics_scale: scale, contact_acc: if c.nrows() > 0 { ca } else { 0.0 }, min_normal }
}

pub fn soles(ctrl: &mut Controller, lx: f64, ly: f64, friction: Friction) {
    ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", lx, ly).with_friction(friction), 0.0, 0.0).unwrap();
    ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", lx, ly).with_friction(friction), 0.0, 0.0).unwrap();
}

pub fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

/// Semi-implicit Euler on the configuration manifold: v += q̈ dt, q = q ⊕ v dt.
pub fn step(m: &Model, q: &mut Vec<f64>, v: &mut Vec<f64>, qdd: &DVector<f64>, dt: f64) {
    for i in 0..m.nv {
        v[i] += qdd[i] * dt;
    }
    let dq: Vec<f64> = v.iter().map(|x| x * dt).collect();
    let mut out = vec![0.0; m.nq];
    osid_rbd::integrate(m, q, &dq, &mut out).unwrap();
    *q = out;
}
