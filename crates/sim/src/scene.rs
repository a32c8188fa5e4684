//! Scene description: the static environment (ground plane, boxes, spheres, heightfields,
//! triangle meshes, convex meshes), read from a TOML file.
//!
//! ```toml
//! name = "flat"
//! friction = 0.8                 # default Coulomb coefficient of every object
//!
//! [[object]]
//! name = "ground"
//! type = "plane"                 # plane: { n · x = offset }, solid below
//! normal = [0.0, 0.0, 1.0]
//! offset = 0.0
//!
//! [[object]]
//! name = "seat"
//! type = "box"                   # box: full sizes; pose = position + rpy (rad), or pitch_deg etc.
//! size = [0.45, 0.45, 0.42]
//! position = [0.3, 0.0, 0.21]
//! rpy = [0.0, 0.0, 0.0]
//! friction = 1.0
//!
//! [[object]]
//! type = "heightfield"           # heights[iy][ix] (rows along +y), or random = { seed, amplitude }
//! size = [4.0, 4.0]              # extent in x and y, centred on `position`
//! heights = [[0.0, 0.01], [0.02, 0.0]]
//!
//! [[object]]
//! type = "trimesh"               # file = "x.obj" | "x.stl" (relative to the scene file) or
//! vertices = [[0,0,0],[1,0,0],[0,1,0]]    # inline vertices + triangles
//! triangles = [[0, 1, 2]]
//!
//! [[random_boxes]]               # generator: `count` boxes, uniform in the given ranges, from `seed`
//! seed = 7
//! count = 20
//! x = [-1.0, 1.0]
//! y = [-1.0, 1.0]
//! size_min = [0.02, 0.02, 0.005]
//! size_max = [0.10, 0.10, 0.03]
//! max_yaw = 3.14
//! max_tilt = 0.1                # optional roll and pitch (rad); the top stays at the sampled height
//! ```
//!
//! Unknown shape types, missing fields and missing mesh files are typed [`SimError`]s.
use crate::error::{Result, SimError};
use crate::mesh_io;
use nalgebra::{Rotation3, Vector3};
use osid_rbd::SE3;
use rand::{Rng, SeedableRng};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The geometry of one environment object, in its local frame.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvShape {
    /// Half-space `{x : n · x ≤ offset}` in world coordinates (its pose is the identity).
    Plane { normal: Vector3<f64>, offset: f64 },
    /// Box of full sizes `size`, centred on its pose.
    Box { size: Vector3<f64> },
    Sphere { radius: f64 },
    /// Heights `heights[iy][ix]` over a grid of `size.0 × size.1` centred on the pose, z up.
    Heightfield { heights: Vec<Vec<f64>>, size: (f64, f64) },
    /// A triangle mesh (not necessarily closed; contacts are with its surface).
    TriMesh { vertices: Vec<Vector3<f64>>, triangles: Vec<[u32; 3]> },
    /// The convex hull of these points.
    Convex { points: Vec<Vector3<f64>> },
}

/// One environment object.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvObject {
    pub name: String,
    pub shape: EnvShape,
    /// World placement of the object's local frame.
    pub pose: SE3,
    /// Coulomb friction coefficient.
    pub friction: f64,
}

