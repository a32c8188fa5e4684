//! The reconstructed surface for the MCAP log (§4.4.3): the known samples of a corridor
//! [`HeightMap`] as a Foxglove `PointCloud` in the world frame, three little-endian `f32`
//! fields `x, y, z` per point (stride 12 bytes), which Foxglove's 3D panel shows (colour by `z`).
use crate::surface::HeightMap;
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{PackedElementField, PointCloud, Timestamp};

/// Bytes per point: `x, y, z` as `f32`.
pub const POINT_STRIDE: u32 = 12;

impl HeightMap {
    /// The known samples `(x, y, z(x, y))`, x fastest.
    pub fn points(&self) -> Vec<[f64; 3]> {
        let mut out = Vec::with_capacity(self.heights.len());
        for j in 0..self.ny {
            for i in 0..self.nx {
                if let Some(z) = self.heights[j * self.nx + i] {
                    let (x, y) = self.point(i, j);
                    out.push([x, y, z]);
                }
            }
        }
        out
    }

    /// The known samples as a `PointCloud` in frame `frame_id` (e.g. `"world"`) at time `t` (s).
    pub fn point_cloud(&self, frame_id: &str, t: f64) -> PointCloud {
        let points = self.points();
        let mut data = Vec::with_capacity(points.len() * POINT_STRIDE as usize);
        for p in &points {
            for c in p {
                data.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        let field = |name: &str, offset: u32| PackedElementField { name: name.into(), offset, r#type: NumericType::Float32 as i32 };
        let t = if t.is_finite() { t.max(0.0) } else { 0.0 };
        PointCloud {
            timestamp: Some(Timestamp::new(t.trunc() as u32, (t.fract() * 1e9) as u32)),
            frame_id: frame_id.into(),
            pose: None,
            point_stride: POINT_STRIDE,
            fields: vec![field("x", 0), field("y", 4), field("z", 8)],
            data: data.into(),
        }
    }
}
