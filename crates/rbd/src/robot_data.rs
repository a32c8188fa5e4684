//! example-robot-data robots by name: `robot_data::load("talos")`, like Pinocchio's
//! `example_robot_data.load`.
//!
//! The package (`pip install example-robot-data`, which `scripts/test` does) puts its URDFs under
//! `<site-packages>/cmeel.prefix/share/example-robot-data/robots`. That directory is found
//! through `OSID_EXAMPLE_ROBOT_DATA` (the `robots/` directory itself), else in a `.venv` of the
//! start directory or one above it, else in `$VIRTUAL_ENV`. Its URDFs name meshes as
//! `package://example-robot-data/robots/...`, resolved against its grandparent (`share/`).
use crate::error::{RbdError, Result};
use crate::model::Model;
use crate::urdf::UrdfOptions;
use std::path::{Path, PathBuf};

/// One named robot of example-robot-data: its URDF and the loader options it needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RobotEntry {
    pub name: &'static str,
    /// Path of the URDF below the `robots/` directory.
    pub urdf: &'static str,
    /// Floating-base robots (humanoids, quadrupeds, flying robots) get a free flyer.
    pub free_flyer: bool,
    /// The URDF has moving bodies that are massless with their subtree (Romeo's fingers and
    /// romeo_laas_small's grippers).
    pub allow_massless_bodies: bool,
    /// The URDF has a non-positive-semidefinite link inertia (TIAGo's antennas, romeo_laas_small's
    /// body).
    pub allow_invalid_inertias: bool,
}

const fn entry(name: &'static str, urdf: &'static str, free_flyer: bool) -> RobotEntry {
    RobotEntry { name, urdf, free_flyer, allow_massless_bodies: false, allow_invalid_inertias: false }
}

const fn massless(e: RobotEntry) -> RobotEntry {
    RobotEntry { allow_massless_bodies: true, ..e }
}

const fn invalid_inertia(e: RobotEntry) -> RobotEntry {
    RobotEntry { allow_invalid_inertias: true, ..e }
}

/// The named robots, sorted by name.
pub const ROBOTS: &[RobotEntry] = &[
    entry("a1", "a1_description/urdf/a1.urdf", true),
    entry("alex", "alex_description/urdf/alex_nub_hands.urdf", true),
    entry("allegro_left_hand", "allegro_hand_description/urdf/allegro_left_hand.urdf", false),
    entry("allegro_right_hand", "allegro_hand_description/urdf/allegro_right_hand.urdf", false),
    entry("anymal", "anymal_b_simple_description/robots/anymal.urdf", true),
    entry("anymal_c", "anymal_c_simple_description/urdf/anymal.urdf", true),
    entry("anymal_kinova", "anymal_b_simple_description/robots/anymal-kinova.urdf", true),
    entry("asr_twodof", "asr_twodof_description/urdf/TwoDofs.urdf", false),
    entry("b1", "b1_description/urdf/b1.urdf", true),
    entry("b1_z1", "b1_description/urdf/b1-z1.urdf", true),
    entry("baxter", "baxter_description/urdf/baxter.urdf", false),
    entry("bolt", "bolt_description/robots/bolt.urdf", true),
    entry("borinot", "borinot_description/urdf/borinot_flying_arm_2.urdf", true),
    entry("centauro", "centauro_description/urdf/centauro.urdf", true),
    entry("double_pendulum", "double_pendulum_description/urdf/double_pendulum.urdf", false),
    entry("double_pendulum_continuous", "double_pendulum_description/urdf/double_pendulum_continuous.urdf", false),
    entry("double_pendulum_simple", "double_pendulum_description/urdf/double_pendulum_simple.urdf", false),
    entry("finger_edu", "finger_edu_description/robots/finger_edu.urdf", false),
    entry("g1", "g1_description/urdf/g1_29dof_rev_1_0.urdf", true),
    entry("g1_with_hands", "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf", true),
    entry("go1", "go1_description/urdf/go1.urdf", true),
    entry("go2", "go2_description/urdf/go2.urdf", true),
    entry("hector", "hector_description/robots/quadrotor_base.urdf", true),
    entry("hextilt", "hextilt_description/urdf/hextilt_flying_arm_5.urdf", true),
    entry("human", "human_description/robots/human.urdf", true),
    entry("hyq", "hyq_description/robots/hyq_no_sensors.urdf", true),
    entry("icub", "icub_description/robots/icub.urdf", true),
    entry("icub_reduced", "icub_description/robots/icub_reduced.urdf", true),
    entry("iris", "iris_description/robots/iris_simple.urdf", true),
    entry("kinova", "kinova_description/robots/kinova.urdf", false),
    entry("laikago", "laikago_description/urdf/laikago.urdf", true),
    entry("panda", "panda_description/urdf/panda.urdf", false),
    entry("panda_collision", "panda_description/urdf/panda_collision.urdf", false),
    entry("pr2", "pr2_description/urdf/pr2.urdf", false),
    entry("quadruped", "quadruped_description/urdf/quadruped.urdf", true),
    massless(entry("romeo", "romeo_description/urdf/romeo.urdf", true)),
    massless(invalid_inertia(entry("romeo_laas_small", "romeo_description/urdf/romeo_laas_small.urdf", true))),
    entry("romeo_small", "romeo_description/urdf/romeo_small.urdf", true),
    entry("simple_humanoid", "simple_humanoid_description/urdf/simple_humanoid.urdf", true),
    entry("simple_humanoid_classical", "simple_humanoid_description/urdf/simple_humanoid_classical.urdf", true),
    entry("so100", "so_arm_description/urdf/so100.urdf", false),
    entry("so101", "so_arm_description/urdf/so101.urdf", false),
    entry("solo12", "solo_description/robots/solo12.urdf", true),
    entry("solo8", "solo_description/robots/solo.urdf", true),
    entry("talos", "talos_data/robots/talos_reduced.urdf", true),
    entry("talos_arm", "talos_data/robots/talos_left_arm.urdf", false),
    entry("talos_box", "talos_data/robots/talos_reduced_box.urdf", true),
    entry("talos_full", "talos_data/robots/talos_full_v2.urdf", true),
    entry("talos_full_box", "talos_data/robots/talos_full_v2_box.urdf", true),
    invalid_inertia(entry("tiago", "tiago_description/robots/tiago.urdf", false)),
    invalid_inertia(entry("tiago_dual", "tiago_description/robots/tiago_dual.urdf", false)),
    invalid_inertia(entry("tiago_no_hand", "tiago_description/robots/tiago_no_hand.urdf", false)),
    entry("tiago_pro", "tiago_pro_description/robots/tiago_pro.urdf", false),
    entry("ur10", "ur_description/urdf/ur10_robot.urdf", false),
    entry("ur10_limited", "ur_description/urdf/ur10_joint_limited_robot.urdf", false),
    entry("ur3", "ur_description/urdf/ur3_robot.urdf", false),
    entry("ur3_gripper", "ur_description/urdf/ur3_gripper.urdf", false),
    entry("ur3_limited", "ur_description/urdf/ur3_joint_limited_robot.urdf", false),
    entry("ur5", "ur_description/urdf/ur5_robot.urdf", false),
    entry("ur5_gripper", "ur_description/urdf/ur5_gripper.urdf", false),
    entry("ur5_limited", "ur_description/urdf/ur5_joint_limited_robot.urdf", false),
    entry("xarm7", "xarm_description/urdf/xarm7.urdf", false),
    entry("z1", "z1_description/urdf/z1.urdf", false),
];