/// The static environment.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    pub name: String,
    pub objects: Vec<EnvObject>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    name: Option<String>,
    friction: Option<f64>,
    #[serde(default)]
    object: Vec<RawObject>,
    #[serde(default)]
    random_boxes: Vec<RawRandomBoxes>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    name: Option<String>,
    #[serde(rename = "type")]
    kind: Option<String>,
    normal: Option<[f64; 3]>,
    offset: Option<f64>,
    size: Option<Vec<f64>>,
    radius: Option<f64>,
    position: Option<[f64; 3]>,
    rpy: Option<[f64; 3]>,
    rpy_deg: Option<[f64; 3]>,
    friction: Option<f64>,
    heights: Option<Vec<Vec<f64>>>,
    random: Option<RawRandomHeights>,
    file: Option<String>,
    scale: Option<[f64; 3]>,
    vertices: Option<Vec<[f64; 3]>>,
    triangles: Option<Vec<[u32; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRandomHeights {
    seed: u64,
    amplitude: f64,
    nx: usize,
    ny: usize,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRandomBoxes {
    name: Option<String>,
    seed: u64,
    count: usize,
    x: [f64; 2],
    y: [f64; 2],
    size_min: [f64; 3],
    size_max: [f64; 3],
    #[serde(default)]
    max_yaw: f64,
    /// Largest roll and pitch (rad): a tilted box is sunk into the ground so that its highest
    /// point stays at its sampled height.
    #[serde(default)]
    max_tilt: f64,
    friction: Option<f64>,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

impl Scene {
    /// An empty scene (no environment: free flight).
    pub fn empty() -> Scene {
        Scene { name: "empty".into(), objects: vec![] }
    }

    /// A horizontal ground plane `z = 0` with friction `mu`.
    pub fn flat(mu: f64) -> Scene {
        Scene {
            name: "flat".into(),
            objects: vec![EnvObject {
                name: "ground".into(),
                shape: EnvShape::Plane { normal: Vector3::z(), offset: 0.0 },
                pose: SE3::identity(),
                friction: mu,
            }],
        }
    }

    /// Adds an object (builder style).
    pub fn with(mut self, obj: EnvObject) -> Scene {
        self.objects.push(obj);
        self
    }

    /// Reads a TOML scene file (mesh paths relative to its directory).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene> {
        Scene::from_file_seeded(path, None)
    }

    /// Parses a TOML scene; relative mesh paths resolve against `base_dir` (or the current dir).
    pub fn from_toml_str(text: &str, base_dir: Option<&Path>) -> Result<Scene> {
        Scene::from_toml_str_seeded(text, base_dir, None)
    }

    /// [`Scene::from_file`] with every random generator reseeded: generator `k` (random boxes,
    /// then random heightfields, in file order) draws from `seed + k` instead of its own seed.
    pub fn from_file_seeded(path: impl AsRef<Path>, seed: Option<u64>) -> Result<Scene> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SimError::Io { path: path.display().to_string(), reason: e.to_string() })?;
        Scene::from_toml_str_seeded(&text, path.parent(), seed)
    }

    /// [`Scene::from_toml_str`] with the generators reseeded as in [`Scene::from_file_seeded`].
    pub fn from_toml_str_seeded(text: &str, base_dir: Option<&Path>, seed: Option<u64>) -> Result<Scene> {
        let mut raw: RawScene = toml::from_str(text).map_err(|e| SimError::SceneSyntax(e.to_string()))?;
        if let Some(s) = seed {
            let boxes = raw.random_boxes.iter_mut().map(|g| &mut g.seed);
            let fields = raw.object.iter_mut().filter_map(|o| o.random.as_mut().map(|r| &mut r.seed));
            for (k, dst) in boxes.chain(fields).enumerate() {
                *dst = s.wrapping_add(k as u64);
            }
        }
        let default_mu = raw.friction.unwrap_or(0.8);
        check_mu("scene", default_mu)?;
        let mut objects = Vec::new();
        for (k, o) in raw.object.into_iter().enumerate() {
            objects.push(convert(o, k, default_mu, base_dir)?);
        }
        for (k, g) in raw.random_boxes.into_iter().enumerate() {
            let base = g.name.clone().unwrap_or_else(|| format!("random_boxes{k}"));
            let mu = g.friction.unwrap_or(default_mu);
            check_mu(&base, mu)?;
            for i in 0..3 {
                if !(g.size_min[i] > 0.0 && g.size_max[i] >= g.size_min[i]) {
                    return Err(SimError::InvalidObject { object: base, reason: "need 0 < size_min <= size_max".into() });
                }
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(g.seed);
            for i in 0..g.count {
                let mut s = [0.0; 3];
                for d in 0..3 {
                    s[d] = g.size_min[d] + (g.size_max[d] - g.size_min[d]) * rng.random::<f64>();
                }
                let x = g.x[0] + (g.x[1] - g.x[0]) * rng.random::<f64>();
                let y = g.y[0] + (g.y[1] - g.y[0]) * rng.random::<f64>();
                let yaw = g.max_yaw * (2.0 * rng.random::<f64>() - 1.0);
                let (roll, pitch) = if g.max_tilt > 0.0 {
                    (g.max_tilt * (2.0 * rng.random::<f64>() - 1.0), g.max_tilt * (2.0 * rng.random::<f64>() - 1.0))
                } else {
                    (0.0, 0.0)
                };
                let rotation = *Rotation3::from_euler_angles(roll, pitch, yaw).matrix();
                // The centre's height that puts the highest corner at the sampled height.
                let reach: f64 = (0..3).map(|i| rotation[(2, i)].abs() * 0.5 * s[i]).sum();
                objects.push(EnvObject {
                    name: format!("{base}_{i}"),
                    shape: EnvShape::Box { size: v3(s) },
                    pose: SE3 { rotation, translation: Vector3::new(x, y, s[2] - reach) },
                    friction: mu,
                });
            }
        }
        Ok(Scene { name: raw.name.unwrap_or_else(|| "scene".into()), objects })
    }
}

fn check_mu(obj: &str, mu: f64) -> Result<()> {
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(SimError::InvalidObject { object: obj.into(), reason: format!("friction {mu} must be finite and >= 0") });
    }
    Ok(())
}

