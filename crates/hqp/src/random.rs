//! Random hierarchy generator with rank-coupled levels (in the spirit of the SOTH
//! and LexLS test generators: each level is built from rows of earlier levels plus
//! fresh rank), mixing equalities, lower, upper and double bounds, infeasible levels
//! and optional degenerate features. Public so benches and other crates' tests can
//! use it.
use crate::hierarchy::Hierarchy;
use rand::Rng;

/// Parameters of [`random_hierarchy`].
#[derive(Debug, Clone)]
pub struct RandomSpec {
    /// Number of variables.
    pub n: usize,
    /// Number of levels.
    pub levels: usize,
    /// Rows per level, inclusive range.
    pub rows: (usize, usize),
    /// Probability that a row is an inequality (then lower / upper / double equally).
    pub p_ineq: f64,
    /// Probability that a level gets inconsistent (random) targets.
    pub p_infeasible: f64,
    /// Probability that a row is duplicated inside its level.
    pub p_duplicate: f64,
    /// Probability that a row is zeroed.
    pub p_zero_row: f64,
    /// Probability that a level is an exact copy of a higher one.
    pub p_copy_level: f64,
    /// Probability of a double-bounded row with `lo = hi` typed as an inequality.
    pub p_flat_double: f64,
    /// Hard bounds on x.
    pub bounds: bool,
    /// Global scale of all data (`A`, `lo`, `hi`, bounds).
    pub scale: f64,
    /// Per-level scales drawn log-uniformly in `[1/level_scale_spread, level_scale_spread]`.
    pub level_scale_spread: f64,
}

impl RandomSpec {
    /// A plain spec: `n` variables, `levels` levels, 1..=max(2, n/2) rows each.
    pub fn new(n: usize, levels: usize) -> Self {
        RandomSpec {
            n,
            levels,
            rows: (1, (n / 2).max(2)),
            p_ineq: 0.5,
            p_infeasible: 0.3,
            p_duplicate: 0.0,
            p_zero_row: 0.0,
            p_copy_level: 0.0,
            p_flat_double: 0.0,
            bounds: false,
            scale: 1.0,
            level_scale_spread: 1.0,
        }
    }
    /// Randomizes every feature for the given size ranges (used by the test suites).
    pub fn random<R: Rng>(rng: &mut R, n: (usize, usize), levels: (usize, usize)) -> Self {
        let nn = rng.random_range(n.0..=n.1);
        let p = rng.random_range(levels.0..=levels.1);
        let maxrows = ((nn as f64) * rng.random_range(0.3..1.0) / (p as f64).sqrt()).ceil() as usize;
        RandomSpec {
            n: nn,
            levels: p,
            rows: (1, maxrows.clamp(1, 40)),
            p_ineq: rng.random_range(0.0..1.0),
            p_infeasible: rng.random_range(0.0..0.6),
            p_duplicate: if rng.random_bool(0.2) { 0.1 } else { 0.0 },
            p_zero_row: if rng.random_bool(0.1) { 0.05 } else { 0.0 },
            p_copy_level: if rng.random_bool(0.1) { 0.3 } else { 0.0 },
            p_flat_double: if rng.random_bool(0.2) { 0.2 } else { 0.0 },
            bounds: rng.random_bool(0.3),
            scale: 1.0,
            level_scale_spread: if rng.random_bool(0.2) { 100.0 } else { 1.0 },
        }
    }
}

