#![allow(dead_code)]
use nalgebra::{Matrix3, Vector3};
use osid_rbd::SE3;
use osid_sim::{EnvObject, EnvShape, Scene};
use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A camera at `(x, y, h)` looking straight down (image x along world x, image y along −y).
pub fn looking_down(x: f64, y: f64, h: f64) -> SE3 {
    let r = Matrix3::from_columns(&[Vector3::x(), -Vector3::y(), -Vector3::z()]);
    SE3 { rotation: r, translation: Vector3::new(x, y, h) }
}

/// Flat ground with one box of `size` centred at `(x, y)` on it.
pub fn ground_with_box(x: f64, y: f64, size: [f64; 3]) -> Scene {
    Scene::flat(0.8).with(EnvObject {
        name: "stone".into(),
        shape: EnvShape::Box { size: Vector3::new(size[0], size[1], size[2]) },
        pose: SE3 { rotation: Matrix3::identity(), translation: Vector3::new(x, y, 0.5 * size[2]) },
        friction: 0.8,
    })
}