fn convert(o: RawObject, k: usize, default_mu: f64, base_dir: Option<&Path>) -> Result<EnvObject> {
    let name = o.name.clone().unwrap_or_else(|| format!("object{k}"));
    let kind = o.kind.clone().ok_or(SimError::MissingField { object: name.clone(), field: "type" })?;
    let friction = o.friction.unwrap_or(default_mu);
    check_mu(&name, friction)?;
    let rpy = match (o.rpy, o.rpy_deg) {
        (Some(r), _) => r,
        (None, Some(d)) => [d[0].to_radians(), d[1].to_radians(), d[2].to_radians()],
        _ => [0.0; 3],
    };
    let pos = o.position.unwrap_or([0.0; 3]);
    let pose = SE3 { rotation: osid_rbd::spatial::rpy_to_matrix(rpy[0], rpy[1], rpy[2]), translation: v3(pos) };
    if !pose.is_finite() {
        return Err(SimError::InvalidObject { object: name, reason: "non-finite pose".into() });
    }
    let bad = |reason: String| SimError::InvalidObject { object: name.clone(), reason };
    let missing = |field: &'static str| SimError::MissingField { object: name.clone(), field };
    let shape = match kind.as_str() {
        "plane" => {
            let n = v3(o.normal.unwrap_or([0.0, 0.0, 1.0]));
            let nn = n.norm();
            if !(nn > 1e-12) || !nn.is_finite() {
                return Err(bad("plane normal must be non-zero".into()));
            }
            // The plane is given in world coordinates; a position moves it along its normal.
            let n = n / nn;
            let offset = o.offset.unwrap_or(0.0) + n.dot(&v3(pos));
            return Ok(EnvObject { name, shape: EnvShape::Plane { normal: n, offset }, pose: SE3::identity(), friction });
        }
        "box" => {
            let s = o.size.ok_or_else(|| missing("size"))?;
            if s.len() != 3 || s.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(bad("box size must be 3 positive numbers".into()));
            }
            EnvShape::Box { size: Vector3::new(s[0], s[1], s[2]) }
        }
        "sphere" => {
            let r = o.radius.ok_or_else(|| missing("radius"))?;
            if !(r.is_finite() && r > 0.0) {
                return Err(bad("radius must be > 0".into()));
            }
            EnvShape::Sphere { radius: r }
        }
        "heightfield" => {
            let s = o.size.ok_or_else(|| missing("size"))?;
            if s.len() != 2 || s.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(bad("heightfield size must be [size_x, size_y] > 0".into()));
            }
            let heights = match (o.heights, o.random) {
                (Some(h), _) => h,
                (None, Some(r)) => {
                    if r.nx < 2 || r.ny < 2 {
                        return Err(bad("random heightfield needs nx, ny >= 2".into()));
                    }
                    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(r.seed);
                    (0..r.ny).map(|_| (0..r.nx).map(|_| r.amplitude * rng.random::<f64>()).collect()).collect()
                }
                _ => return Err(missing("heights")),
            };
            let ny = heights.len();
            let nx = heights.first().map(|r| r.len()).unwrap_or(0);
            if ny < 2 || nx < 2 || heights.iter().any(|r| r.len() != nx) || heights.iter().flatten().any(|h| !h.is_finite()) {
                return Err(bad("heights must be a rectangular grid of at least 2 x 2 finite numbers".into()));
            }
            EnvShape::Heightfield { heights, size: (s[0], s[1]) }
        }
        "trimesh" | "convex" => {
            let (vertices, triangles) = match (o.file, o.vertices) {
                (Some(f), _) => {
                    let p = resolve(&f, base_dir);
                    if !p.is_file() {
                        return Err(SimError::MissingMesh { what: name.clone(), path: p.display().to_string() });
                    }
                    let m = mesh_io::load_mesh(&p)?;
                    let sc = v3(o.scale.unwrap_or([1.0; 3]));
                    (m.vertices.iter().map(|v| v.component_mul(&sc)).collect(), m.triangles)
                }
                (None, Some(v)) => (v.into_iter().map(v3).collect::<Vec<_>>(), o.triangles.unwrap_or_default()),
                _ => return Err(missing("file")),
            };
            if vertices.iter().any(|v| !v.iter().all(|x| x.is_finite())) {
                return Err(bad("non-finite vertex".into()));
            }
            if kind == "convex" {
                if vertices.len() < 4 {
                    return Err(bad("a convex mesh needs at least 4 points".into()));
                }
                EnvShape::Convex { points: vertices }
            } else {
                if triangles.is_empty() {
                    return Err(missing("triangles"));
                }
                if triangles.iter().flatten().any(|&i| i as usize >= vertices.len()) {
                    return Err(bad("triangle index out of range".into()));
                }
                EnvShape::TriMesh { vertices, triangles }
            }
        }
        other => return Err(SimError::UnknownShape { object: name, shape: other.to_string() }),
    };
    Ok(EnvObject { name, shape, pose, friction })
}

fn resolve(f: &str, base: Option<&Path>) -> PathBuf {
    let p = PathBuf::from(f);
    if p.is_absolute() {
        p
    } else {
        base.map(|b| b.join(&p)).unwrap_or(p)
    }
}
