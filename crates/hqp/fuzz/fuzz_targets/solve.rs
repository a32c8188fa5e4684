//! Feeds random small hierarchies (including NaN / ±inf / lo > hi / huge and tiny
//! values) to the active-set solver and the comparison function. Invariants: no panic,
//! termination (iteration cap), typed errors for bad input, finite x for valid input,
//! and the hard bounds are satisfied.
#![no_main]
use libfuzzer_sys::fuzz_target;
use osid_hqp::*;

struct Bytes<'a>(&'a [u8], usize);
impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        let v = self.0.get(self.1).copied().unwrap_or(0);
        self.1 += 1;
        v
    }
    fn f64(&mut self) -> f64 {
        let c = self.u8();
        match c {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 1e300,
            4 => -1e-300,
            5 => 0.0,
            6..=15 => ((c as f64) - 10.0) * 1e-8,
            _ => ((c as i32 - 128) as f64) / 16.0 * if self.u8() > 250 { 1e8 } else { 1.0 },
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data, 0);
    let n = (b.u8() % 7) as usize + 1;
    let p = (b.u8() % 5) as usize;
    let mut h = Hierarchy::new(n);
    let mut any_err = false;
    for k in 0..p {
        let m = (b.u8() % 6) as usize;
        let a: Vec<f64> = (0..m * n).map(|_| b.f64()).collect();
        let mut lo = Vec::new();
        let mut hi = Vec::new();
        for _ in 0..m {
            let kind = b.u8() % 5;
            let v = b.f64();
            let w = b.f64();
            match kind {
                0 => { lo.push(v); hi.push(v) }
                1 => { lo.push(v); hi.push(f64::INFINITY) }
                2 => { lo.push(f64::NEG_INFINITY); hi.push(v) }
                3 => { lo.push(v); hi.push(w) } // may be lo > hi
                _ => { lo.push(v.min(w)); hi.push(v.max(w)) }
            }
        }
        match h.push_level_row_major(m, &a, &lo, &hi, "f") {
            Ok(_) => {
                if b.u8() > 240 {
                    let _ = h.set_damping(k, b.f64().abs());
                }
            }
            Err(_) => any_err = true,
        }
    }
    if b.u8() > 128 {
        let lo: Vec<f64> = (0..n).map(|_| b.f64()).collect();
        let hi: Vec<f64> = (0..n).map(|_| b.f64()).collect();
        if h.set_bounds(&lo, &hi).is_err() {
            any_err = true;
        }
    }
    if b.u8() > 200 {
        let r: Vec<f64> = (0..n).map(|_| b.f64()).collect();
        let w: Vec<f64> = (0..n).map(|_| b.f64()).collect();
        let _ = h.set_regularization(Some(&r), Some(&w));
    }
    let _ = any_err;
    let mut s = ActiveSetSolver::new(&h, Options::default());
    for _ in 0..2 {
        match s.solve(&h) {
            Ok(sol) => {
                if sol.status == Status::Optimal {
                    assert!(sol.x.iter().all(|v| v.is_finite()), "non-finite x with Optimal status");
                    if let Some((lo, hi)) = h.bounds() {
                        for j in 0..n {
                            let t = 1e-6 * (1.0 + sol.x[j].abs());
                            assert!(sol.x[j] >= lo[j] - t && sol.x[j] <= hi[j] + t, "bound violated");
                        }
                    }
                }
                let x = sol.x.clone();
                let _ = lexicographic_compare(&h, &x, &x, 1e-9);
            }
            Err(_) => {}
        }
        // in-place edit with a bad value must give an error, not a panic
        if h.num_levels() > 0 && h.level(0).rows() > 0 && b.u8() > 200 {
            h.level_mut(0).unwrap().row_mut(0)[0] = f64::NAN;
            assert!(s.solve(&h).is_err());
            return;
        }
    }
});
