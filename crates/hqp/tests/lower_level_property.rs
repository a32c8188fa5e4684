//! Property (proptest): adding a lower level never increases any higher level's
//! optimal slack norm (tolerance 1e-9 relative to the level's data scale).
mod common;
use common::*;
use osid_hqp::compare::level_scale;
use osid_hqp::random::{random_hierarchy, RandomSpec};
use osid_hqp::*;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn adding_a_lower_level_never_degrades_higher_ones(seed in 0u64..u64::MAX, n in 3usize..25, p in 1usize..6, extra_rows in 1usize..15) {
        let mut r = rng(seed);
        let mut spec = RandomSpec::random(&mut r, (n, n), (p + 1, p + 1));
        spec.n = n;
        let full = random_hierarchy(&mut r, &spec);
        // `base` = first p levels, `full` = base + one more level (with `extra_rows` rows
        // replaced by a fresh random block to vary it)
        let mut base = Hierarchy::new(n);
        for k in 0..p {
            let l = full.level(k);
            base.push_level(l.a(n), l.lo(), l.hi(), l.name()).unwrap();
        }
        if let Some((lo, hi)) = full.bounds() { base.set_bounds(lo, hi).unwrap(); }
        let mut more = base.clone();
        let a: Vec<f64> = (0..extra_rows * n).map(|_| osid_hqp::random::gauss(&mut r)).collect();
        let lo: Vec<f64> = (0..extra_rows).map(|_| 3.0 * osid_hqp::random::gauss(&mut r)).collect();
        more.push_level_row_major(extra_rows, &a, &lo, &lo, "extra").unwrap();
        let sb = solve(&base).unwrap();
        let sm = solve(&more).unwrap();
        prop_assert_eq!(sb.status, Status::Optimal);
        prop_assert_eq!(sm.status, Status::Optimal);
        let xn = norm(&sb.x).max(norm(&sm.x));
        for k in 0..p {
            let tol = 1e-9 * level_scale(&base, k, xn);
            prop_assert!(sm.slack_norms[k] <= sb.slack_norms[k] + tol, "level {}: {} > {}", k, sm.slack_norms[k], sb.slack_norms[k]);
        }
    }
}
