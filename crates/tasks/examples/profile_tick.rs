//! Profiles the phases of a controller tick (hrp2c, two feet, limits, CoM, hand, posture).
use nalgebra::Vector3;
use osid_rbd::{Model, UrdfOptions};
use osid_tasks::{tasks::*, *};
use std::sync::Arc;
fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], ..Default::default() };
    let model = Arc::new(Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts).unwrap());
    let mut q = osid_rbd::neutral(&model);
    q[2] = 0.705;
    let v = vec![0.0; model.nv];
    for form in [Formulation::Reduced, Formulation::Full] {
        let mut ctrl = Controller::new(model.clone(), ControllerOptions { formulation: form, ..Default::default() });
        ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
        ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
        ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0).unwrap();
        ctrl.push_task(Box::new(JointVelocityLimits::new("vlimits")), 1).unwrap();
        ctrl.push_task(Box::new(Com::new("com", Vector3::new(0.02, 0.0, 0.8), Gains::critical(25.0))), 2).unwrap();
        ctrl.push_task(Box::new(Posture::all("posture", &model, &q[7..].to_vec(), 10.0)), 3).unwrap();
        let mut t = vec![];
        for k in 0..3000 {
            let o = ctrl.solve(&q, &v, k as f64 * 1e-3).unwrap();
            t.push((o.timings.rbd_us, o.timings.formulation_us, o.timings.solve_us, o.timings.total_us, o.timings.contacts_us, o.timings.maps_us, o.timings.tasks_us, o.timings.assembly_us));
        }
        t.sort_by(|a, b| a.3.partial_cmp(&b.3).unwrap());
        let x = t[1500]; println!("{form:?}: median total {:.1} µs (rbd {:.1}, formulation {:.1} [contacts {:.1} maps {:.1} tasks {:.1} assembly {:.1}], solve {:.1})", x.3, x.0, x.1, x.4, x.5, x.6, x.7, x.2);
    }
}
