//! Foothold selection on a map of the ground's height — a policy of this stack, not of the
//! thesis (§4.4.1 lands wherever the foot touches): a sole across a stone's edge either tilts
//! 15–35° onto it (beyond hrp2c's ankle range for a 4 cm stone) or stands on a sliver of
//! the stone, so the stack moves each footstep the pattern generator plans, by at most a few
//! centimetres, to where the sole is mostly on one level (all on the ground, or mostly on one
//! stone's top). The landing stays compliant: the swing descends and stops where the plant
//! senses the touch; the contact is the sensed loaded points.
//!
//! The map is a [`Heights`]: the scene's own stones ([`Terrain`], an oracle), or the ground the
//! head camera reconstructed (`walk::vision`, §4.4.3).
use osid_sim::{EnvShape, Scene};

/// One stone: centre, yaw (cosine, sine), half sizes, top height.
#[derive(Clone, Copy, Debug)]
struct Stone {
    c: [f64; 2],
    cs: [f64; 2],
    half: [f64; 2],
    top: f64,
}

/// The stones of a scene, horizontal boxes (others are ignored).
#[derive(Clone, Debug, Default)]
pub struct Terrain {
    stones: Vec<Stone>,
}

/// Samples per sole side (length × width).
const SAMPLES: [usize; 2] = [9, 5];
/// A sample within this of the sole's highest level supports it (m).
const LEVEL_TOL: f64 = 0.004;
/// The fraction of the sole's samples on its highest level that makes a foothold good.
pub const GOOD: f64 = 0.75;
/// Offsets tried along the step (m) and outward (m), nearest first.
const DX: [f64; 9] = [0.0, -0.02, 0.02, -0.04, 0.04, -0.06, 0.06, -0.08, 0.08];
const DY: [f64; 3] = [0.0, 0.02, 0.04];

impl Terrain {
    /// The horizontal boxes of `scene` above the ground height `ground`.
    pub fn from_scene(scene: &Scene, ground: f64) -> Terrain {
        let stones = scene.objects.iter().filter_map(|o| {
            let EnvShape::Box { size } = &o.shape else { return None };
            let r = &o.pose.rotation;
            (r[(2, 2)] > 0.9999).then(|| Stone {
                c: [o.pose.translation.x, o.pose.translation.y],
                cs: [r[(0, 0)], r[(1, 0)]],
                half: [0.5 * size.x, 0.5 * size.y],
                top: o.pose.translation.z + 0.5 * size.z,
            })
        });
        Terrain { stones: stones.filter(|s| s.top > ground + 1e-3).collect() }
    }

    pub fn is_empty(&self) -> bool {
        self.stones.is_empty()
    }
}

impl Heights for Terrain {
    /// The height of the highest stone over `p`, `ground` where there is none.
    fn height(&self, p: [f64; 2], ground: f64) -> f64 {
        self.stones.iter().filter(|s| s.contains(p)).map(|s| s.top).fold(ground, f64::max)
    }
}

/// A map of the ground's height, and the foothold selection on it.
pub trait Heights {
    /// The ground's height at `p`: `ground` (the flat ground's) where the map has nothing above it.
    fn height(&self, p: [f64; 2], ground: f64) -> f64;

    /// Samples within this of the sole's highest level are on it (m): the map's noise.
    fn level_tol(&self) -> f64 {
        LEVEL_TOL
    }

    /// The fraction of a `length × width` sole at `(x, y, yaw)` on its highest level.
    fn level_fraction(&self, at: [f64; 3], size: [f64; 2], ground: f64) -> f64 {
        self.levels(at, size, ground).1
    }

    /// The highest level under the sole and the fraction of its samples on it.
    fn levels(&self, at: [f64; 3], size: [f64; 2], ground: f64) -> (f64, f64) {
        let (c, s) = (at[2].cos(), at[2].sin());
        let point = |i: usize, j: usize| {
            let u = size[0] * (i as f64 / (SAMPLES[0] - 1) as f64 - 0.5);
            let v = size[1] * (j as f64 / (SAMPLES[1] - 1) as f64 - 0.5);
            [at[0] + c * u - s * v, at[1] + s * u + c * v]
        };
        let samples = || (0..SAMPLES[0]).flat_map(move |i| (0..SAMPLES[1]).map(move |j| (i, j)));
        let top = samples().map(|(i, j)| self.height(point(i, j), ground)).fold(ground, f64::max);
        let on = samples().filter(|&(i, j)| self.height(point(i, j), ground) > top - self.level_tol()).count();
        (top, on as f64 / (SAMPLES[0] * SAMPLES[1]) as f64)
    }

    /// The foothold nearest `at` (a footstep `(x, y, yaw)`) whose level fraction is at least
    /// [`GOOD`], moved along the heading by at most 8 cm and outward (away from the other foot,
    /// `outward` its unit direction's sign in the footstep's frame) by at most 4 cm; the best
    /// fraction when none is good.
    fn foothold(&self, at: [f64; 3], size: [f64; 2], outward: f64, ground: f64) -> [f64; 2] {
        let (c, s) = (at[2].cos(), at[2].sin());
        let mut best = ([at[0], at[1]], -1.0, f64::INFINITY);
        for dy in DY {
            for dx in DX {
                let (u, v) = (dx, outward * dy);
                let p = [at[0] + c * u - s * v, at[1] + s * u + c * v];
                let f = self.level_fraction([p[0], p[1], at[2]], size, ground);
                let cost = dx * dx + dy * dy;
                let good = f >= GOOD;
                let better = if good { best.1 < GOOD || cost < best.2 } else { best.1 < GOOD && f > best.1 };
                if better {
                    best = (p, f, cost);
                }
            }
        }
        best.0
    }
}

impl Stone {
    fn contains(&self, p: [f64; 2]) -> bool {
        let (dx, dy) = (p[0] - self.c[0], p[1] - self.c[1]);
        let u = self.cs[0] * dx + self.cs[1] * dy;
        let v = -self.cs[1] * dx + self.cs[0] * dy;
        u.abs() <= self.half[0] && v.abs() <= self.half[1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_stone() -> Terrain {
        Terrain { stones: vec![Stone { c: [0.3, 0.0], cs: [1.0, 0.0], half: [0.1, 0.1], top: 0.04 }] }
    }

    #[test]
    fn level_fraction_counts_the_highest_level() {
        let t = one_stone();
        let sole = [0.24, 0.136];
        assert_eq!(t.level_fraction([-0.5, 0.0, 0.0], sole, 0.0), 1.0);
        // across the stone's near edge, the sole's front third on it
        let f = t.level_fraction([0.16, 0.0, 0.0], sole, 0.0);
        assert!(f > 0.0 && f < 0.5, "{f}");
    }

    #[test]
    fn foothold_moves_off_an_edge() {
        let t = one_stone();
        let sole = [0.24, 0.136];
        // the toe 4 cm on the stone: back off it
        let p = t.foothold([0.12, 0.0, 0.0], sole, 1.0, 0.0);
        assert!(t.level_fraction([p[0], p[1], 0.0], sole, 0.0) >= GOOD, "{p:?}");
        assert!(p[0] < 0.12 && p[0] >= 0.04 - 1e-12, "{p:?}");
        // a good footprint stays
        assert_eq!(t.foothold([-0.5, 0.0, 0.0], sole, 1.0, 0.0), [-0.5, 0.0]);
    }
}
