//! Hierarchies dumped by the whole-body controller (`osid-tasks`), compared with the
//! Clarabel cascade. Text format: first line `n N`, then per level a line
//! `level ROWS NAME` followed by `ROWS` lines `lo hi a_1 … a_n` (`inf`, `-inf` allowed).
use osid_hqp::cascade::{self, CascadeOptions};
use osid_hqp::compare::level_scale;
use osid_hqp::*;

fn parse_f(s: &str) -> f64 {
    match s {
        "inf" | "+inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        _ => s.parse().unwrap_or_else(|_| panic!("bad number {s:?}")),
    }
}

fn load(text: &str) -> Hierarchy {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let head: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    assert_eq!(head[0], "n");
    let n: usize = head[1].parse().unwrap();
    let mut h = Hierarchy::new(n);
    while let Some(l) = lines.next() {
        let mut it = l.splitn(3, ' ');
        assert_eq!(it.next(), Some("level"));
        let m: usize = it.next().unwrap().parse().unwrap();
        let name = it.next().unwrap_or("").trim().to_string();
        let (mut a, mut lo, mut hi) = (Vec::with_capacity(m * n), Vec::with_capacity(m), Vec::with_capacity(m));
        for _ in 0..m {
            let v: Vec<f64> = lines.next().unwrap().split_whitespace().map(parse_f).collect();
            assert_eq!(v.len(), n + 2);
            lo.push(v[0]);
            hi.push(v[1]);
            a.extend_from_slice(&v[2..]);
        }
        h.push_level_row_major(m, &a, &lo, &hi, &name).unwrap();
    }
    h
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|t| t * t).sum::<f64>().sqrt()
}

/// Solves `h` with the active-set solver and the cascade; checks that every level the
/// cascade meets exactly is met exactly, and that the active-set solution is not
/// lexicographically worse than the cascade's.
fn check(h: &Hierarchy, label: &str) -> (Solution, Solution) {
    let a = osid_hqp::solve(h).unwrap();
    // The default cascade first; if it fails, the robust one (rows scaled to unit norm).
    let c = match cascade::solve(h, &CascadeOptions::default()).or_else(|_| cascade::solve(h, &CascadeOptions::robust())) {
        Ok(c) => c,
        Err(e) => {
            // (only the solver's own slacks can be reported)
            eprintln!("{label}: cascade failed ({e}); solver slacks {:?}", a.slack_norms);
            return (a.clone(), a);
        }
    };
    let xn = norm(&a.x);
    for k in 0..h.num_levels() {
        let sc = level_scale(h, k, xn);
        eprintln!(
            "{label}: level {k} {:>12}: as {:.3e}  cascade {:.3e}  (scale {:.2e})",
            h.level(k).name(),
            a.slack_norms[k],
            c.slack_norms[k],
            sc
        );
    }
    assert_eq!(a.status, Status::Optimal, "{label}: status");
    let ord = lexicographic_compare(h, &a.x, &c.x, 1e-6);
    assert!(ord.a_not_worse(), "{label}: active set lexicographically worse than the cascade: {ord:?}");
    for k in 0..h.num_levels() {
        let sc = level_scale(h, k, xn);
        if c.slack_norms[k] <= 1e-9 * sc {
            assert!(
                a.slack_norms[k] <= 1e-10 * sc,
                "{label}: level {k} ({}) is feasible (cascade {:.2e}) but the solver leaves slack {:.3e}",
                h.level(k).name(),
                c.slack_norms[k],
                a.slack_norms[k]
            );
        } else {
            break;
        }
    }
    (a, c)
}

/// hrp2c, seed 2, one foot, reduced explicit-force formulation: the force level
/// ("contacts", inequalities only) is feasible; the solver used to stop with slack
/// 6.4e-8 on it, froze it and lost degrees of freedom below ("priority 3": 51.2 instead
/// of 40.5).
#[test]
fn hrp2c_seed2_reduced_force_level_feasible() {
    let h = load(include_str!("data/hrp2c_seed2_reduced.txt"));
    let (a, _c) = check(&h, "hrp2c seed 2");
    assert!(a.slack_norms[0] < 1e-9, "contacts slack {:.3e}", a.slack_norms[0]);
}

/// hrp2c, seed 91, two feet with friction pyramids, explicit-force formulation (the
/// exactness test's reduced = full comparison). With the former multiplier tolerance
/// (1e-9) the solver kept a hard inequality whose multiplier had the wrong sign and
/// stopped at posture slack 82.84450; the full formulation's solution, mapped into these
/// variables (`hrp2c_seed91_explicit.cert`), meets every higher level and reaches
/// 82.84389. The cascade cannot separate the two (it holds the upper levels only to
/// ~1e-5), so the certificate is the oracle: no level may be worse than it, beyond
/// 1e-9 of the level's scale, before the first level where the solver is better.
#[test]
fn hrp2c_seed91_explicit_not_worse_than_certificate() {
    let h = load(include_str!("data/hrp2c_seed91_explicit.txt"));
    let cert: Vec<f64> = include_str!("data/hrp2c_seed91_explicit.cert").split_whitespace().map(parse_f).collect();
    assert_eq!(cert.len(), h.n());
    let a = osid_hqp::solve(&h).unwrap();
    assert_eq!(a.status, Status::Optimal);
    let cs = compare::slacks(&h, &cert);
    let xn = norm(&a.x).max(norm(&cert));
    for k in 0..h.num_levels() {
        let sc = level_scale(&h, k, xn);
        let c = norm(&cs[k]);
        eprintln!("level {k}: solver {:.9e}  certificate {:.9e}  (scale {sc:.2e})", a.slack_norms[k], c);
        assert!(a.slack_norms[k] <= c + 1e-9 * sc, "level {k} ({}): solver slack {:.9e} worse than the certificate's {:.9e}", h.level(k).name(), a.slack_norms[k], c);
        if a.slack_norms[k] < c - 1e-9 * sc {
            break;
        }
    }
}

/// Checks the hierarchies of the files listed in `$HQP_CASES` (whitespace separated, same
/// text format) against the cascade: `HQP_CASES="a.txt b.txt" cargo test -p osid-hqp
/// --release --test controller_cases -- --ignored --nocapture`.
#[test]
#[ignore = "tool: needs $HQP_CASES"]
fn cases_from_env() {
    let list = std::env::var("HQP_CASES").unwrap_or_default();
    let mut failed = vec![];
    for f in list.split_whitespace() {
        let h = load(&std::fs::read_to_string(f).unwrap());
        if std::panic::catch_unwind(|| check(&h, f)).is_err() {
            failed.push(f.to_string());
        }
    }
    assert!(failed.is_empty(), "failed: {failed:?}");
}
