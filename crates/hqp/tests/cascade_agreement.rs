//! The dedicated active-set solver against the Clarabel cascade on random
//! rank-coupled hierarchies (2,650 in the normal suite; 21,000 with OSID_LONG_TESTS=1).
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
//!   cascade's own `x` moves when its band is widened);
//! * where the cascade is worse than the active set at some level `j` (beyond
//!   `LEX_TOL_CASCADE_WORSE`, within `LEX_TOL`), it did not reach that level's optimum:
//!   slack vectors are compared above `j` only, `x` is not compared.
mod common;
use common::*;

fn run(seeds: std::ops::Range<u64>, n: (usize, usize), p: (usize, usize), min_checked_frac: f64, max_failed_frac: f64, opts: &osid_hqp::CascadeOptions) {
    let mut st = Stats::default();
    let count = seeds.end - seeds.start;
    for seed in seeds {
        let h = random_case(seed, n, p);
        check_against_cascade_with(&h, &format!("seed {seed} n {:?} p {:?}", n, p), &mut st, opts);
    }
    eprintln!("{st:?}");
    assert_eq!(st.problems as u64, count);
    // the oracle must actually have been usable on most problems
    assert!(st.cascade_failed as f64 <= max_failed_frac * count as f64, "{st:?}");
    assert!(st.slack_checked as f64 >= min_checked_frac * count as f64, "{st:?}");
}

#[test]
fn random_small_hierarchies() {
    run(0..1850, (5, 30), (1, 8), 0.2, 0.1, &Default::default());
}

#[test]
fn random_medium_hierarchies() {
    // Clarabel fails (NumericalError / InsufficientProgress) on a large share of the
    // bigger hierarchies even with the widened band; those are only checked for status.
    run(100_000..100_150, (30, 120), (1, 8), 0.1, 0.6, &Default::default());
}

/// Seeds of the gated long test on which the default cascade fails at every retry
/// (NumericalError / InsufficientProgress / MaxIterations); with it the oracle checked
/// only 10 % of the 1,000 big hierarchies (the test requires 20 %). The robust cascade
/// (rows scaled to unit norm, a failed stage retried at the same band with a stronger,
/// re-centred proximal term) is `Optimal` on each and passes the full slack check.
#[test]
fn oracle_usable_where_clarabel_failed() {
    for (seed, n) in [(1_000_015, (5, 40)), (1_000_300, (5, 40)), (1_000_386, (5, 40)), (2_000_009, (40, 120)), (2_000_013, (40, 120))] {
        let h = random_case(seed, n, (1, 8));
        let o = osid_hqp::CascadeOptions::robust();
        assert!(osid_hqp::cascade::solve(&h, &Default::default()).is_err(), "seed {seed}: the default cascade no longer fails");
        let c = osid_hqp::cascade::solve(&h, &o).unwrap_or_else(|e| panic!("seed {seed}: cascade failed: {e}"));
        assert_eq!(c.status, osid_hqp::Status::Optimal, "seed {seed}");
        let mut st = Stats::default();
        check_against_cascade_with(&h, &format!("seed {seed}"), &mut st, &o);
        assert_eq!(st.slack_checked, 1, "seed {seed}: {st:?}");
    }
}

/// The first seeds of the long sweep's two families, on every run: CI checks 600 of its 20,000
/// hierarchies of 5–40 variables and 50 of its 1,000 of 40–120 (with the 2,000 above, 2,650
/// hierarchies in all).
#[test]
fn long_sweep_slice() {
    let o = osid_hqp::CascadeOptions::robust();
    run(1_000_000..1_000_600, (5, 40), (1, 8), 0.2, 0.1, &o);
    run(2_000_000..2_000_050, (40, 120), (1, 8), 0.2, 0.6, &o);
}

#[test]
fn long_random_hierarchies() {
    if std::env::var("OSID_LONG_TESTS").ok().as_deref() != Some("1") {
        eprintln!("skipped (set OSID_LONG_TESTS=1)");
        return;
    }
    // the robust cascade: with the default one only 10 % of the big hierarchies were
    // checked at the tightest band (the test requires 20 %)
    let o = osid_hqp::CascadeOptions::robust();
    run(1_000_000..1_020_000, (5, 40), (1, 8), 0.2, 0.1, &o);
    run(2_000_000..2_001_000, (40, 120), (1, 8), 0.2, 0.6, &o);
}
