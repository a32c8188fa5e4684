//! Every kernel on the scalar path against the dispatched one (the vector path where the CPU has
//! one), and against pulp's emulated 2- and 8-lane types (the shapes of NEON and AVX-512, which
//! this machine cannot run natively), on random sizes 0..70. The solver's kernels differ by
//! rounding only: a sum of `m` products computed with and without FMA differs by at most
//! `2 m ε Σ|terms|` (each path is within `m ε Σ|terms|` of the exact sum, Higham's γₘ to first
//! order); element-wise updates by `2 ε` of their terms' magnitudes. The portable kernels agree
//! bit for bit.

use super::matrix::{gemm_tn_on, gemv_n_on, gemv_t_on, rank1_on};
use super::vector::{axpy_on, dot_on, rot_on};
use super::*;
use pulp::{Scalar, Scalar128b, Scalar512b};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const EPS: f64 = f64::EPSILON;
const TRIALS: usize = 300;

fn vec_of(r: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| r.random_range(-1.0..1.0) * 10f64.powi(r.random_range(-3..3))).collect()
}

/// `|got − want| ≤ 2 m ε scale` (plus the smallest normal, for zero scales).
fn close(got: f64, want: f64, m: usize, scale: f64, what: &str) {
    let bound = 2.0 * m.max(1) as f64 * EPS * scale + f64::MIN_POSITIVE;
    assert!((got - want).abs() <= bound, "{what}: {got:e} vs {want:e}, bound {bound:e}");
}

fn abs_dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x * y).abs()).sum()
}

/// `f(rng, a, b)` for `TRIALS` random pairs of vectors of a random length in 0..70.
fn for_random_vectors(seed: u64, mut f: impl FnMut(&mut ChaCha8Rng, &[f64], &[f64])) {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..TRIALS {
        let n = r.random_range(0..70);
        let (a, b) = (vec_of(&mut r, n), vec_of(&mut r, n));
        f(&mut r, &a, &b);
    }
}

/// `dot`, `axpy` and `rot` on the path of `p` against the scalar path.
fn vector_kernels_against_scalar<S: Simd>(p: S) {
    for_random_vectors(24, |r, a, b| {
        let n = a.len();
        close(dot_on(p, a, b), dot_on(Scalar::new(), a, b), n, abs_dot(a, b), "dot");
        let alpha = r.random_range(-2.0..2.0);
        let (mut y1, mut y2) = (b.to_vec(), b.to_vec());
        axpy_on(p, alpha, a, &mut y1);
        axpy_on(Scalar::new(), alpha, a, &mut y2);
        for i in 0..n {
            close(y1[i], y2[i], 1, (alpha * a[i]).abs() + b[i].abs(), "axpy");
        }
        let t: f64 = r.random_range(0.0..std::f64::consts::TAU);
        let (c, s) = (t.cos(), t.sin());
        let (mut x1, mut z1, mut x2, mut z2) = (a.to_vec(), b.to_vec(), a.to_vec(), b.to_vec());
        rot_on(p, c, s, &mut x1, &mut z1);
        rot_on(Scalar::new(), c, s, &mut x2, &mut z2);
        for i in 0..n {
            let scale = (c * a[i]).abs() + (s * b[i]).abs() + (s * a[i]).abs() + (c * b[i]).abs();
            close(x1[i], x2[i], 1, scale, "rot x");
            close(z1[i], z2[i], 1, scale, "rot y");
        }
    });
}

