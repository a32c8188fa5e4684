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
    let opts = UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], allow_massless_bodies: false, ..Default::default() };
    out.push(("hrp2c", Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts).expect("hrp2c")));
    if let Some(erd) = erd_dir() {
        let o = UrdfOptions { free_flyer: true, package_dirs: vec![erd.clone()], allow_massless_bodies: true, ..Default::default() };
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

/// The controller stacks measured by `benches/tasks.rs` and `examples/talos_tick.rs` (one
/// definition, so the criterion bench and the TSID comparison time the same problem).
pub mod stacks {
    use nalgebra::Vector3;
    use osid_rbd::{Model, SE3, UrdfOptions};
    use osid_tasks::tasks::*;
    use osid_tasks::*;
    use std::sync::Arc;

    /// TALOS's right-hand frame of the stand-and-reach stack.
    pub const TALOS_HAND: &str = "gripper_right_base_link";
    /// Amplitude (m) of the hand's 1 Hz sinusoid along world y.
    pub const TALOS_AMPLITUDE: f64 = 0.05;

    pub fn set_joint(m: &Model, q: &mut [f64], name: &str, v: f64) {
        let j = m.joint_id(name).unwrap();
        q[m.idx_q[j]] = v;
    }

    /// Shifts the base so that `sole` is at z = 0.
    pub fn place_on_ground(m: &Model, q: &mut [f64], sole: &str) {
        let mut d = m.create_data();
        osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
        q[2] -= osid_rbd::frame_placement(m, &d, m.frame_id(sole).unwrap()).translation.z;
    }

    /// TALOS (`talos_reduced.urdf`, free flyer) from example-robot-data, `None` if absent.
    pub fn talos_model() -> Option<Arc<Model>> {
        let erd = crate::erd_dir()?;
        let opts = UrdfOptions { free_flyer: true, package_dirs: vec![erd.clone()], allow_massless_bodies: false, ..Default::default() };
        Model::from_urdf_file(erd.join("talos_data/robots/talos_reduced.urdf"), &opts).ok().map(Arc::new)
    }

    /// TALOS knees bent (leg 3/4/5 = −0.4/0.8/−0.4), elbows at −0.8, the right sole on the ground.
    pub fn talos_initial_q(m: &Model) -> Vec<f64> {
        let mut q = osid_rbd::neutral(m);
        for side in ["left", "right"] {
            set_joint(m, &mut q, &format!("leg_{side}_3_joint"), -0.4);
            set_joint(m, &mut q, &format!("leg_{side}_4_joint"), 0.8);
            set_joint(m, &mut q, &format!("leg_{side}_5_joint"), -0.4);
        }
        set_joint(m, &mut q, "arm_right_4_joint", -0.8);
        set_joint(m, &mut q, "arm_left_4_joint", -0.8);
        place_on_ground(m, &mut q, "right_sole_link");
        q
    }

    /// A stand-and-reach benchmark: the robot's two sole frames with their contact corners
    /// (frame coordinates), the hand frame, the initial configuration and the armature on the
    /// actuated dofs (what `compare_tsid.py` rebuilds in TSID).
    pub struct StandReach {
        pub robot: &'static str,
        /// The URDF, relative to example-robot-data's `robots/`.
        pub urdf: &'static str,
        pub feet: [(&'static str, &'static str); 2],
        pub corners: [[f64; 3]; 4],
        pub mu: f64,
        pub hand: &'static str,
        pub armature: f64,
        pub initial_q: fn(&Model) -> Vec<f64>,
    }

    /// TALOS (`talos_reduced.urdf`): sole corners x −0.111…0.100 m, y ±0.062 m, μ = 0.3 (TSID's
    /// TALOS demos), the right gripper's base link.
    pub const TALOS: StandReach = StandReach {
        robot: "talos",
        urdf: "talos_data/robots/talos_reduced.urdf",
        feet: [("right_foot", "right_sole_link"), ("left_foot", "left_sole_link")],
        corners: [[0.100, 0.062, 0.0], [-0.111, 0.062, 0.0], [-0.111, -0.062, 0.0], [0.100, -0.062, 0.0]],
        mu: 0.3,
        hand: TALOS_HAND,
        armature: 0.0,
        initial_q: talos_initial_q,
    };

    /// Romeo (`romeo.urdf`, nv 61): soles 0.22 × 0.12 m around the sole frames, μ = 0.3, the right
    /// wrist; armature 0.01 on the actuated dofs, as in `crate::robots` (its 24 finger bodies
    /// are massless).
    pub const ROMEO: StandReach = StandReach {
        robot: "romeo",
        urdf: "romeo_description/urdf/romeo.urdf",
        feet: [("right_foot", "r_sole"), ("left_foot", "l_sole")],
        corners: [[0.11, 0.06, 0.0], [-0.11, 0.06, 0.0], [-0.11, -0.06, 0.0], [0.11, -0.06, 0.0]],
        mu: 0.3,
        hand: "r_wrist",
        armature: 0.01,
        initial_q: romeo_initial_q,
    };

    impl StandReach {
        /// The model from example-robot-data's `robots/` directory `erd`.
        pub fn model(&self, erd: &std::path::Path) -> Option<Arc<Model>> {
            let opts = UrdfOptions { free_flyer: true, package_dirs: vec![erd.to_path_buf()], allow_massless_bodies: self.armature > 0.0, ..Default::default() };
            let m = Model::from_urdf_file(erd.join(self.urdf), &opts).ok()?;
            if self.armature == 0.0 {
                return Some(Arc::new(m));
            }
            let mut arm = vec![self.armature; m.nv];
            arm[..6].fill(0.0);
            m.with_armature(&arm).ok().map(Arc::new)
        }

        /// The stack at `q`: two planar feet (the corners, `mu` 4-generator pyramids), then 5
        /// strict levels: joint position limits, joint velocity limits, CoM (kp 30), the hand's
        /// SE3 following a 1 Hz, 5 cm sinusoid along world y with feed-forward velocity and
        /// acceleration (kp 50), posture on all joints (kp 10); gains critically damped.
        pub fn controller(&self, m: &Arc<Model>, q: &[f64], form: Formulation) -> Controller {
            let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
            for (n, f) in self.feet {
                let pts = self.corners.iter().map(|c| Vector3::new(c[0], c[1], c[2])).collect();
                ctrl.add_contact(Contact::planar(n, f, pts).with_friction(Friction::Pyramid { mu: self.mu, generators: 4 }), 0.0, 0.0).unwrap();
            }
            let mut d = m.create_data();
            osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
            let com = osid_rbd::center_of_mass(m, &mut d, q, None, None).unwrap();
            let hand = osid_rbd::frame_placement(m, &d, m.frame_id(self.hand).unwrap());
            ctrl.push_task(Box::new(JointPositionLimits::new("position_limits")), 0).unwrap();
            ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
            ctrl.push_task(Box::new(Com::new("com", com, Gains::critical(30.0))), 2).unwrap();
            let mut se3 = Se3::new("right_hand", self.hand, hand, Gains::critical(50.0));
            let h0 = hand;
            se3.reference = Reference::Function(Arc::new(move |t: f64| {
                let w = std::f64::consts::TAU;
                let a = TALOS_AMPLITUDE;
                let mut s = Se3Sample::constant(SE3::new(h0.rotation, h0.translation + Vector3::new(0.0, a * (w * t).sin(), 0.0)));
                s.vel.linear.y = a * w * (w * t).cos();
                s.acc.linear.y = -a * w * w * (w * t).sin();
                s
            }));
            ctrl.push_task(Box::new(se3), 3).unwrap();
            ctrl.push_task(Box::new(Posture::all("posture", m, &q[7..], 10.0)), 4).unwrap();
            ctrl
        }
    }

    /// Romeo's hips, knees and ankles bent (pitch −0.2/0.4/−0.2), shoulders at 1.0 rad, elbows
    /// at mid-range (yaw ±0.8 rad), the right sole on the ground.
    pub fn romeo_initial_q(m: &Model) -> Vec<f64> {
        let mut q = osid_rbd::neutral(m);
        for (side, s) in [("R", 1.0), ("L", -1.0)] {
            for (j, v) in [("HipPitch", -0.2), ("KneePitch", 0.4), ("AnklePitch", -0.2), ("ShoulderPitch", 1.0), ("ElbowYaw", 0.8 * s)] {
                set_joint(m, &mut q, &format!("{side}{j}"), v);
            }
        }
        place_on_ground(m, &mut q, "r_sole");
        q
    }

    /// The TALOS stand-and-reach stack at `q` ([`TALOS`]'s [`StandReach::controller`]).
    pub fn talos_stand_reach(m: &Arc<Model>, q: &[f64], form: Formulation) -> Controller {
        TALOS.controller(m, q, form)
    }

    /// hrp2c (`robots/hrp2c/hrp2c.urdf`, free flyer).
    pub fn hrp2c_model() -> Arc<Model> {
        let root = crate::repo_root();
        let opts = UrdfOptions { free_flyer: true, package_dirs: vec![root.join("robots")], allow_massless_bodies: false, ..Default::default() };
        Arc::new(Model::from_urdf_file(root.join("robots/hrp2c/hrp2c.urdf"), &opts).expect("robots/hrp2c/hrp2c.urdf"))
    }

    /// hrp2c (robots/hrp2c) standing with the knees bent (legs 2/3/4 = −0.2/0.4/−0.2), elbows
    /// at −0.5, the right sole on the ground: the reach scenario's start.
    pub fn hrp2c_initial_q(m: &Model) -> Vec<f64> {
        let mut q = osid_rbd::neutral(m);
        for side in ["R", "L"] {
            for (j, v) in [("LEG_JOINT2", -0.2), ("LEG_JOINT3", 0.4), ("LEG_JOINT4", -0.2), ("ARM_JOINT3", -0.5)] {
                set_joint(m, &mut q, &format!("{side}{j}"), v);
            }
        }
        place_on_ground(m, &mut q, "r_sole");
        q
    }

    /// hrp2c (robots/hrp2c) crouched (legs 2/3/4 = −0.6/1.2/−0.6, arm 3 = −1.57), right sole on
    /// the ground.
    pub fn hrp2c_armchair_q(m: &Model) -> Vec<f64> {
        let mut q = osid_rbd::neutral(m);
        for side in ["R", "L"] {
            set_joint(m, &mut q, &format!("{side}LEG_JOINT2"), -0.6);
            set_joint(m, &mut q, &format!("{side}LEG_JOINT3"), 1.2);
            set_joint(m, &mut q, &format!("{side}LEG_JOINT4"), -0.6);
            set_joint(m, &mut q, &format!("{side}ARM_JOINT3"), -1.57);
        }
        place_on_ground(m, &mut q, "r_sole");
        q
    }

    /// The armchair-sized stack on hrp2c at `q`: four planar contacts (2 soles, 2 gripper
    /// patches of 5 cm), then joint position limits, joint velocity limits, hand SE3, gaze,
    /// waist (height + pitch) and posture levels.
    pub fn hrp2c_armchair(m: &Arc<Model>, q: &[f64], form: Formulation) -> Controller {
        let mut ctrl = Controller::new(m.clone(), ControllerOptions { formulation: form, ..Default::default() });
        ctrl.add_contact(Contact::rectangle("right_foot", "r_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
        ctrl.add_contact(Contact::rectangle("left_foot", "l_sole", 0.24, 0.136), 0.0, 0.0).unwrap();
        // Gripper patches: 5 cm squares; the frame's z points out of the patch, the reaction into it.
        for (n, f) in [("right_armrest", "r_gripper"), ("left_armrest", "l_gripper")] {
            ctrl.add_contact(Contact::rectangle(n, f, 0.05, 0.05).with_normal(Vector3::new(0.0, 0.0, -1.0)), 0.0, 0.0).unwrap();
        }
        let mut d = m.create_data();
        osid_rbd::forward_kinematics(m, &mut d, q).unwrap();
        let waist = osid_rbd::frame_placement(m, &d, m.frame_id("waist").unwrap());
        let hand = osid_rbd::frame_placement(m, &d, m.frame_id("r_wrist").unwrap());
        let cam = osid_rbd::frame_placement(m, &d, m.frame_id("head_camera").unwrap());
        ctrl.push_task(Box::new(JointPositionLimits::new("position_limits")), 0).unwrap();
        ctrl.push_task(Box::new(JointVelocityLimits::new("velocity_limits")), 1).unwrap();
        ctrl.push_task(Box::new(Se3::new("hand", "r_wrist", hand, Gains::critical(30.0))), 2).unwrap();
        let look = cam.act_point(&Vector3::new(0.1, 0.2, 1.0));
        ctrl.push_task(Box::new(Gaze::new("gaze", "head_camera", look, Gains::critical(20.0))), 3).unwrap();
        let w = SE3::new(waist.rotation, waist.translation + Vector3::new(0.0, 0.0, -0.05));
        ctrl.push_task(Box::new(Se3::new("waist", "waist", w, Gains::critical(20.0)).with_mask([false, false, true, false, true, false])), 4).unwrap();
        ctrl.push_task(Box::new(Posture::all("posture", m, &q[7..], 10.0)), 5).unwrap();
        ctrl
    }
}

/// hrp2c from the repository, with a free-flyer.
pub fn hrp2c() -> Model {
    let p = repo_root().join("robots/hrp2c/hrp2c.urdf");
    Model::from_urdf_file(p, &UrdfOptions { free_flyer: true, ..Default::default() }).expect("hrp2c")
}

/// The simulator benchmarks' controller: joint PD about `q0` plus gravity compensation (legs and
/// chest kp 3000 / kd 30, the other joints 400 / 40 times their diagonal inertia), as in
/// crates/sim/tests/standing.rs.
pub struct StandingPd {
    model: Model,
    data: osid_rbd::Data,
    q0: Vec<f64>,
    kp: Vec<f64>,
    kd: Vec<f64>,
    zero: Vec<f64>,
}

impl StandingPd {
    pub fn new(model: &Model, q0: &[f64]) -> StandingPd {
        let mut d = model.create_data();
        let m = osid_rbd::crba(model, &mut d, q0).expect("crba").clone();
        let (mut kp, mut kd) = (vec![], vec![]);
        for j in 2..model.njoints {
            let i = model.idx_v[j];
            if model.names[j].contains("LEG") || model.names[j].contains("CHEST") {
                kp.push(3000.0);
                kd.push(30.0);
            } else {
                kp.push(m[(i, i)] * 400.0);
                kd.push(m[(i, i)] * 40.0);
            }
        }
        StandingPd { model: model.clone(), data: d, q0: q0.to_vec(), kp, kd, zero: vec![0.0; model.nv] }
    }

    /// The actuated torques at `(q, v)` into `tau`.
    pub fn torque(&mut self, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let g = osid_rbd::rnea(&self.model, &mut self.data, q, &self.zero, &self.zero, None).expect("rnea");
        for i in 0..tau.len() {
            tau[i] = g[6 + i] + self.kp[i] * (self.q0[7 + i] - q[7 + i]) - self.kd[i] * v[6 + i];
        }
    }
}
