use osid_stability::SupportPolygon;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded stream of random convex support polygons: hulls of 3–11 points in 0.6 × 0.4 m, of
/// area at least 10 cm².
pub struct RandomPolygons(ChaCha8Rng);

impl RandomPolygons {
    pub fn new(seed: u64) -> Self {
        RandomPolygons(ChaCha8Rng::seed_from_u64(seed))
    }
}

impl Iterator for RandomPolygons {
    type Item = SupportPolygon;
    fn next(&mut self) -> Option<SupportPolygon> {
        loop {
            let n = self.0.random_range(3..12);
            let pts: Vec<[f64; 2]> = (0..n).map(|_| [self.0.random_range(-0.3..0.3), self.0.random_range(-0.2..0.2)]).collect();
            match SupportPolygon::hull(&pts) {
                Ok(p) if p.area() > 1e-3 => return Some(p),
                _ => {}
            }
        }
    }
}
