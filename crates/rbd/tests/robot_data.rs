//! example-robot-data: the URDFs that needed a loader change load with Pinocchio's nq, nv and
//! total mass (recorded below from `pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())`,
//! Pinocchio 3 with example-robot-data 6.0.0), and every named robot of `robot_data::ROBOTS` loads.
//! example-robot-data must be installed (scripts/test installs it into .venv): these tests fail,
//! not skip, without it. tests/python/test_robot_data.py compares every URDF with Pinocchio live.
use osid_rbd::{Model, RbdError, Shape, UrdfOptions, robot_data};

/// (URDF below robots/, nq, nv, total mass) with a free flyer, from Pinocchio.
const PINOCCHIO: &[(&str, usize, usize, f64)] = &[
    ("icub_description/robots/icub.urdf", 39, 38, 28.346871000000007),
    ("icub_description/robots/icub_reduced.urdf", 36, 35, 28.346871),
    ("romeo_description/urdf/romeo.urdf", 62, 61, 40.52936999999998),
    ("romeo_description/urdf/romeo_laas_small.urdf", 40, 39, 40.799980800000014),
    ("romeo_description/urdf/romeo_small.urdf", 38, 37, 40.52936999999998),
    ("talos_data/robots/talos_full_v2.urdf", 51, 50, 93.33572400000003),
    ("talos_data/robots/talos_reduced.urdf", 39, 38, 90.272192),
    ("tiago_description/robots/tiago.urdf", 57, 54, 65.89406699999999),
    ("tiago_description/robots/tiago_dual.urdf", 118, 107, 98.04571880000013),
    ("tiago_description/robots/tiago_no_hand.urdf", 21, 18, 64.96186700000001),
];

fn robots() -> std::path::PathBuf {
    robot_data::robots_dir().expect("example-robot-data is not installed (scripts/test installs it into .venv)")
}

fn total_mass(m: &Model) -> f64 {
    m.inertias.iter().map(|y| y.mass).sum()
}

/// The free-flyer options with exactly the allowances the URDF needs.
fn options(file: &str, robots: &std::path::Path) -> UrdfOptions {
    UrdfOptions {
        free_flyer: true,
        package_dirs: vec![robot_data::package_dir(robots)],
        allow_massless_bodies: file.ends_with("romeo.urdf") || file.ends_with("romeo_laas_small.urdf"),
        allow_invalid_inertias: file.starts_with("tiago_description/") || file.ends_with("romeo_laas_small.urdf"),
    }
}

#[test]
fn pinocchio_table_matches() {
    let robots = robots();
    for &(file, nq, nv, mass) in PINOCCHIO {
        let m = Model::from_urdf_file(robots.join(file), &options(file, &robots)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!((m.nq, m.nv), (nq, nv), "{file}");
        let got = total_mass(&m);
        assert!((got - mass).abs() <= 1e-9 * mass, "{file}: mass {got} vs Pinocchio's {mass}");
    }
}

#[test]
fn invalid_inertia_is_refused_naming_the_link() {
    let robots = robots();
    let file = "tiago_description/robots/tiago.urdf";
    let opts = UrdfOptions { allow_invalid_inertias: false, ..options(file, &robots) };
    match Model::from_urdf_file(robots.join(file), &opts) {
        Err(RbdError::InvalidInertia { link, reason, .. }) => {
            assert_eq!(link, "base_antenna_left_link");
            assert!(reason.contains("allow_invalid_inertias"), "{reason}");
        }
        other => panic!("expected InvalidInertia, got {other:?}"),
    }
}

#[test]
fn every_named_robot_loads_with_its_meshes() {
    let robots = robots();
    for e in robot_data::ROBOTS {
        let m = robot_data::load_from(e.name, &robots).unwrap_or_else(|err| panic!("{}: {err}", e.name));
        assert_eq!(m.has_free_flyer, e.free_flyer, "{}", e.name);
        let lost: Vec<_> = m.geometries.iter().filter(|g| matches!(&g.shape, Shape::Mesh { path: None, .. })).map(|g| &g.name).collect();
        // romeo_laas_small's visual meshes are absolute paths into a NAOqi SDK that
        // example-robot-data does not ship.
        assert!(lost.is_empty() || e.name == "romeo_laas_small", "{}: unresolved meshes {lost:?}", e.name);
    }
    let names: Vec<_> = robot_data::ROBOTS.iter().map(|e| e.name).collect();
    assert!(names.is_sorted(), "ROBOTS must stay sorted by name");
    assert_eq!(robot_data::load("romeo").map(|m| m.nv), Ok(61));
    assert!(matches!(robot_data::load("hrp7"), Err(RbdError::UnknownRobot { .. })));
}
