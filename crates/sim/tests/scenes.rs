//! Scene files, environment shapes and typed errors.
mod common;
use common::*;
use osid_rbd::{Model, UrdfOptions};
use osid_sim::*;
use std::path::PathBuf;

fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn find<'a>(s: &'a Scene, name: &str) -> &'a EnvObject {
    s.objects.iter().find(|o| o.name == name).unwrap_or_else(|| panic!("no object {name}"))
}

fn top(o: &EnvObject) -> f64 {
    match &o.shape {
        EnvShape::Box { size } => o.pose.translation.z + 0.5 * size.z,
        _ => panic!(),
    }
}

#[test]
fn example_scenes_load_with_the_stated_dimensions() {
    let flat = Scene::from_file(scene_path("flat.toml")).unwrap();
    assert_eq!(flat.objects.len(), 1);
    let chair = Scene::from_file(scene_path("armchair.toml")).unwrap();
    assert!((top(find(&chair, "seat")) - 0.42).abs() < 1e-12);
    assert!((top(find(&chair, "armrest_left")) - 0.62).abs() < 1e-12);
    assert!((top(find(&chair, "armrest_right")) - 0.62).abs() < 1e-12);
    assert!(top(find(&chair, "back")) > 0.8);
    let ladder = Scene::from_file(scene_path("ladder.toml")).unwrap();
    let rungs: Vec<_> = ladder.objects.iter().filter(|o| o.name.starts_with("rung")).collect();
    assert!(rungs.len() >= 3);
    for (k, r) in rungs.iter().enumerate() {
        assert!((top(r) - 0.22 * (k + 1) as f64).abs() < 1e-9, "rung{k} top {}", top(r));
    }
    for w in rungs.windows(2) {
        // Sized to hrp2c: 0.22 m apart vertically, 0.234 m along the rails (70°).
        let d = w[1].pose.translation - w[0].pose.translation;
        assert!((d.z - 0.22).abs() < 1e-9 && (d.norm() - 0.22 / 70f64.to_radians().sin()).abs() < 1e-4, "{}", d.norm());
        let angle = d.z.atan2(d.x).to_degrees();
        assert!((angle - 70.0).abs() < 0.01, "{angle}");
    }
    let rough = Scene::from_file(scene_path("rough.toml")).unwrap();
    let rough2 = Scene::from_file(scene_path("rough.toml")).unwrap();
    assert_eq!(rough, rough2, "same seed, same scene");
    assert!(rough.objects.iter().filter(|o| o.name.starts_with("pebble")).count() == 40);
    // Every scene builds a simulator.
    for s in [&flat, &chair, &ladder, &rough] {
        Simulator::new(hrp2c(true), s, SimOptions::default()).unwrap();
    }
}

#[test]
fn bad_scene_inputs_are_typed_errors() {
    let e = Scene::from_toml_str("[[object]]\nname = \"c\"\ntype = \"cone\"\n", None).unwrap_err();
    assert!(matches!(e, SimError::UnknownShape { ref shape, .. } if shape == "cone"), "{e}");
    let e = Scene::from_toml_str("[[object]]\nname = \"m\"\ntype = \"trimesh\"\nfile = \"does/not/exist.obj\"\n", None).unwrap_err();
    assert!(matches!(e, SimError::MissingMesh { .. }), "{e}");
    let e = Scene::from_toml_str("[[object]]\nname = \"b\"\ntype = \"box\"\n", None).unwrap_err();
    assert!(matches!(e, SimError::MissingField { field: "size", .. }), "{e}");
    let e = Scene::from_toml_str("[[object]\n", None).unwrap_err();
    assert!(matches!(e, SimError::SceneSyntax(_)), "{e}");
    let e = Scene::from_file("/nonexistent/scene.toml").unwrap_err();
    assert!(matches!(e, SimError::Io { .. }), "{e}");
    // A robot whose collision mesh is missing.
    let urdf = r#"<robot name="m"><link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
      <collision><geometry><mesh filename="package://nowhere/x.stl"/></geometry></collision></link></robot>"#;
    let model = Model::from_urdf_str(urdf, &UrdfOptions { free_flyer: true, ..Default::default() }).unwrap();
    let e = Simulator::new(model, &Scene::flat(0.8), SimOptions::default()).err().unwrap();
    assert!(matches!(e, SimError::MissingMesh { .. }), "{e}");
}

