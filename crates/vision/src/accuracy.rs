//! Reconstruction error against the true scene (§4.4.3): over the sample points of a corridor,
//! `e = z_estimate(x, y) − z_true(x, y)`, with `z_true` from exact ray casts into the scene's
//! shapes. Points the estimate does not know are counted apart (coverage), not as errors.
//!
//! Off-edge statistics leave out the points within `edge_margin` of a step in the true surface
//! (a point whose four neighbours at `± edge_margin` in x and y have a different true height):
//! there a vertical ray through a voxel grid cannot resolve the step, whatever the fusion does.
use crate::surface::{Rect, SurfaceMap};

/// RMS and max of `|e|`, over all points and over the points away from edges.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    /// Sample points with a true height.
    pub samples: usize,
    /// Of those, the points the estimate has a height for.
    pub observed: usize,
    pub rms: f64,
    pub max: f64,
    /// Observed points away from edges.
    pub observed_off_edge: usize,
    pub rms_off_edge: f64,
    pub max_off_edge: f64,
}

impl ErrorStats {
    /// Fraction of the sample points the estimate knows.
    pub fn coverage(&self) -> f64 {
        if self.samples == 0 { 0.0 } else { self.observed as f64 / self.samples as f64 }
    }

    /// Compares `estimate` with `truth` every `step` over `rect`.
    pub fn measure(estimate: &dyn SurfaceMap, truth: &dyn SurfaceMap, rect: &Rect, step: f64, edge_margin: f64) -> ErrorStats {
        let (nx, ny) = rect.grid(step);
        let mut all = Accumulator::default();
        let mut off_edge = Accumulator::default();
        let mut samples = 0;
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (rect.x[0] + i as f64 * step, rect.y[0] + j as f64 * step);
                let Some(z) = truth.height(x, y) else { continue };
                samples += 1;
                let Some(e) = estimate.height(x, y).map(|h| h - z) else { continue };
                all.add(e);
                if !near_edge(truth, x, y, z, edge_margin) {
                    off_edge.add(e);
                }
            }
        }
        ErrorStats {
            samples,
            observed: all.n,
            rms: all.rms(),
            max: all.max,
            observed_off_edge: off_edge.n,
            rms_off_edge: off_edge.rms(),
            max_off_edge: off_edge.max,
        }
    }
}

fn near_edge(truth: &dyn SurfaceMap, x: f64, y: f64, z: f64, m: f64) -> bool {
    [(m, 0.0), (-m, 0.0), (0.0, m), (0.0, -m)]
        .iter()
        .any(|(dx, dy)| truth.height(x + dx, y + dy).is_none_or(|h| (h - z).abs() > 1e-6))
}

#[derive(Default)]
struct Accumulator {
    n: usize,
    sum_sq: f64,
    max: f64,
}

impl Accumulator {
    fn add(&mut self, e: f64) {
        self.n += 1;
        self.sum_sq += e * e;
        self.max = self.max.max(e.abs());
    }

    fn rms(&self) -> f64 {
        if self.n == 0 { 0.0 } else { (self.sum_sq / self.n as f64).sqrt() }
    }
}
