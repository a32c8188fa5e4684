//! The dedicated active-set solver against the Clarabel cascade on random
//! rank-coupled hierarchies (≥ 2,000 in the normal suite; more with OSID_LONG_TESTS=1).
//!
//! Checks, per hierarchy (tolerances in `common/mod.rs`):
//! * status `Optimal`;
//! * lexicographic check on the implied slacks: at the first level where the two
//!   differ, the active-set solution is not the worse one (`AS worse` needs a margin
//!   of `LEX_TOL = 1e-6` relative; `cascade worse` is recognized from
//!   `LEX_TOL_CASCADE_WORSE = 1e-10` relative because its one-sided band can only
//!   worsen the held levels);
//! * wherever the cascade is `Solved` at its tightest band (status `Optimal`): every
//!   level's slack vector agrees to `1e-6 · s_k` (∞-norm, `s_k` = level data scale)
//!   and `x` agrees to `1e-5 (1 + ‖x‖)` unless `x` is numerically non-unique (the
//!   cascade's own `x` moves when its band is widened).
mod common;
use common::*;

fn run(seeds: std::ops::Range<u64>, n: (usize, usize), p: (usize, usize), min_checked_frac: f64, max_failed_frac: f64) {
    let mut st = Stats::default();
    let count = seeds.end - seeds.start;
    for seed in seeds {
        let h = random_case(seed, n, p);
        check_against_cascade(&h, &format!("seed {seed} n {:?} p {:?}", n, p), &mut st);
    }
    eprintln!("{st:?}");
    assert_eq!(st.problems as u64, count);
    // the oracle must actually have been usable on most problems
    assert!(st.cascade_failed as f64 <= max_failed_frac * count as f64, "{st:?}");
    assert!(st.slack_checked as f64 >= min_checked_frac * count as f64, "{st:?}");
}

#[test]
fn random_small_hierarchies() {
    run(0..1850, (5, 30), (1, 8), 0.2, 0.1);
}

#[test]
fn random_medium_hierarchies() {
    // Clarabel fails (NumericalError / InsufficientProgress) on a large share of the
    // bigger hierarchies even with the widened band; those are only checked for status.
    run(100_000..100_150, (30, 120), (1, 8), 0.1, 0.6);
}

#[test]
fn long_random_hierarchies() {
    if std::env::var("OSID_LONG_TESTS").ok().as_deref() != Some("1") {
        eprintln!("skipped (set OSID_LONG_TESTS=1)");
        return;
    }
    run(1_000_000..1_020_000, (5, 40), (1, 8), 0.2, 0.1);
    run(2_000_000..2_001_000, (40, 120), (1, 8), 0.2, 0.6);
}