/// Standard normal sample (Box–Muller).
pub fn gauss<R: Rng>(rng: &mut R) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Draws a hierarchy according to `spec`.
pub fn random_hierarchy<R: Rng>(rng: &mut R, spec: &RandomSpec) -> Hierarchy {
    let n = spec.n;
    let mut h = Hierarchy::new(n);
    let xt: Vec<f64> = (0..n).map(|_| gauss(rng)).collect();
    let mut pool: Vec<Vec<f64>> = Vec::new();
    let mut levels_data: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = Vec::new();
    for k in 0..spec.levels {
        let lscale = if spec.level_scale_spread > 1.0 {
            let l = spec.level_scale_spread.ln();
            (rng.random_range(-l..l)).exp()
        } else {
            1.0
        } * spec.scale;
        if k > 0 && rng.random_bool(spec.p_copy_level) {
            let j = rng.random_range(0..k);
            let (a, lo, hi) = levels_data[j].clone();
            let m = lo.len();
            h.push_level_row_major(m, &a, &lo, &hi, &format!("copy{k}of{j}")).unwrap();
            levels_data.push((a, lo, hi));
            continue;
        }
        let m = rng.random_range(spec.rows.0..=spec.rows.1.max(spec.rows.0));
        let r_free = rng.random_range(0..=m.min(n));
        let r_link = if pool.is_empty() { 0 } else { rng.random_range(0..=m.min(pool.len()).min(n)) };
        let r_free = if r_free + r_link == 0 && m > 0 { 1 } else { r_free };
        let mut basis: Vec<Vec<f64>> = Vec::new();
        for _ in 0..r_free {
            basis.push((0..n).map(|_| gauss(rng)).collect());
        }
        for _ in 0..r_link {
            // a random combination of 1–2 earlier rows
            let a = rng.random_range(0..pool.len());
            let b = rng.random_range(0..pool.len());
            let (ca, cb) = (gauss(rng), if rng.random_bool(0.5) { gauss(rng) } else { 0.0 });
            basis.push((0..n).map(|j| ca * pool[a][j] + cb * pool[b][j]).collect());
        }
        let mut a = vec![0.0; m * n];
        for i in 0..m {
            let coef: Vec<f64> = (0..basis.len()).map(|_| gauss(rng)).collect();
            for (c, bv) in coef.iter().zip(&basis) {
                for j in 0..n {
                    a[i * n + j] += c * bv[j];
                }
            }
        }
        for i in 0..m {
            if rng.random_bool(spec.p_zero_row) {
                a[i * n..(i + 1) * n].iter_mut().for_each(|v| *v = 0.0);
            }
        }
        for i in 1..m {
            if rng.random_bool(spec.p_duplicate) {
                let src = rng.random_range(0..i);
                let row: Vec<f64> = a[src * n..(src + 1) * n].to_vec();
                a[i * n..(i + 1) * n].copy_from_slice(&row);
            }
        }
        let infeasible = rng.random_bool(spec.p_infeasible);
        let mut lo = vec![0.0; m];
        let mut hi = vec![0.0; m];
        for i in 0..m {
            let row = &a[i * n..(i + 1) * n];
            let v: f64 = row.iter().zip(&xt).map(|(p, q)| p * q).sum();
            let rn = row.iter().map(|t| t * t).sum::<f64>().sqrt().max(1e-3);
            let target = if infeasible { v + rn * gauss(rng) } else { v };
            if rng.random_bool(spec.p_ineq) {
                let d1 = rn * rng.random_range(-0.5..1.5);
                let d2 = rn * rng.random_range(-0.5..1.5);
                match rng.random_range(0..3) {
                    0 => {
                        lo[i] = target - d1;
                        hi[i] = f64::INFINITY;
                    }
                    1 => {
                        lo[i] = f64::NEG_INFINITY;
                        hi[i] = target + d1;
                    }
                    _ => {
                        if rng.random_bool(spec.p_flat_double) {
                            lo[i] = target;
                            hi[i] = target;
                        } else {
                            let (p, q) = (target - d1.abs(), target + d2.abs());
                            lo[i] = p.min(q);
                            hi[i] = p.max(q);
                        }
                    }
                }
            } else {
                lo[i] = target;
                hi[i] = target;
            }
        }
        // the pool keeps unscaled rows so that every level carries exactly its own scale
        for i in 0..m {
            pool.push(a[i * n..(i + 1) * n].to_vec());
        }
        for v in a.iter_mut() {
            *v *= lscale;
        }
        for v in lo.iter_mut().chain(hi.iter_mut()) {
            *v *= lscale;
        }
        h.push_level_row_major(m, &a, &lo, &hi, &format!("level{k}")).unwrap();
        levels_data.push((a, lo, hi));
    }
    if spec.bounds {
        let lo: Vec<f64> = xt.iter().map(|v| if rng.random_bool(0.2) { f64::NEG_INFINITY } else { v - rng.random_range(-0.2..2.0) }).collect();
        let hi: Vec<f64> = xt.iter().zip(&lo).map(|(v, l)| {
            if rng.random_bool(0.2) { f64::INFINITY } else { (v + rng.random_range(-0.2..2.0)).max(if l.is_finite() { *l } else { f64::NEG_INFINITY }) }
        }).collect();
        h.set_bounds(&lo, &hi).unwrap();
    }
    h
}

