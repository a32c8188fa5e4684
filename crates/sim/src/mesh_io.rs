//! Mesh files for collision geometry, read by the `mesh-loader` crate: STL (ASCII and binary),
//! Wavefront OBJ and COLLADA (`.dae`, with its node transforms and `<unit>` applied). Only
//! positions and triangles are kept; the meshes of a file are merged into one triangle soup.
use crate::error::{Result, SimError};
use nalgebra::Vector3;
use std::path::Path;

/// A triangle soup.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<Vector3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Appends a mesh of the file, its triangle indices shifted past the vertices already held.
    fn append(&mut self, part: &mesh_loader::Mesh) -> std::result::Result<(), String> {
        let base = self.vertices.len();
        let n = part.vertices.len();
        if let Some(f) = part.faces.iter().find(|f| f.iter().any(|&i| i as usize >= n)) {
            return Err(format!("face {f:?} indexes past the {n} vertices of mesh '{}'", part.name));
        }
        let shift = u32::try_from(base + n).map(|_| base as u32).map_err(|_| "more than 2^32 vertices".to_string())?;
        self.vertices.extend(part.vertices.iter().map(|v| Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64)));
        self.triangles.extend(part.faces.iter().map(|f| [f[0] + shift, f[1] + shift, f[2] + shift]));
        Ok(())
    }

    /// The axis-aligned bounding box (min, max) of the vertices; `None` when there are none.
    pub fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let first = *self.vertices.first()?;
        Some(self.vertices.iter().fold((first, first), |(lo, hi), v| (lo.inf(v), hi.sup(v))))
    }
}

/// Loads an `.stl`, `.obj` or `.dae` file (by extension, case-insensitive; else by content).
pub fn load_mesh(path: &Path) -> Result<Mesh> {
    let bad = |reason: String| SimError::BadMesh { path: path.display().to_string(), reason };
    let bytes = std::fs::read(path).map_err(|e| SimError::MissingMesh { what: "mesh".into(), path: format!("{} ({e})", path.display()) })?;
    // The reader is not documented as panic-free on arbitrary bytes: a panic is a bad mesh.
    let scene = std::panic::catch_unwind(|| mesh_loader::Loader::default().load_from_slice(&bytes, path))
        .map_err(|_| bad("the mesh reader failed on this file".into()))?
        .map_err(|e| bad(e.to_string()))?;
    let mut mesh = Mesh::default();
    for part in &scene.meshes {
        mesh.append(part).map_err(bad)?;
    }
    if mesh.vertices.is_empty() {
        return Err(bad("no vertices".into()));
    }
    if mesh.vertices.iter().any(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(bad("non-finite vertex".into()));
    }
    Ok(mesh)
}
