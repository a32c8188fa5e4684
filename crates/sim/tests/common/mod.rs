#![allow(dead_code)]
use osid_rbd::{Model, UrdfOptions};
use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn long_tests() -> bool {
    std::env::var("OSID_LONG_TESTS").map(|v| v == "1").unwrap_or(false)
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
