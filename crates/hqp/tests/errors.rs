//! Bad input gives typed errors; infeasible levels are normal results.
use osid_hqp::*;

fn h2() -> Hierarchy {
    let mut h = Hierarchy::new(2);
    h.push_level(faer::mat![[1.0, 0.0]].as_ref(), &[1.0], &[1.0], "a").unwrap();
    h
}

#[test]
fn nan_and_inf_in_a_are_rejected() {
    let mut h = Hierarchy::new(2);
    let e = h.push_level(faer::mat![[f64::NAN, 0.0]].as_ref(), &[0.0], &[0.0], "x").unwrap_err();
    assert!(matches!(e, HqpError::NonFinite { what: "A", row: 0, col: Some(0), .. }), "{e:?}");
    let e = h.push_level(faer::mat![[0.0, f64::INFINITY]].as_ref(), &[0.0], &[0.0], "x").unwrap_err();
    assert!(matches!(e, HqpError::NonFinite { col: Some(1), .. }), "{e:?}");
    // through level_mut: caught by solve
    let mut h = h2();
    h.level_mut(0).unwrap().row_mut(0)[1] = f64::NAN;
    let mut s = ActiveSetSolver::new(&h, Options::default());
    assert!(matches!(s.solve(&h), Err(HqpError::NonFinite { .. })));
    assert!(matches!(cascade::solve(&h, &Default::default()), Err(HqpError::NonFinite { .. })));
}

#[test]
fn empty_intervals_are_rejected() {
    let mut h = Hierarchy::new(2);
    let e = h.push_level(faer::mat![[1.0, 0.0]].as_ref(), &[2.0], &[1.0], "x").unwrap_err();
    assert!(matches!(e, HqpError::EmptyInterval { level: Some(0), row: 0, .. }), "{e:?}");
    assert!(matches!(h.push_level(faer::mat![[1.0, 0.0]].as_ref(), &[f64::INFINITY], &[f64::INFINITY], "x"), Err(HqpError::EmptyInterval { .. })));
    assert!(matches!(h.push_level(faer::mat![[1.0, 0.0]].as_ref(), &[f64::NAN], &[1.0], "x"), Err(HqpError::NonFinite { .. })));
    assert!(matches!(h.set_bounds(&[0.0, 1.0], &[1.0, 0.0]), Err(HqpError::EmptyInterval { level: None, row: 1, .. })));
}

#[test]
fn inconsistent_sizes_are_rejected() {
    let mut h = Hierarchy::new(3);
    assert!(matches!(h.push_level(faer::mat![[1.0, 0.0]].as_ref(), &[1.0], &[1.0], "x"), Err(HqpError::DimensionMismatch { .. })));
    assert!(matches!(h.push_level(faer::mat![[1.0, 0.0, 0.0]].as_ref(), &[1.0, 2.0], &[1.0], "x"), Err(HqpError::DimensionMismatch { .. })));
    assert!(matches!(h.set_bounds(&[0.0], &[1.0]), Err(HqpError::DimensionMismatch { .. })));
    assert!(matches!(h.set_regularization(Some(&[0.0]), None), Err(HqpError::DimensionMismatch { .. })));
    assert!(matches!(h.set_regularization(None, Some(&[1.0, -1.0, 1.0])), Err(HqpError::InvalidParameter { .. })));
    assert!(matches!(h.set_damping(5, 0.1), Err(HqpError::LevelOutOfRange { .. })));
    assert!(matches!(h.level_mut(0), Err(HqpError::LevelOutOfRange { .. })));
}

#[test]
fn infeasible_level_is_a_normal_result() {
    // x0 = 1 and x0 = 3 at the same level: least squares x0 = 2, slack ±1, reported.
    let mut h = Hierarchy::new(2);
    h.push_level(faer::mat![[1.0, 0.0], [1.0, 0.0]].as_ref(), &[1.0, 3.0], &[1.0, 3.0], "conflict").unwrap();
    h.push_level(faer::mat![[0.0, 1.0]].as_ref(), &[-1.0], &[f64::INFINITY], "lower").unwrap();
    let sol = solve(&h).unwrap();
    assert_eq!(sol.status, Status::Optimal);
    assert!((sol.x[0] - 2.0).abs() < 1e-12, "{:?}", sol.x);
    assert!((sol.slacks[0][0] + 1.0).abs() < 1e-12 && (sol.slacks[0][1] - 1.0).abs() < 1e-12);
    assert!((sol.slack_norms[0] - 2f64.sqrt()).abs() < 1e-12);
    assert_eq!(sol.infeasible_levels(1e-9), vec![0]);
    // x1 ≥ -1 inactive → min-norm x1 = 0
    assert!(sol.x[1].abs() < 1e-12);
}
