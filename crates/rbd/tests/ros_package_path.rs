//! `package://` URIs resolve through `ROS_PACKAGE_PATH` after the loader's `package_dirs`. The
//! only test of this binary: it sets the process environment.
use osid_rbd::{Model, Shape, UrdfOptions};

#[test]
fn package_uri_resolves_through_ros_package_path() {
    let tmp = std::env::temp_dir().join(format!("osid_ros_package_path_{}", std::process::id()));
    let mesh = tmp.join("ws/src/my_robot/meshes/part.stl");
    std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
    std::fs::write(&mesh, "solid p\nendsolid p\n").unwrap();
    let urdf = r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
        <collision><geometry><mesh filename="package://my_robot/meshes/part.stl"/></geometry></collision></link></robot>"#;
    let path_of = |m: &Model| match &m.geometries[0].shape {
        Shape::Mesh { path, .. } => path.clone(),
        other => panic!("not a mesh: {other:?}"),
    };
    let opts = UrdfOptions { free_flyer: true, ..Default::default() };
    let elsewhere = tmp.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    // SAFETY: this binary's only test; no other thread reads the environment meanwhile.
    unsafe { std::env::set_var("ROS_PACKAGE_PATH", format!("{}::{}", elsewhere.display(), tmp.join("ws/src").display())) };
    let found = path_of(&Model::from_urdf_str(urdf, &opts).unwrap());
    assert_eq!(found.as_deref(), Some(mesh.as_path()));
    // The loader's package_dirs come first; an unknown package stays unresolved.
    let first = tmp.join("first/my_robot/meshes");
    std::fs::create_dir_all(&first).unwrap();
    std::fs::write(first.join("part.stl"), "solid p\nendsolid p\n").unwrap();
    let with_dirs = UrdfOptions { package_dirs: vec![tmp.join("first")], ..opts.clone() };
    assert_eq!(path_of(&Model::from_urdf_str(urdf, &with_dirs).unwrap()), Some(first.join("part.stl")));
    unsafe { std::env::set_var("ROS_PACKAGE_PATH", elsewhere.as_os_str()) };
    assert_eq!(path_of(&Model::from_urdf_str(urdf, &opts).unwrap()), None);
    unsafe { std::env::remove_var("ROS_PACKAGE_PATH") };
    std::fs::remove_dir_all(&tmp).ok();
}