/// The entry of a robot name.
pub fn entry_of(name: &str) -> Result<&'static RobotEntry> {
    ROBOTS.iter().find(|e| e.name == name).ok_or_else(|| RbdError::UnknownRobot {
        name: name.to_string(),
        known: ROBOTS.iter().map(|e| e.name).collect::<Vec<_>>().join(", "),
    })
}

/// example-robot-data's `robots/` directory, searched from `start` (see the module documentation).
pub fn robots_dir_from(start: &Path) -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("OSID_EXAMPLE_ROBOT_DATA") {
        return Some(d.into());
    }
    let in_venv = |venv: PathBuf| -> Option<PathBuf> {
        std::fs::read_dir(venv.join("lib"))
            .ok()?
            .flatten()
            .map(|e| e.path().join("site-packages/cmeel.prefix/share/example-robot-data/robots"))
            .find(|p| p.is_dir())
    };
    let abs = std::fs::canonicalize(start).unwrap_or_else(|_| start.to_path_buf());
    abs.ancestors().find_map(|d| in_venv(d.join(".venv"))).or_else(|| in_venv(std::env::var_os("VIRTUAL_ENV")?.into()))
}

/// example-robot-data's `robots/` directory, searched from the current directory.
pub fn robots_dir() -> Result<PathBuf> {
    let cwd = std::env::current_dir().unwrap_or_default();
    robots_dir_from(&cwd).ok_or(RbdError::RobotDataNotFound)
}

/// The directory `package://` URIs of example-robot-data resolve against (`share/`).
pub fn package_dir(robots: &Path) -> PathBuf {
    robots.parent().and_then(Path::parent).map(Path::to_path_buf).unwrap_or_else(|| robots.to_path_buf())
}

/// The loader options of a named robot whose `robots/` directory is `robots`.
pub fn options(entry: &RobotEntry, robots: &Path) -> UrdfOptions {
    UrdfOptions {
        free_flyer: entry.free_flyer,
        package_dirs: vec![package_dir(robots)],
        allow_massless_bodies: entry.allow_massless_bodies,
        allow_invalid_inertias: entry.allow_invalid_inertias,
    }
}

/// Loads a named robot from example-robot-data's `robots/` directory `robots`.
pub fn load_from(name: &str, robots: &Path) -> Result<Model> {
    let e = entry_of(name)?;
    Model::from_urdf_file(robots.join(e.urdf), &options(e, robots))
}

/// Loads a named robot (e.g. `"talos"`, `"romeo"`, `"solo12"`) from the example-robot-data found
/// from the current directory, with its entry's options ([`ROBOTS`]).
pub fn load(name: &str) -> Result<Model> {
    load_from(name, &robots_dir()?)
}