/// `gemv_t`, `gemv_n`, `rank1` and `gemm_tn` on the path of `p` against the scalar path.
fn matrix_kernels_against_scalar<S: Simd>(p: S) {
    let mut r = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..TRIALS {
        let (n, k, m) = (r.random_range(0..70), r.random_range(0..12), r.random_range(0..10));
        let ld = n + r.random_range(0..3);
        let cols = vec_of(&mut r, ld * k.max(1));
        let col = |l: usize| &cols[l * ld..l * ld + n];
        // gemv_t: out[j] = col_j · v
        let v = vec_of(&mut r, n);
        let (mut o1, mut o2) = (vec![0.0; k], vec![0.0; k]);
        gemv_t_on(p, &cols, ld, k, &v, &mut o1);
        gemv_t_on(Scalar::new(), &cols, ld, k, &v, &mut o2);
        for j in 0..k {
            close(o1[j], o2[j], n, abs_dot(col(j), &v), "gemv_t");
        }
        // gemv_n: w = Σ c_l col_l
        let c = vec_of(&mut r, k);
        let (mut w1, mut w2) = (vec![9.0; n], vec![9.0; n]);
        gemv_n_on(p, &cols, ld, &c, &mut w1);
        gemv_n_on(Scalar::new(), &cols, ld, &c, &mut w2);
        for i in 0..n {
            let scale: f64 = (0..k).map(|l| (c[l] * cols[l * ld + i]).abs()).sum();
            close(w1[i], w2[i], k, scale, "gemv_n");
        }
        // rank1: col_l −= f_l w
        let (mut c1, mut c2) = (cols.clone(), cols.clone());
        rank1_on(p, &mut c1, ld, &c, &v);
        rank1_on(Scalar::new(), &mut c2, ld, &c, &v);
        for l in 0..k {
            for i in 0..ld {
                let scale = if i < n { cols[l * ld + i].abs() + (c[l] * v[i]).abs() } else { 0.0 };
                close(c1[l * ld + i], c2[l * ld + i], 1, scale, "rank1");
            }
        }
        // gemm_tn: out[c·ldo + j] = col_j · row_{idx[c]}
        let lda = n + 1;
        let a = vec_of(&mut r, lda * m.max(1));
        let idx: Vec<usize> = (0..m).map(|_| r.random_range(0..m)).collect();
        let ldo = k + 2;
        let (mut p1, mut p2) = (vec![7.0; ldo * m.max(1)], vec![7.0; ldo * m.max(1)]);
        gemm_tn_on(p, &cols, ld, k, &a, lda, &idx, n, &mut p1, ldo);
        gemm_tn_on(Scalar::new(), &cols, ld, k, &a, lda, &idx, n, &mut p2, ldo);
        for (cc, &ic) in idx.iter().enumerate() {
            for j in 0..k {
                let scale = abs_dot(col(j), &a[ic * lda..ic * lda + n]);
                close(p1[cc * ldo + j], p2[cc * ldo + j], n, scale, "gemm_tn");
            }
        }
    }
}

/// Both comparisons, compiled for the path it is dispatched on.
struct AgainstScalar;
impl WithSimd for AgainstScalar {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: Simd>(self, p: S) {
        vector_kernels_against_scalar(p);
        matrix_kernels_against_scalar(p);
    }
}

#[test]
fn dispatched_kernels_against_scalar() {
    dispatch(AgainstScalar);
    // the public entry points are the dispatched kernels
    let (a, b) = ([1.0, 2.0, 3.0, 4.0, 5.0], [5.0, 4.0, 3.0, 2.0, 1.0]);
    assert_eq!(dot(&a, &b), 35.0);
    assert_eq!(norm(&[3.0, 4.0]), 5.0);
}

#[test]
fn two_and_eight_lane_kernels_against_scalar() {
    AgainstScalar.with_simd(Scalar128b);
    AgainstScalar.with_simd(Scalar512b);
}

#[test]
fn portable_kernels_agree_bit_for_bit() {
    for_random_vectors(3, |_, a, b| {
        assert_eq!(portable::dot(a, b).to_bits(), portable::dot_lanes(a, b).to_bits());
        let (mut y1, mut y2) = (b.to_vec(), b.to_vec());
        portable::axpy(0.3, a, &mut y1);
        portable::axpy_lanes(0.3, a, &mut y2);
        assert!(y1.iter().zip(&y2).all(|(p, q)| p.to_bits() == q.to_bits()));
    });
}

#[test]
fn the_forced_scalar_path_is_taken() {
    let forced = cfg!(feature = "scalar") || std::env::var("OSID_SIMD").is_ok_and(|v| v.trim().eq_ignore_ascii_case("scalar"));
    if forced {
        assert_eq!(lanes(), 1);
    }
    eprintln!("kernels: {} f64 lane(s){}", lanes(), if forced { " (scalar forced)" } else { "" });
}
