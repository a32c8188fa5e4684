//! The most stable CoM point (4.23) on 20 random convex support polygons: the exact Chebyshev
//! centre (a three-level hierarchy on osid-hqp) beside the thesis's gradient method (4.24):
//! margin, distance between the two points, iterations and time of each.
//!
//!   cargo run --release -p osid-stability --example balance_points
use osid_stability::{GradientOptions, SupportPolygon, chebyshev_centre, gradient_balance_point};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn random_polygon(rng: &mut ChaCha8Rng) -> SupportPolygon {
    loop {
        let n = rng.random_range(3..12);
        let pts: Vec<[f64; 2]> = (0..n).map(|_| [rng.random_range(-0.3..0.3), rng.random_range(-0.2..0.2)]).collect();
        if let Ok(p) = SupportPolygon::hull(&pts) {
            if p.area() > 1e-3 {
                return p;
            }
        }
    }
}

/// Median time of `f` over `n` calls (µs).
fn time_us<T>(n: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            let s = Instant::now();
            std::hint::black_box(f());
            s.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[n / 2]
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    println!("| polygon | vertices | LP margin (mm) | gradient margin (mm) | distance (mm) | LP iterations | gradient iterations | LP (µs) | gradient (µs) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for k in 0..20 {
        let poly = random_polygon(&mut rng);
        let lp = chebyshev_centre(&poly).unwrap();
        let gm = gradient_balance_point(&poly, &GradientOptions::default()).unwrap();
        let t_lp = time_us(51, || chebyshev_centre(&poly).unwrap());
        let t_gm = time_us(51, || gradient_balance_point(&poly, &GradientOptions::default()).unwrap());
        println!(
            "| {k} | {} | {:.3} | {:.3} | {:.3} | {} | {} | {t_lp:.1} | {t_gm:.1} |",
            poly.vertices().len(),
            1e3 * lp.margin,
            1e3 * gm.margin,
            1e3 * (lp.point - gm.point).norm(),
            lp.iterations,
            gm.iterations
        );
    }
}
