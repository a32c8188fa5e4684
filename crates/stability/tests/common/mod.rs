#![allow(dead_code)]
use osid_rbd::{Model, UrdfOptions};
use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn hrp2c() -> Model {
    Model::from_urdf_file(root().join("robots/hrp2c/hrp2c.urdf"), &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap()
}

/// hrp2c with straight legs (q = 0), the soles on z = 0.
pub fn hrp2c_straight(model: &Model) -> Vec<f64> {
    let mut q = osid_rbd::neutral(model);
    q[2] = 0.705;
    q
}

/// hrp2c with the knees bent by `knee` (hip and ankle pitch −knee/2), the base lowered so the
/// soles stay on z = 0.
pub fn hrp2c_crouched(model: &Model, knee: f64) -> Vec<f64> {
    let mut q = hrp2c_straight(model);
    for side in ["R", "L"] {
        for (j, val) in [("JOINT2", -knee / 2.0), ("JOINT3", knee), ("JOINT4", -knee / 2.0)] {
            let id = model.joint_id(&format!("{side}LEG_{j}")).unwrap();
            q[model.idx_q[id]] = val;
        }
    }
    let mut data = osid_rbd::Data::new(model);
    osid_rbd::kinematics::forward_kinematics(model, &mut data, &q).unwrap();
    osid_rbd::update_frame_placements(model, &mut data);
    let sole = model.frame_id("r_sole").unwrap();
    q[2] -= data.oMf[sole].translation.z;
    q
}
