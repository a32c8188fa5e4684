//! Minimal mesh readers for collision geometry: Wavefront OBJ (`v` and `f` records, polygons
//! fanned into triangles) and STL (ASCII and binary). Only positions are read.
use crate::error::{Result, SimError};
use nalgebra::Vector3;
use std::path::Path;

/// A triangle soup.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<Vector3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

/// Loads an `.obj` or `.stl` file (by extension, case-insensitive).
pub fn load_mesh(path: &Path) -> Result<Mesh> {
    let err = |reason: String| SimError::BadMesh { path: path.display().to_string(), reason };
    let bytes = std::fs::read(path).map_err(|e| SimError::MissingMesh { what: "mesh".into(), path: format!("{} ({e})", path.display()) })?;
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let mesh = match ext.as_str() {
        "obj" => parse_obj(&String::from_utf8_lossy(&bytes)).map_err(err)?,
        "stl" => parse_stl(&bytes).map_err(err)?,
        other => return Err(err(format!("unsupported mesh format '.{other}' (use .obj or .stl)"))),
    };
    if mesh.vertices.is_empty() {
        return Err(SimError::BadMesh { path: path.display().to_string(), reason: "no vertices".into() });
    }
    Ok(mesh)
}

fn parse_obj(text: &str) -> std::result::Result<Mesh, String> {
    let mut m = Mesh::default();
    for (ln, line) in text.lines().enumerate() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map(|s| s.parse::<f64>()).collect::<std::result::Result<_, _>>().map_err(|e| format!("line {}: {e}", ln + 1))?;
                if c.len() != 3 {
                    return Err(format!("line {}: vertex needs 3 coordinates", ln + 1));
                }
                m.vertices.push(Vector3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let mut idx = Vec::new();
                for tok in it {
                    let s = tok.split('/').next().unwrap_or("");
                    let i: i64 = s.parse().map_err(|e| format!("line {}: {e}", ln + 1))?;
                    let i = if i < 0 { m.vertices.len() as i64 + i } else { i - 1 };
                    if i < 0 || i as usize >= m.vertices.len() {
                        return Err(format!("line {}: face index out of range", ln + 1));
                    }
                    idx.push(i as u32);
                }
                for k in 1..idx.len().saturating_sub(1) {
                    m.triangles.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(m)
}

fn parse_stl(b: &[u8]) -> std::result::Result<Mesh, String> {
    let mut m = Mesh::default();
    let is_binary = b.len() >= 84 && {
        let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize;
        84 + 50 * n == b.len()
    };
    if is_binary {
        let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize;
        for t in 0..n {
            let base = 84 + 50 * t + 12;
            let mut tri = [0u32; 3];
            for (k, ti) in tri.iter_mut().enumerate() {
                let mut c = [0.0f64; 3];
                for (d, cd) in c.iter_mut().enumerate() {
                    let o = base + 12 * k + 4 * d;
                    *cd = f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as f64;
                }
                *ti = m.vertices.len() as u32;
                m.vertices.push(Vector3::new(c[0], c[1], c[2]));
            }
            m.triangles.push(tri);
        }
    } else {
        let text = String::from_utf8_lossy(b);
        let mut cur = Vec::new();
        for line in text.lines() {
            let mut it = line.split_whitespace();
            if it.next() == Some("vertex") {
                let c: Vec<f64> = it.take(3).map(|s| s.parse::<f64>()).collect::<std::result::Result<_, _>>().map_err(|e| e.to_string())?;
                if c.len() != 3 {
                    return Err("vertex needs 3 coordinates".into());
                }
                cur.push(m.vertices.len() as u32);
                m.vertices.push(Vector3::new(c[0], c[1], c[2]));
                if cur.len() == 3 {
                    m.triangles.push([cur[0], cur[1], cur[2]]);
                    cur.clear();
                }
            }
        }
    }
    Ok(m)
}