/// Multiplies every number of `h` by `1 + eps·N(0,1)` (shape unchanged, in place).
pub fn perturb<R: Rng>(h: &mut Hierarchy, rng: &mut R, eps: f64) {
    for k in 0..h.num_levels() {
        let mut lm = h.level_mut(k).unwrap();
        {
            let mut a = lm.a_mut();
            for j in 0..a.ncols() {
                for i in 0..a.nrows() {
                    a[(i, j)] *= 1.0 + eps * gauss(rng);
                }
            }
        }
        let (lo, hi) = lm.bounds_mut();
        for i in 0..lo.len() {
            if lo[i] == hi[i] {
                let d = eps * gauss(rng) * (1.0 + lo[i].abs());
                lo[i] += d;
                hi[i] = lo[i];
            } else {
                if lo[i].is_finite() {
                    lo[i] += eps * gauss(rng) * (1.0 + lo[i].abs());
                }
                if hi[i].is_finite() {
                    hi[i] += eps * gauss(rng) * (1.0 + hi[i].abs());
                }
                if lo[i] > hi[i] {
                    let t = 0.5 * (lo[i] + hi[i]);
                    lo[i] = t;
                    hi[i] = t;
                }
            }
        }
    }
}

/// A hierarchy shaped like the whole-body controller's: `reduced = true` gives the
/// reduced formulation (30–45 variables), otherwise the full one (80–120 variables);
/// 5–8 levels, 40–150 rows of which about half are inequalities (contact-force
/// positivity and limit rows at the top, task equalities and inequalities below, a
/// posture level last).
pub fn controller_like<R: Rng>(rng: &mut R, reduced: bool) -> Hierarchy {
    let n = if reduced { rng.random_range(30..=45) } else { rng.random_range(80..=120) };
    let p = rng.random_range(5..=8);
    let total = rng.random_range(40..=150usize).max(2 * p);
    let xt: Vec<f64> = (0..n).map(|_| gauss(rng)).collect();
    let mut h = Hierarchy::new(n);
    // distribute rows: top-level inequalities, last-level posture
    let posture = (n / 3).clamp(4, 30).min(total / 3);
    let rest = total - posture;
    let mut sizes = vec![rest / (p - 1); p - 1];
    sizes[0] += rest % (p - 1);
    sizes.push(posture);
    let mut pool: Vec<Vec<f64>> = Vec::new();
    for (k, &m) in sizes.iter().enumerate() {
        let mut a = vec![0.0; m * n];
        let mut lo = vec![0.0; m];
        let mut hi = vec![0.0; m];
        for i in 0..m {
            // sparse-ish rows (controller Jacobians touch part of the variables)
            let dens = if k + 1 == p { 0.1 } else { 0.5 };
            for j in 0..n {
                if rng.random_bool(dens) {
                    a[i * n + j] = gauss(rng);
                }
            }
            if !pool.is_empty() && rng.random_bool(0.15) {
                let s = rng.random_range(0..pool.len());
                for j in 0..n {
                    a[i * n + j] = pool[s][j] * gauss(rng).abs().max(0.1);
                }
            }
            let row = &a[i * n..(i + 1) * n];
            let v: f64 = row.iter().zip(&xt).map(|(p, q)| p * q).sum();
            let ineq = if k == 0 { true } else if k + 1 == p { false } else { rng.random_bool(0.55) };
            let noise = gauss(rng) * 0.3;
            if ineq {
                match rng.random_range(0..3) {
                    0 => {
                        lo[i] = v - 0.5 + noise;
                        hi[i] = f64::INFINITY
                    }
                    1 => {
                        lo[i] = f64::NEG_INFINITY;
                        hi[i] = v + 0.5 + noise
                    }
                    _ => {
                        lo[i] = v - 1.0 + noise;
                        hi[i] = v + 1.0 + noise
                    }
                }
            } else {
                let t = v + if k + 1 == p { gauss(rng) } else { 0.2 * gauss(rng) };
                lo[i] = t;
                hi[i] = t;
            }
        }
        for i in 0..m {
            pool.push(a[i * n..(i + 1) * n].to_vec());
        }
        h.push_level_row_major(m, &a, &lo, &hi, &format!("task{k}")).unwrap();
    }
    h
}
