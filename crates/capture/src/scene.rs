//! Building Foxglove scene entities from [`Geometry`] and marker data.

use std::collections::HashMap;

use foxglove::bytes::Bytes;
use foxglove::messages as fx;

use crate::types::{Geometry, Pose, Shape};

pub(crate) fn timestamp(ns: u64) -> fx::Timestamp {
    let sec = (ns / 1_000_000_000).min(u32::MAX as u64) as u32;
    fx::Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

pub(crate) fn vec3(v: [f64; 3]) -> fx::Vector3 {
    fx::Vector3 {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

pub(crate) fn point3(v: [f64; 3]) -> fx::Point3 {
    fx::Point3 {
        x: v[0],
        y: v[1],
        z: v[2],
    }
}

pub(crate) fn quat(q: [f64; 4]) -> fx::Quaternion {
    fx::Quaternion {
        x: q[0],
        y: q[1],
        z: q[2],
        w: q[3],
    }
}

pub(crate) fn pose(p: &Pose) -> fx::Pose {
    fx::Pose {
        position: Some(vec3(p.translation)),
        orientation: Some(quat(p.rotation)),
    }
}

pub(crate) fn color(c: [f32; 4]) -> fx::Color {
    fx::Color {
        r: c[0] as f64,
        g: c[1] as f64,
        b: c[2] as f64,
        a: c[3] as f64,
    }
}

pub(crate) fn sphere(center: [f64; 3], diameter: f64, c: [f32; 4]) -> fx::SpherePrimitive {
    fx::SpherePrimitive {
        pose: Some(pose(&Pose::from_translation(center))),
        size: Some(vec3([diameter; 3])),
        color: Some(color(c)),
    }
}

/// The unit quaternion rotating +x onto the direction of `d` (`None` for a zero or non-finite
/// vector), and `|d|`.
pub(crate) fn x_to(d: [f64; 3]) -> Option<([f64; 4], f64)> {
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if !n.is_finite() || n < 1e-12 {
        return None;
    }
    let u = [d[0] / n, d[1] / n, d[2] / n];
    // q = (x × u, 1 + x·u), normalised; antiparallel: half turn about z.
    let w = 1.0 + u[0];
    let q = if w < 1e-9 {
        [0.0, 0.0, 1.0, 0.0]
    } else {
        let (x, y, z) = (0.0, -u[2], u[1]);
        let m = (x * x + y * y + z * z + w * w).sqrt();
        [x / m, y / m, z / m, w / m]
    };
    Some((q, n))
}

/// Head length of the force arrows (m); the shaft is `force_scale · |f|`.
pub(crate) const ARROW_HEAD_LENGTH: f64 = 0.03;

/// A force arrow starting at `at`, along `f`, shaft `scale · |f|` long.
pub(crate) fn arrow(
    at: [f64; 3],
    f: [f64; 3],
    scale: f64,
    c: [f32; 4],
) -> Option<fx::ArrowPrimitive> {
    let (q, n) = x_to(f)?;
    let len = scale * n;
    if !len.is_finite() || !at.iter().all(|x| x.is_finite()) {
        return None;
    }
    Some(fx::ArrowPrimitive {
        pose: Some(pose(&Pose::new(at, q))),
        shaft_length: len,
        shaft_diameter: 0.01,
        head_length: ARROW_HEAD_LENGTH,
        head_diameter: 0.025,
        color: Some(color(c)),
    })
}

fn media_type(url: &str) -> &'static str {
    let lower = url.to_ascii_lowercase();
    if lower.ends_with(".stl") {
        "model/stl"
    } else if lower.ends_with(".dae") {
        "model/vnd.collada+xml"
    } else if lower.ends_with(".glb") {
        "model/gltf-binary"
    } else if lower.ends_with(".gltf") {
        "model/gltf+json"
    } else if lower.ends_with(".obj") {
        "model/obj"
    } else {
        ""
    }
}

/// `file://` + absolute path for bare absolute paths; URLs and relative paths are kept.
pub(crate) fn mesh_url(url: &str) -> String {
    if url.contains("://") || !url.starts_with('/') {
        url.to_string()
    } else {
        format!("file://{url}")
    }
}

/// The bytes of local mesh files, read once per file, embedded in the models so that a log
/// shows its meshes on another machine or after the files moved. Foxglove loads a model's `url`
/// when it is non-empty and its `data` only otherwise, so an embedded model has no URL.
pub(crate) struct MeshFiles {
    embed: bool,
    read: HashMap<String, Bytes>,
}

impl MeshFiles {
    /// Embeds the local mesh files of `geometry` when their sizes add up to at most `limit`
    /// bytes.
    pub(crate) fn new<'g>(geometry: impl Iterator<Item = &'g Geometry>, limit: u64) -> Self {
        let mut files: Vec<&str> = geometry
            .filter_map(|g| match &g.shape {
                Shape::Mesh { url, .. } => local_path(url),
                _ => None,
            })
            .collect();
        files.sort_unstable();
        files.dedup();
        let total: u64 = files
            .iter()
            .filter_map(|p| std::fs::metadata(p).ok())
            .map(|m| m.len())
            .sum();
        MeshFiles {
            embed: limit > 0 && total <= limit,
            read: HashMap::new(),
        }
    }

    /// The file's bytes for a `file://` URL or an absolute path; empty when not embedding, for
    /// other URLs, or when the file cannot be read (the model then has its URL only).
    fn bytes(&mut self, url: &str) -> Bytes {
        let Some(path) = local_path(url).filter(|_| self.embed) else {
            return Bytes::new();
        };
        self.read
            .entry(path.to_string())
            .or_insert_with(|| std::fs::read(path).map(Bytes::from).unwrap_or_default())
            .clone()
    }

    /// The model's `(url, data)`: the embedded bytes with no URL; otherwise the package-relative
    /// URI when there is one, else the mesh's URL.
    fn source(&mut self, url: &str, package_url: Option<&str>) -> (String, Bytes) {
        let data = self.bytes(url);
        if !data.is_empty() {
            (String::new(), data)
        } else {
            (
                package_url.map_or_else(|| mesh_url(url), str::to_string),
                data,
            )
        }
    }
}

/// The file of a `file://` URL or an absolute path.
fn local_path(url: &str) -> Option<&str> {
    Some(url.strip_prefix("file://").unwrap_or(url)).filter(|p| p.starts_with('/'))
}

/// Adds the primitives of `g` to `e` (in `e`'s frame, which is `g.frame`).
pub(crate) fn add_geometry(e: &mut fx::SceneEntity, g: &Geometry, meshes: &mut MeshFiles) {
    let c = Some(color(g.color));
    match &g.shape {
        Shape::Box { size } => e.cubes.push(cube(&g.pose, *size, c)),
        Shape::Sphere { radius } => e.spheres.push(ball(&g.pose, *radius, c)),
        Shape::Cylinder { radius, length } => {
            e.cylinders.push(cylinder(&g.pose, *radius, *length, c))
        }
        Shape::Capsule { radius, length } => {
            e.cylinders.push(cylinder(&g.pose, *radius, *length, c));
            for s in [-0.5, 0.5] {
                let center = g.pose.transform_point([0.0, 0.0, s * length]);
                e.spheres
                    .push(ball(&Pose::new(center, g.pose.rotation), *radius, c));
            }
        }
        Shape::Mesh {
            url,
            package_url,
            scale,
        } => {
            let (model_url, data) = meshes.source(url, package_url.as_deref());
            e.models.push(fx::ModelPrimitive {
                pose: Some(pose(&g.pose)),
                scale: Some(vec3(*scale)),
                color: c,
                override_color: true,
                url: model_url,
                media_type: media_type(url).to_string(),
                data,
            })
        }
        Shape::Plane { half_extent } => {
            // A thin slab whose top face is the plane.
            const THICKNESS: f64 = 0.002;
            let center = g.pose.transform_point([0.0, 0.0, -0.5 * THICKNESS]);
            let size = [2.0 * half_extent, 2.0 * half_extent, THICKNESS];
            e.cubes
                .push(cube(&Pose::new(center, g.pose.rotation), size, c))
        }
        Shape::Triangles {
            vertices,
            triangles,
        } => e
            .triangles
            .push(triangle_list(&g.pose, vertices, triangles, c)),
    }
}

fn cube(p: &Pose, size: [f64; 3], color: Option<fx::Color>) -> fx::CubePrimitive {
    fx::CubePrimitive {
        pose: Some(pose(p)),
        size: Some(vec3(size)),
        color,
    }
}

fn ball(p: &Pose, radius: f64, color: Option<fx::Color>) -> fx::SpherePrimitive {
    fx::SpherePrimitive {
        pose: Some(pose(p)),
        size: Some(vec3([2.0 * radius; 3])),
        color,
    }
}

fn cylinder(p: &Pose, radius: f64, length: f64, color: Option<fx::Color>) -> fx::CylinderPrimitive {
    fx::CylinderPrimitive {
        pose: Some(pose(p)),
        size: Some(vec3([2.0 * radius, 2.0 * radius, length])),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    }
}

/// A triangle list; triangles with an index past the vertices are dropped.
fn triangle_list(
    p: &Pose,
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    color: Option<fx::Color>,
) -> fx::TriangleListPrimitive {
    let n = vertices.len();
    let indices: Vec<u32> = triangles
        .iter()
        .filter(|t| t.iter().all(|&i| (i as usize) < n))
        .flat_map(|t| t.iter().copied())
        .collect();
    fx::TriangleListPrimitive {
        pose: Some(pose(p)),
        points: vertices.iter().map(|&v| point3(v)).collect(),
        color,
        colors: Vec::new(),
        indices,
    }
}

/// `/scene/robot`: one frame-locked entity per frame carrying geometry, in order of first
/// appearance.
pub(crate) fn robot_scene(geometry: &[Geometry], meshes: &mut MeshFiles) -> fx::SceneUpdate {
    let mut entities: Vec<fx::SceneEntity> = Vec::new();
    for g in geometry {
        let frame = if g.frame.is_empty() {
            "world"
        } else {
            g.frame.as_str()
        };
        let i = match entities.iter().position(|e| e.frame_id == frame) {
            Some(i) => i,
            None => {
                entities.push(fx::SceneEntity {
                    frame_id: frame.to_string(),
                    id: format!("robot/{frame}"),
                    frame_locked: true,
                    ..Default::default()
                });
                entities.len() - 1
            }
        };
        add_geometry(&mut entities[i], g, meshes);
    }
    fx::SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// `/scene/environment`: one entity per object (`env/<name>`, or `env/<index>` when unnamed).
pub(crate) fn environment_scene(geometry: &[Geometry], meshes: &mut MeshFiles) -> fx::SceneUpdate {
    let entities = geometry
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let frame = if g.frame.is_empty() {
                "world"
            } else {
                g.frame.as_str()
            };
            let mut e = fx::SceneEntity {
                frame_id: frame.to_string(),
                id: if g.name.is_empty() {
                    format!("env/{i}")
                } else {
                    format!("env/{}", g.name)
                },
                frame_locked: frame != "world",
                ..Default::default()
            };
            add_geometry(&mut e, g, meshes);
            e
        })
        .collect();
    fx::SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotate_x(q: [f64; 4]) -> [f64; 3] {
        Pose::new([0.0; 3], q).rotate([1.0, 0.0, 0.0])
    }

    #[test]
    fn x_to_points_x_along_d() {
        for d in [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 0.0, 10.0],
            [0.0, -3.0, 0.0],
            [1.0, 2.0, -3.0],
            [-1.0, 1e-12, 0.0],
        ] {
            let (q, n) = x_to(d).unwrap();
            let r = rotate_x(q);
            for k in 0..3 {
                assert!((r[k] - d[k] / n).abs() < 1e-9, "{d:?} -> {r:?}");
            }
        }
        assert!(x_to([0.0; 3]).is_none());
        assert!(x_to([f64::NAN, 0.0, 1.0]).is_none());
    }

    #[test]
    fn mesh_urls() {
        assert_eq!(mesh_url("/a/b.stl"), "file:///a/b.stl");
        assert_eq!(mesh_url("package://r/b.stl"), "package://r/b.stl");
        assert_eq!(mesh_url("file:///x.dae"), "file:///x.dae");
    }

    #[test]
    fn unembedded_meshes_name_their_package_uri_when_they_have_one() {
        let mut meshes = MeshFiles::new(std::iter::empty(), 0);
        assert_eq!(
            meshes.source("/a/b.stl", Some("package://r/b.stl")).0,
            "package://r/b.stl"
        );
        assert_eq!(meshes.source("/a/b.stl", None).0, "file:///a/b.stl");
    }
}
