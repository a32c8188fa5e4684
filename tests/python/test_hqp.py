"""Tests of the osid.hqp binding (against scipy and the Clarabel cascade)."""
import numpy as np
import pytest
from scipy.optimize import lsq_linear

from osid import hqp


def test_reexports():
    assert hqp.Hierarchy and hqp.Solution
    assert issubclass(hqp.HqpError, ValueError)


def test_single_level_matches_scipy_bounded_least_squares():
    rng = np.random.default_rng(0)
    for _ in range(20):
        n, m = 6, 9
        A = rng.standard_normal((m, n))
        b = rng.standard_normal(m)
        lo, hi = -0.3 * np.ones(n), 0.4 * np.ones(n)
        h = hqp.Hierarchy(n)
        h.add_level(A, b, b, name="ls")
        h.set_bounds(lo, hi)
        sol = h.solve()
        assert sol.status == "optimal"
        ref = lsq_linear(A, b, bounds=(lo, hi), method="bvls", tol=1e-12)
        # A full column rank: x unique
        np.testing.assert_allclose(sol.x, ref.x, atol=1e-8)
        np.testing.assert_allclose(sol.slacks[0], b - A @ sol.x, atol=1e-10)


def test_hierarchy_against_cascade_and_warm_start():
    rng = np.random.default_rng(1)
    n = 10
    h = hqp.Hierarchy(n)
    A1 = rng.standard_normal((3, n))
    h.add_level(A1, A1 @ np.ones(n), A1 @ np.ones(n), name="eq")
    A2 = rng.standard_normal((5, n))
    h.add_level(A2, -np.inf * np.ones(5), -np.ones(5), name="upper")
    A3 = rng.standard_normal((12, n))
    t = rng.standard_normal(12)
    h.add_level(A3, t, t, name="infeasible")
    h.set_regularization(x_ref=np.zeros(n), weights=np.ones(n))
    s = h.solve(method="active_set")
    c = h.solve(method="cascade")
    assert len(s.slacks) == 3 and len(s.active) == 3
    assert np.linalg.norm(s.slacks[0]) < 1e-10
    assert h.compare(s.x, c.x, 1e-6) <= 0  # active set not worse
    for k in range(3):
        np.testing.assert_allclose(s.slack_norms[k], c.slack_norms[k], atol=1e-5 * (1 + s.slack_norms[k]))
    # warm start from the previous solution and from its active set
    w = h.solve(warm_start=s)
    np.testing.assert_allclose(w.x, s.x, atol=1e-10)
    w2 = h.solve(warm_start=s.active)
    np.testing.assert_allclose(w2.x, s.x, atol=1e-10)
    assert w.status == "optimal" and w2.status == "optimal"


def test_errors_are_value_errors():
    h = hqp.Hierarchy(2)
    with pytest.raises(ValueError):
        h.add_level(np.array([[np.nan, 0.0]]), np.zeros(1), np.zeros(1))
    with pytest.raises(hqp.HqpError):
        h.add_level(np.array([[1.0, 0.0]]), np.ones(1), np.zeros(1))
    with pytest.raises(ValueError):
        h.add_level(np.ones((1, 3)), np.zeros(1), np.zeros(1))
    with pytest.raises(ValueError):
        h.set_bounds(np.zeros(3), np.ones(3))
    with pytest.raises(ValueError):
        h.solve(method="nope")


def test_infeasible_level_is_reported():
    h = hqp.Hierarchy(1)
    h.add_level(np.array([[1.0], [1.0]]), np.array([0.0, 2.0]), np.array([0.0, 2.0]))
    sol = h.solve()
    assert sol.status == "optimal"
    np.testing.assert_allclose(sol.x, [1.0], atol=1e-12)
    np.testing.assert_allclose(sol.slacks[0], [-1.0, 1.0], atol=1e-12)