#[test]
fn blow_up_reports_the_step_number() {
    let model = Model::from_urdf_file(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/arm3.urdf"), &UrdfOptions::default()).unwrap();
    let mut sim = Simulator::new(model, &Scene::empty(), SimOptions::default()).unwrap();
    sim.step(&[0.0; 4]).unwrap();
    sim.step(&[0.0; 4]).unwrap();
    // Absurd but finite torques: the state overflows within a few steps, and the step that
    // produced the non-finite state is named.
    let mut err = None;
    for k in 3..20u64 {
        if let Err(e) = sim.step(&[1e308, -1e308, 1e308, 1e308]) {
            err = Some((k, e));
            break;
        }
    }
    let (k, e) = err.expect("never diverged");
    println!("diverged: {e}");
    assert!(matches!(e, SimError::Diverged { step, .. } if step == k), "{e}");
    let e = sim.step(&[f64::NAN, 0.0, 0.0, 0.0]).unwrap_err();
    assert!(matches!(e, SimError::NonFiniteInput { index: 0, .. }), "{e}");
}

/// A box resting on a flat heightfield, a triangle-mesh floor (file) and a box obstacle.
#[test]
fn box_rests_on_heightfield_trimesh_and_box() {
    let dir = std::env::temp_dir().join("osid_sim_test_mesh");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("floor.obj"), "v -2 -2 0\nv 2 -2 0\nv 2 2 0\nv -2 2 0\nf 1 2 3\nf 1 3 4\n").unwrap();
    let scenes = [
        "[[object]]\ntype = \"heightfield\"\nsize = [2.0, 2.0]\nheights = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n".to_string(),
        "[[object]]\ntype = \"trimesh\"\nfile = \"floor.obj\"\n".to_string(),
        "[[object]]\ntype = \"box\"\nsize = [1.0, 1.0, 0.5]\nposition = [0.0, 0.0, -0.25]\n".to_string(),
    ];
    for s in &scenes {
        let scene = Scene::from_toml_str(s, Some(&dir)).unwrap();
        let mut sim = Simulator::new(box_model([0.2, 0.2, 0.2], 1.0), &scene, SimOptions::default()).unwrap();
        let mut q = osid_rbd::neutral(sim.model());
        q[2] = 0.12;
        sim.set_state(&q, &[0.0; 6]).unwrap();
        for _ in 0..1500 {
            sim.step(&[]).unwrap();
        }
        let fz: f64 = sim.contacts().iter().map(|c| c.force.z).sum();
        println!("{}: z = {:.7}, Σ f_z = {fz:.6} N, {} contacts", s.lines().nth(1).unwrap(), sim.q()[2], sim.contacts().len());
        assert!((sim.q()[2] - 0.1).abs() < 1e-4);
        assert!((fz - 9.81).abs() < 1e-3);
    }
}

/// `seed` reseeds every generator: the same seed draws the same layout, another seed another,
/// and no seed the file's own; the drawn stones keep the file's ranges.
#[test]
fn a_seed_redraws_the_random_boxes() {
    let p = scene_path("rough_walk.toml");
    let tops = |s: &Scene| s.objects.iter().filter(|o| o.name.starts_with("stone")).map(|o| (o.pose.translation.x, top(o))).collect::<Vec<_>>();
    let own = tops(&Scene::from_file(&p).unwrap());
    let one = tops(&Scene::from_file_seeded(&p, Some(1)).unwrap());
    let two = tops(&Scene::from_file_seeded(&p, Some(2)).unwrap());
    assert_eq!(own, one, "the file's seed is 1");
    assert_ne!(one, two);
    assert_eq!(two, tops(&Scene::from_file_seeded(&p, Some(2)).unwrap()));
    assert_eq!(two.len(), 20);
    assert!(two.iter().all(|(x, h)| (0.35..=2.2).contains(x) && (0.01 - 1e-9..=0.04 + 1e-9).contains(h)), "{two:?}");
}
