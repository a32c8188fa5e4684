//! The most stable CoM point (4.23) on 20 random convex support polygons: the exact Chebyshev
//! centre (a three-level hierarchy on osid-hqp) beside the thesis's gradient method (4.24):
//! margin, distance between the two points, iterations and time of each.
//!
//!   cargo run --release -p osid-stability --example balance_points
#[path = "../tests/common/random_polygon.rs"]
mod random_polygon;
use osid_stability::{GradientOptions, chebyshev_centre, gradient_balance_point};
use random_polygon::RandomPolygons;
use std::time::Instant;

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
    println!("| polygon | vertices | LP margin (mm) | gradient margin (mm) | distance (mm) | LP iterations | gradient iterations | LP (µs) | gradient (µs) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (k, poly) in RandomPolygons::new(22).take(20).enumerate() {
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
