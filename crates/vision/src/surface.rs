//! Surface queries on the fused volume (§4.4.3–4.4.4): the height `z(x, y)` where a vertical ray
//! crosses the zero level set, the normal `∇F / |∇F|`, and a corridor height map that the
//! landing (§4.4.4) reads without touching the volume.
//!
//! `F` between voxel centres is trilinear; it is defined only where all eight surrounding voxels
//! have been observed (`W > 0`). Down a vertical ray the samples `F(z_k)` at the voxel-centre
//! heights are searched from the top for the first sign change `F(z_{k+1}) > 0 ≥ F(z_k)`, and
//! the crossing is interpolated linearly, `z = z_{k+1} + (z_k − z_{k+1}) F_{k+1} / (F_{k+1} − F_k)`.
use crate::raycast::{SceneRays, Vec3};
use crate::tsdf::Tsdf;

/// Anything that answers "how high is the ground at `(x, y)`?": the fused volume, a sampled
/// [`HeightMap`], or the scene itself (the ground truth).
pub trait SurfaceMap {
    /// The surface height at `(x, y)` (m), None where unknown.
    fn height(&self, x: f64, y: f64) -> Option<f64>;
}

impl SurfaceMap for SceneRays {
    fn height(&self, x: f64, y: f64) -> Option<f64> {
        self.height_at(x, y)
    }
}

impl Tsdf {
    /// Trilinear `F` at world point `p` (None outside the grid or next to an unobserved voxel).
    pub fn sample(&self, p: &Vec3) -> Option<f64> {
        let s = &self.spec;
        // Continuous voxel-centre coordinates.
        let g = (p - s.origin) / s.voxel - Vec3::repeat(0.5);
        let mut cell = [0usize; 3];
        let mut frac = [0.0; 3];
        for a in 0..3 {
            if !(g[a] >= 0.0 && g[a] <= (s.dims[a] - 1) as f64) {
                return None;
            }
            cell[a] = (g[a].floor() as usize).min(s.dims[a] - 2);
            frac[a] = g[a] - cell[a] as f64;
        }
        let mut f = 0.0;
        for corner in 0..8 {
            let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let n = s.index(cell[0] + o[0], cell[1] + o[1], cell[2] + o[2]);
            if !(self.weight[n] > 0.0) {
                return None;
            }
            let w: f64 = (0..3).map(|a| if o[a] == 1 { frac[a] } else { 1.0 - frac[a] }).product();
            f += w * self.distance[n] as f64;
        }
        Some(f)
    }

    /// The surface normal `∇F / |∇F|` at `p` (central differences over one voxel).
    pub fn normal(&self, p: &Vec3) -> Option<Vec3> {
        let h = 0.5 * self.spec.voxel;
        let mut g = Vec3::zeros();
        for a in 0..3 {
            let e = Vec3::ith(a, h);
            g[a] = self.sample(&(p + e))? - self.sample(&(p - e))?;
        }
        let n = g.norm();
        (n > 0.0).then(|| g / n)
    }

    /// The first zero crossing of `F` down the vertical line through `(x, y)`.
    pub fn surface_height(&self, x: f64, y: f64) -> Option<f64> {
        let s = &self.spec;
        let z = |k: usize| s.origin.z + (k as f64 + 0.5) * s.voxel;
        let mut above: Option<f64> = None;
        for k in (0..s.dims[2]).rev() {
            let f = self.sample(&Vec3::new(x, y, z(k)));
            if let (Some(fa), Some(fb)) = (above, f)
                && fa > 0.0
                && fb <= 0.0
            {
                return Some(z(k + 1) + (z(k) - z(k + 1)) * fa / (fa - fb));
            }
            above = f;
        }
        None
    }
}

impl SurfaceMap for Tsdf {
    fn height(&self, x: f64, y: f64) -> Option<f64> {
        self.surface_height(x, y)
    }
}

/// An axis-aligned rectangle of the ground, `x ∈ [x0, x1]`, `y ∈ [y0, y1]` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x: [f64; 2],
    pub y: [f64; 2],
}

impl Rect {
    /// The sample points `(x0 + i h, y0 + j h)` inside the rectangle, x fastest, and their counts.
    pub fn grid(&self, step: f64) -> (usize, usize) {
        let n = |a: [f64; 2]| if step > 0.0 && a[1] >= a[0] { ((a[1] - a[0]) / step + 1e-9).floor() as usize + 1 } else { 0 };
        (n(self.x), n(self.y))
    }
}

/// Heights sampled over a corridor: `heights[j · nx + i]` at `(x0 + i h, y0 + j h)`.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightMap {
    pub x0: f64,
    pub y0: f64,
    pub step: f64,
    pub nx: usize,
    pub ny: usize,
    pub heights: Vec<Option<f64>>,
}

impl HeightMap {
    /// Samples `map` over `rect` every `step` metres (the corridor helper).
    pub fn sample(map: &dyn SurfaceMap, rect: &Rect, step: f64) -> HeightMap {
        let (nx, ny) = rect.grid(step);
        let mut heights = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                heights.push(map.height(rect.x[0] + i as f64 * step, rect.y[0] + j as f64 * step));
            }
        }
        HeightMap { x0: rect.x[0], y0: rect.y[0], step, nx, ny, heights }
    }

    /// Samples `map` again at this map's points, in place (no allocation).
    pub fn resample(&mut self, map: &dyn SurfaceMap) {
        for j in 0..self.ny {
            for i in 0..self.nx {
                let (x, y) = self.point(i, j);
                self.heights[j * self.nx + i] = map.height(x, y);
            }
        }
    }

    /// The sample point of index `(i, j)`.
    pub fn point(&self, i: usize, j: usize) -> (f64, f64) {
        (self.x0 + i as f64 * self.step, self.y0 + j as f64 * self.step)
    }

    /// Fraction of the samples that have a height.
    pub fn coverage(&self) -> f64 {
        let known = self.heights.iter().filter(|h| h.is_some()).count();
        if self.heights.is_empty() { 0.0 } else { known as f64 / self.heights.len() as f64 }
    }
}

impl SurfaceMap for HeightMap {
    /// Bilinear between the four surrounding samples (None if one is unknown or outside).
    fn height(&self, x: f64, y: f64) -> Option<f64> {
        let gx = (x - self.x0) / self.step;
        let gy = (y - self.y0) / self.step;
        if !(gx >= 0.0 && gy >= 0.0 && gx <= (self.nx.max(1) - 1) as f64 && gy <= (self.ny.max(1) - 1) as f64) {
            return None;
        }
        let i = (gx.floor() as usize).min(self.nx.saturating_sub(2));
        let j = (gy.floor() as usize).min(self.ny.saturating_sub(2));
        let (fx, fy) = (gx - i as f64, gy - j as f64);
        let at = |a: usize, b: usize| self.heights.get((j + b) * self.nx + i + a).copied().flatten();
        let (i1, j1) = (usize::from(self.nx > 1), usize::from(self.ny > 1));
        let lo = at(0, 0)? * (1.0 - fx) + at(i1, 0)? * fx;
        let hi = at(0, j1)? * (1.0 - fx) + at(i1, j1)? * fx;
        Some(lo * (1.0 - fy) + hi * fy)
    }
}
