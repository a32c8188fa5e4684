#![allow(dead_code)]
use osid_rbd::{Model, UrdfOptions};
use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A free-floating uniform box of full sizes `s` and mass `m`.
pub fn box_urdf(s: [f64; 3], m: f64) -> String {
    let (ix, iy, iz) = (
        m * (s[1] * s[1] + s[2] * s[2]) / 12.0,
        m * (s[0] * s[0] + s[2] * s[2]) / 12.0,
        m * (s[0] * s[0] + s[1] * s[1]) / 12.0,
    );
    format!(
        r#"<robot name="box"><link name="box">
  <inertial><mass value="{m}"/><inertia ixx="{ix}" iyy="{iy}" izz="{iz}" ixy="0" ixz="0" iyz="0"/></inertial>
  <collision><geometry><box size="{} {} {}"/></geometry></collision></link></robot>"#,
        s[0], s[1], s[2]
    )
}

pub fn box_model(s: [f64; 3], m: f64) -> Model {
    Model::from_urdf_str(&box_urdf(s, m), &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap()
}

pub fn hrp2c(free_flyer: bool) -> Model {
    Model::from_urdf_file(root().join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer, ..Default::default() }).unwrap()
}

/// hrp2c standing: q = 0, base at 0.705 m.
pub fn hrp2c_standing_q(model: &Model) -> Vec<f64> {
    let mut q = osid_rbd::neutral(model);
    q[2] = 0.705;
    q
}

/// Quaternion (x, y, z, w) of a rotation by `angle` about unit `axis`.
pub fn quat(axis: [f64; 3], angle: f64) -> [f64; 4] {
    let (s, c) = (0.5 * angle).sin_cos();
    [axis[0] * s, axis[1] * s, axis[2] * s, c]
}

/// PD gains: legs and chest stiff (they carry the whole body through the feet, which the
/// free-floating `M_ii` of a leg joint does not see), arms and head scaled by `M_ii` at the
/// posture (`kp = M_ii ω²`, `kd = 2 M_ii ω`, ω = 20 rad/s).
pub fn gains(model: &Model, q: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut d = model.create_data();
    let m = osid_rbd::crba(model, &mut d, q).unwrap().clone();
    let omega: f64 = 20.0;
    let mut kp = Vec::new();
    let mut kd = Vec::new();
    for j in 2..model.njoints {
        let i = model.idx_v[j];
        let name = &model.names[j];
        if name.contains("LEG") || name.contains("CHEST") {
            kp.push(3000.0);
            kd.push(30.0);
        } else {
            kp.push(m[(i, i)] * omega * omega);
            kd.push(2.0 * m[(i, i)] * omega);
        }
    }
    (kp, kd)
}

pub struct Pd {
    model: Model,
    data: osid_rbd::Data,
    q0: Vec<f64>,
    kp: Vec<f64>,
    kd: Vec<f64>,
}

impl Pd {
    /// Gains `kp = M_ii ω²`, `kd = 2 M_ii ω` on every joint (stable with unloaded feet).
    pub fn soft(model: &Model, q0: &[f64], omega: f64) -> Pd {
        let mut d = model.create_data();
        let m = osid_rbd::crba(model, &mut d, q0).unwrap().clone();
        let kp = (6..model.nv).map(|i| m[(i, i)] * omega * omega).collect();
        let kd = (6..model.nv).map(|i| 2.0 * m[(i, i)] * omega).collect();
        Pd { model: model.clone(), data: model.create_data(), q0: q0.to_vec(), kp, kd }
    }
    pub fn new(model: &Model, q0: &[f64]) -> Pd {
        let (kp, kd) = gains(model, q0);
        Pd { model: model.clone(), data: model.create_data(), q0: q0.to_vec(), kp, kd }
    }
    pub fn torque(&mut self, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let zero = vec![0.0; self.model.nv];
        let g = osid_rbd::rnea(&self.model, &mut self.data, q, &zero, &zero, None).unwrap();
        for i in 0..tau.len() {
            tau[i] = g[6 + i] + self.kp[i] * (self.q0[7 + i] - q[7 + i]) - self.kd[i] * v[6 + i];
        }
    }
}

