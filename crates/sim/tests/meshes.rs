//! Mesh files through `mesh_io` (mesh-loader): OBJ, ASCII and binary STL made here, Romeo's
//! COLLADA meshes from example-robot-data (which must be installed: scripts/test does), and Romeo
//! built in the simulator with its collision geometry.
use osid_rbd::robot_data;
use osid_sim::mesh_io::load_mesh;
use osid_sim::{Scene, SimError, SimOptions, Simulator};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("osid_sim_meshes_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn obj_and_stl_files() {
    // A unit square as one quad (fanned into two triangles) and a negative (relative) index.
    let obj = tmp("square.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf -4 -2 -1\n").unwrap();
    let m = load_mesh(&obj).unwrap();
    assert_eq!(m.triangles.len(), 3);
    let (lo, hi) = m.bounds().unwrap();
    assert_eq!((lo.x, hi.x, hi.y, hi.z), (0.0, 1.0, 1.0, 0.0));
    let ascii = tmp("tri.stl");
    std::fs::write(&ascii, "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 2 0 0\nvertex 0 3 0\nendloop\nendfacet\nendsolid t\n").unwrap();
    let m = load_mesh(&ascii).unwrap();
    assert_eq!(m.triangles.len(), 1);
    assert_eq!(m.bounds().unwrap().1, nalgebra::Vector3::new(2.0, 3.0, 0.0));
    let mut bin = vec![0u8; 80];
    bin.extend(2u32.to_le_bytes());
    for t in 0..2 {
        bin.extend([0f32; 3].iter().flat_map(|x| x.to_le_bytes()));
        for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, t as f32], [0.0, 1.0, 0.5]] {
            bin.extend(v.iter().flat_map(|x| x.to_le_bytes()));
        }
        bin.extend([0u8; 2]);
    }
    let path = tmp("bin.STL");
    std::fs::write(&path, &bin).unwrap();
    let m = load_mesh(&path).unwrap();
    assert_eq!(m.triangles.len(), 2);
    assert_eq!(m.bounds().unwrap().1.z, 1.0);
}

#[test]
fn bad_mesh_files_are_typed_errors() {
    let e = load_mesh(&tmp("missing.stl")).unwrap_err();
    assert!(matches!(e, SimError::MissingMesh { .. }), "{e}");
    let bad_index = tmp("bad_index.obj");
    std::fs::write(&bad_index, "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    assert!(matches!(load_mesh(&bad_index), Err(SimError::BadMesh { .. })));
    let garbage = tmp("garbage.dae");
    std::fs::write(&garbage, "<COLLADA><library_geometries><geometry><mesh>").unwrap();
    assert!(matches!(load_mesh(&garbage), Err(SimError::BadMesh { .. })));
    let unknown = tmp("mesh.ply");
    std::fs::write(&unknown, "ply\n").unwrap();
    assert!(matches!(load_mesh(&unknown), Err(SimError::BadMesh { .. })));
}

fn robots() -> PathBuf {
    robot_data::robots_dir().expect("example-robot-data is not installed (scripts/test installs it into .venv)")
}

/// Romeo's left ankle (COLLADA, in centimetres scaled by its node transform to metres).
#[test]
fn romeo_collada_mesh() {
    let m = load_mesh(&robots().join("romeo_description/meshes/V1/collision/LAnkleRoll.dae")).unwrap();
    let (lo, hi) = m.bounds().unwrap();
    let size = hi - lo;
    println!("LAnkleRoll.dae: {} vertices, {} triangles, bounding box {lo:?} .. {hi:?}", m.vertices.len(), m.triangles.len());
    assert!(m.vertices.len() > 500 && m.triangles.len() > 500, "{} vertices", m.vertices.len());
    // A foot: some 10-35 cm long, 5-20 cm wide and high.
    assert!((0.10..0.35).contains(&size.x.max(size.y)), "{size:?}");
    assert!((0.05..0.20).contains(&size.x.min(size.y)) && (0.03..0.20).contains(&size.z), "{size:?}");
}

#[test]
fn romeo_has_collision_geometry_in_the_simulator() {
    let model = robot_data::load_from("romeo", &robots()).unwrap().with_armature(&[0.0; 61].map(|_| 0.01)).unwrap();
    let n = model.geometries.iter().filter(|g| g.role == osid_rbd::GeometryRole::Collision && g.parent_joint != 0).count();
    let sim = Simulator::new(model, &Scene::flat(0.8), SimOptions::default()).unwrap();
    assert!(n >= 20, "{n} collision geometries");
    assert_eq!(sim.collision_shapes().len(), n);
    assert!(sim.collision_shapes().iter().all(|s| s.radius > 0.005 && s.radius < 0.5));
}
