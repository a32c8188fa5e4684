use nalgebra::Vector3;
use osid_rbd::{Model, UrdfOptions, SE3};
use osid_sim::{Scene, SimOptions, Simulator};
use osid_tasks::{tasks::*, *};
use std::sync::Arc;
fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], ..Default::default() };
    let model = Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts).unwrap();
    let am = Arc::new(model.clone());
    let mut q = osid_rbd::neutral(&model);
    q[2] = 0.705;
    let nv = model.nv;
    let form = if std::env::args().any(|a| a == "full") { Formulation::Full } else { Formulation::Reduced };
    let mut ctrl = Controller::new(am.clone(), ControllerOptions { formulation: form, ..Default::default() });
    ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.24, 0.136).with_friction(Friction::Pyramid{mu:0.7, generators:4}), 0.0, 0.0).unwrap();
    ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136).with_friction(Friction::Pyramid{mu:0.7, generators:4}), 0.0, 0.0).unwrap();
    ctrl.push_task(Box::new(JointPositionLimits::new("limits")), 0).unwrap();
    ctrl.push_task(Box::new(JointVelocityLimits::new("vlimits")), 1).unwrap();
    let mut d = model.create_data();
    let com0 = osid_rbd::center_of_mass(&model, &mut d, &q, None, None).unwrap();
    ctrl.push_task(Box::new(Com::new("com", com0, Gains::critical(20.0))), 2).unwrap();
    let target = SE3::new(nalgebra::Matrix3::identity(), Vector3::new(0.35, -0.25, 0.9));
    ctrl.push_task(Box::new(Se3::new("hand", "r_gripper", target, Gains::critical(10.0)).with_mask([true,true,true,false,false,false])), 3).unwrap();
    ctrl.push_task(Box::new(Gaze::new("gaze", "head_camera", Vector3::new(0.35, -0.25, 0.9), Gains::critical(10.0))), 4).unwrap();
    ctrl.push_task(Box::new(Posture::all("posture", &model, &q[7..].to_vec(), 10.0)), 5).unwrap();
    let mut sim = Simulator::new(model.clone(), &Scene::flat(0.8), SimOptions::default()).unwrap();
    sim.set_state(&q, &vec![0.0; nv]).unwrap();
    let na = sim.n_actuated();
    let mut tau = vec![0.0; na];
    for k in 0..5000 {
        let t = k as f64 * 1e-3;
        let (qs, vs) = (sim.q().to_vec(), sim.v().to_vec());
        let o = match ctrl.solve(&qs, &vs, t) { Ok(o) => o.clone(), Err(e) => { println!("solve error at {t}: {e}"); break } };
        tau.copy_from_slice(o.tau.as_slice());
        if k % 500 == 0 {
            let fz: f64 = o.contacts.iter().map(|c| c.force.z).sum();
            let sfz: f64 = sim.contacts().iter().map(|c| c.normal_force()).sum();
            let he = o.tasks.iter().find(|r| r.name == "hand").map(|r| r.error.iter().map(|x| x*x).sum::<f64>().sqrt()).unwrap_or(0.0);
            let hp = osid_rbd::frame_placement(&model, ctrl.data(), model.frame_id("r_gripper").unwrap()).translation; println!("hand {:?}", hp.as_slice()); println!("t {t:.2} base z {:.4} hand err {he:.4} fz ctrl {fz:.1} sim {sfz:.1} ncontacts {} status {:?} total {:.0} µs", qs[2], sim.contacts().len(), o.status, o.timings.total_us);
        }
        if let Err(e) = sim.step(&tau) { println!("sim error {e}"); break }
    }
}
