"""CHIMP's tools from Python (issue 22): `osid.stability` against independent computations —
scipy's LP for the Chebyshev centre, a brute-force grid, the thesis's closed forms re-derived
here for the M-stop bounds, and numpy's rank of Jacobians from `osid.frame_jacobian` for the
mobility."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
from scipy.optimize import linprog

import osid
from osid import stability as st

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
G = 9.81


def random_polygons(n, seed=7):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        pts = rng.uniform([-0.3, -0.2], [0.3, 0.2], size=(rng.integers(3, 12), 2))
        try:
            verts = st.support_polygon(pts.tolist())
        except osid.OsidError:
            continue
        v = np.array(verts)
        area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
        if area > 1e-3:
            out.append(pts.tolist())
    return out


def scipy_centre(points):
    v = np.array(st.support_polygon(points))
    e = np.roll(v, -1, axis=0) - v
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]  # inward (CCW)
    # max r  s.t.  n·p - r >= n·v   <=>   -n·p + r <= -n·v
    res = linprog([0, 0, -1], A_ub=np.hstack([-n, np.ones((len(v), 1))]), b_ub=-(n * v).sum(1), bounds=[(None, None)] * 3, method="highs")
    assert res.status == 0
    return res.x[:2], res.x[2]


def test_chebyshev_centre_against_scipy_and_a_grid_and_the_gradient_method():
    for pts in random_polygons(20):
        c = st.chebyshev_centre(pts)
        p_ref, r_ref = scipy_centre(pts)
        assert c["margin"] == pytest.approx(r_ref, abs=1e-8)
        assert st.margin(pts, c["point"]) == pytest.approx(c["margin"], abs=1e-12)
        xs, ys = np.meshgrid(np.arange(-0.3, 0.3, 0.005), np.arange(-0.2, 0.2, 0.005))
        best = max(st.margin(pts, [x, y]) for x, y in zip(xs.ravel()[::7], ys.ravel()[::7]))
        assert best <= c["margin"] + 1e-12
        g = st.gradient_balance_point(pts)
        assert c["margin"] * 0.99 <= g["margin"] <= c["margin"] + 1e-12


def test_mstop_bounds_match_the_closed_forms():
    x0, z0 = 0.13, 0.8
    r = math.hypot(x0, z0)
    assert st.critical_speed(x0, z0) == pytest.approx(math.sqrt(2 * G * (r - z0)), rel=1e-14)
    v = 0.3
    zf = z0 + v * v / (2 * G)
    assert st.tip_angle(v, x0, z0) == pytest.approx(math.atan2(zf, math.sqrt(r * r - zf * zf)), rel=1e-12)
    assert st.tip_angle(1.01 * st.critical_speed(x0, z0), x0, z0) is None
    th = st.tip_angle(v, x0, z0)
    assert st.rear_lift(v, x0, z0, 0.6) == pytest.approx(0.6 * math.sin(th - math.atan2(z0, x0)), rel=1e-12)
    assert st.acceleration_limit(x0, z0) == pytest.approx(G * x0 / z0, rel=1e-15)
    square = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]]
    assert st.speed_limit(square, [0.0, 0.0], z0, [1.0, 0.0]) == pytest.approx(st.critical_speed(0.1, z0), rel=1e-14)
    assert st.turn_rate_limit(square, [0.0, 0.0], z0, [0.0, 0.0]) == math.inf


def test_mobility_of_hrp2c_standing_against_numpy_rank():
    model = osid.Model.from_urdf(os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), free_flyer=True)
    rng = np.random.default_rng(3)
    q = osid.neutral(model)
    q[7:] = rng.uniform(-0.3, 0.3, model.nq - 7)
    m = st.posture_mobility(model, q, welds=["r_sole", "l_sole"], points=["r_gripper"])
    data = model.create_data()
    osid.forward_kinematics(model, data, q)
    jc = np.vstack([osid.frame_jacobian(model, data, f, "local") for f in ("r_sole", "l_sole")]
                   + [osid.frame_jacobian(model, data, "r_gripper", "local")[:3]])
    assert m["grubler"] == 36 - 15 == 21
    assert m["instantaneous"] == model.nv - np.linalg.matrix_rank(jc) == 21
    assert st.grubler(18, [1] * 20) == 2  # CHIMP on its four tracks


def test_torso_descent_finds_a_feasible_pose():
    attach = [[0.3, 0.2, 0.0], [0.3, -0.2, 0.0], [-0.3, 0.15, 0.0], [-0.3, -0.15, 0.0]]
    lengths = [0.35, 0.35, 0.4, 0.4]
    targets = [[a[0], a[1], 0.5 - l] for a, l in zip(attach, lengths)]  # limbs straight down from z = 0.5
    s = st.solve_torso(attach, targets, lengths, [0.0, 0.0, 0.4], [0.0, 0.0, 1.0], [0.0, 0.05, 0.02, 0.0])
    assert s["residual"] < 1e-5
    assert s["x"][0] == pytest.approx(0.1, abs=1e-3)  # rose to 0.5 m


@pytest.mark.parametrize("call, message", [
    (lambda: st.chebyshev_centre([[0, 0], [1, 0]]), "at least 3"),
    (lambda: st.chebyshev_centre([[0, 0], [1, 1], [2, 2]]), "collinear"),
    (lambda: st.margin([[0, 0], [1, 0], [0, 1]], [math.nan, 0]), "non-finite"),
    (lambda: st.critical_speed(0.1, -1.0), "must be positive"),
    (lambda: st.gradient_balance_point([[0, 0], [1, 0], [0, 1]], alpha=0.0), "alpha > 0"),
])
def test_bad_input_raises(call, message):
    with pytest.raises(osid.OsidError, match=message):
        call()


def test_unknown_frame_raises():
    model = osid.Model.from_urdf(os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), free_flyer=True)
    with pytest.raises(osid.OsidError, match="unknown frame"):
        st.posture_mobility(model, osid.neutral(model), welds=["no_such_frame"])


def test_the_python_example_on_the_standing_posture():
    import importlib.util

    spec = importlib.util.spec_from_file_location("stability_example", os.path.join(ROOT, "py", "examples", "stability.py"))
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    r = ex.posture("standing")
    assert (r["points"], r["bodies"]) == (8, 2)
    assert r["mobility"]["grubler"] == r["mobility"]["instantaneous"] == 24
    assert 0.0 < r["margin"] <= r["lp"]["margin"] + 1e-12
    assert r["gradient"]["margin"] <= r["lp"]["margin"] + 1e-12
    assert 0.3 < r["forward"] < 0.6 and 0.3 < r["backward"] < 0.6
