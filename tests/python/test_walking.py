"""The walking pattern generator from Python (issue 17: "the WPG alone, state and reference in,
plan out"): `osid.Walker`, and the walking part of a scenario run's summary."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import osid

ROOT = Path(__file__).resolve().parents[2]
DT = 0.001
LEFT, RIGHT = (0.0, 0.1, 0.0), (0.0, -0.1, 0.0)


def sole_corners(foot, length, width):
    """The corners of a sole rectangle (x, y, yaw centre) in the world, counter-clockwise."""
    x, y, yaw = foot
    c, s = math.cos(yaw), math.sin(yaw)
    local = [(length / 2, width / 2), (-length / 2, width / 2), (-length / 2, -width / 2), (length / 2, -width / 2)]
    return [(x + c * a - s * b, y + s * a + c * b) for a, b in local]


def hull(points):
    """Convex hull, counter-clockwise (monotone chain)."""
    pts = sorted(set(points))

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and (out[-1][0] - out[-2][0]) * (p[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0]) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return half(pts) + half(reversed(pts))


def margin_inside(p, poly):
    """The smallest signed distance of `p` to the edges of a counter-clockwise polygon
    (positive inside)."""
    d = math.inf
    for a, b in zip(poly, poly[1:] + poly[:1]):
        ex, ey = b[0] - a[0], b[1] - a[1]
        d = min(d, (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / math.hypot(ex, ey))
    return d


def support(ref, params):
    """The support polygon of a reference: the stance sole in single support, the hull of both
    soles otherwise."""
    length, width = params["foot_length"], params["foot_width"]
    if ref["phase"] == "single":
        return hull(sole_corners(ref[ref["stance"]], length, width))
    return hull(sole_corners(ref["left"], length, width) + sole_corners(ref["right"], length, width))


@pytest.fixture(scope="module")
def walk():
    """The walker alone at 0.2 m/s for 6 s, then a stop: every reference, the events, the
    plans seen in single support."""
    w = osid.Walker(left=LEFT, right=RIGHT, com=(0.0, 0.0))
    assert w.set_command(vx=0.2) is None
    refs, plans, events = [], [], []
    for _ in range(6000):
        refs.append(w.tick(DT))
        if refs[-1]["phase"] == "single":
            plans.append(w.plan)
        events += w.events()
    w.set_command()
    stop = []
    for _ in range(4000):
        stop.append(w.tick(DT))
        events += w.events()
    return w, refs, plans, events, stop


def test_footsteps_alternate_and_the_walker_stops(walk):
    w, refs, _, events, stop = walk
    lands = [e for e in events if e["kind"] == "land"]
    assert len(lands) >= 6
    assert all(a["side"] != b["side"] for a, b in zip(lands, lands[1:]))
    assert all(e["at"] is not None and len(e["at"]) == 3 for e in lands)
    lifts = [e for e in events if e["kind"] == "lift"]
    assert [e["side"] for e in lifts[: len(lands)]] == [e["side"] for e in lands[: len(lifts)]]
    assert events[-1]["kind"] == "stopped" and events[-1]["side"] is None
    assert stop[-1]["phase"] == "standing" and stop[-1]["stance"] is None and stop[-1]["swing"] is None
    assert w.reference == stop[-1]
    assert w.plan["footsteps"] == []


def test_com_tracks_the_command(walk):
    _, refs, _, _, _ = walk
    x3, x6 = refs[2999]["com"][0], refs[-1]["com"][0]
    assert refs[-1]["t"] == pytest.approx(6.0)
    v = (x6 - x3) / 3.0
    assert abs(v - 0.2) < 0.1 * 0.2, v


def test_zmp_inside_the_support_at_every_tick(walk):
    """The MPC constrains the ZMP at its sampling instants (Appendix B): there it keeps the
    margin (1e-9); between them the ZMP (cubic in time under the constant jerk) may come
    closer to the edge, never out of the sole."""
    w, refs, _, _, stop = walk
    params = w.params
    period = params["mpc_period"]
    margins = [(margin_inside(r["zmp"], support(r, params)), r["t"]) for r in refs + stop]
    assert min(m for m, _ in margins) >= 0.0, min(margins)
    at_samples = [m for m, t in margins if abs(t / period - round(t / period)) < 1e-6]
    assert len(at_samples) >= 95
    assert min(at_samples) >= params["zmp_margin"] - 1e-9
    single = [r for r in refs if r["phase"] == "single"]
    assert single and all(r["swing"]["side"] != r["stance"] for r in single)


def test_plan_while_walking(walk):
    w, _, plans, _, _ = walk
    n = w.params["horizon"]
    assert plans
    for p in plans:
        assert len(p["footsteps"]) >= 2
        assert p["zmp"].shape == (n, 2) and p["com"].shape == (n, 2)
        assert p["iterations"] >= 0 and p["solve_us"] >= 0.0
        side, x, y, yaw = p["footsteps"][0]
        assert side in ("left", "right") and all(math.isfinite(v) for v in (x, y, yaw))


def test_a_clipped_command_returns_the_clip():
    w = osid.Walker(LEFT, RIGHT)
    clip = w.set_command(vx=2.0, wz=0.1)
    p = w.params
    stride = p["single_support"] + p["double_support"]
    assert clip["requested"] == {"vx": 2.0, "vy": 0.0, "wz": 0.1}
    # clipped to 90 % of the step limit per stride (the walker's translation margin: at 100 %
    # the open-loop walk diverges)
    assert clip["applied"]["vx"] == pytest.approx(0.9 * p["step_max_forward"] / stride)
    assert clip["applied"]["wz"] == 0.1


def test_params_defaults_and_overrides():
    w = osid.Walker(LEFT, RIGHT, com_height=0.7, horizon=20, weight_zmp=10.0)
    p = w.params
    assert p["com_height"] == 0.7 and p["horizon"] == 20 and p["weight_zmp"] == 10.0
    assert p["mpc_period"] == 0.1 and p["gravity"] == 9.81
    expected = {"com_height", "mpc_period", "horizon", "single_support", "double_support", "initial_double_support",
                "foot_length", "foot_width", "zmp_margin", "step_max_forward", "step_max_backward", "step_min_width",
                "step_max_width", "step_nominal_width", "step_max_yaw", "weight_jerk", "weight_velocity", "weight_zmp",
                "gravity"}
    assert set(p) == expected
    assert osid.Walker(LEFT, RIGHT, **p).params == p


def test_bad_input_raises_osid_error():
    with pytest.raises(osid.OsidError, match="step_lenght"):
        osid.Walker(LEFT, RIGHT, step_lenght=0.2)
    with pytest.raises(osid.OsidError, match="com_height"):
        osid.Walker(LEFT, RIGHT, com_height=float("nan"))
    with pytest.raises(osid.OsidError, match="single_support"):
        osid.Walker(LEFT, RIGHT, single_support=0.75)
    with pytest.raises(osid.OsidError, match="horizon"):
        osid.Walker(LEFT, RIGHT, horizon=2.5)
    with pytest.raises(osid.OsidError):
        osid.Walker((0.0, float("inf"), 0.0), RIGHT)
    with pytest.raises(osid.OsidError):
        osid.Walker(LEFT, RIGHT, com=(float("nan"), 0.0))
    with pytest.raises(osid.OsidError):
        osid.Walker(LEFT, (0.0, 0.0))
    w = osid.Walker(LEFT, RIGHT)
    with pytest.raises(osid.OsidError):
        w.set_command(vx=float("nan"))
    with pytest.raises(osid.OsidError):
        w.tick(float("nan"))
    with pytest.raises(osid.OsidError):
        w.tick(0.3)
    with pytest.raises(osid.OsidError):
        w.set_footprint("left", 0.0, float("nan"), 0.0)
    with pytest.raises(osid.OsidError, match="middle"):
        w.set_footprint("middle", 0.0, 0.0, 0.0)
    with pytest.raises(osid.OsidError):
        w.reset_com((0.0, 0.0), vel=(float("inf"), 0.0))
    assert isinstance(osid.OsidError("x"), ValueError)
    # The walker is still usable after the errors.
    assert w.tick(DT)["phase"] == "standing"


def test_set_footprint_and_reset_com():
    w = osid.Walker(LEFT, RIGHT)
    w.set_footprint("left", 0.01, 0.12, 0.05)
    assert w.reference["left"] == (0.01, 0.12, 0.05)
    w.reset_com((0.005, 0.0), vel=(0.01, 0.0))
    r = w.reference
    assert r["com"] == (0.005, 0.0) and r["com_vel"] == (0.01, 0.0)


def test_walk_scenario_summary_has_the_walking_report():
    res = osid.run_scenario(str(ROOT / "scenarios" / "walk.toml"), duration=4.0, progress=False)
    assert res["failure"] is None, res["report"]
    wk = res["walking"]
    assert wk["steps"] >= 3, res["report"]
    assert wk["flat"] + wk["two_points"] + wk["one_point"] == wk["steps"] == len(wk["landings"])
    assert wk["max_stance_slip"] < 0.01
    assert wk["stopped_at"] is None
    assert wk["zmp_inside_fraction"] is not None and wk["zmp_inside_fraction"] > 0.99
    d, t = wk["min_leg_distance"]
    assert d > 0.0 and 0.0 <= t <= 4.0
    assert [l["side"] for l in wk["landings"]][:2] == ["right", "left"]


def test_walk_log_has_the_plan_and_the_walking_figures(tmp_path):
    """The walking run's log carries /walking (the plan) and osid.plot draws its top view and
    the swing feet's heights against their planned profile."""
    from osid import capture, plot

    out = str(tmp_path / "walk.mcap")
    res = osid.run_scenario(str(ROOT / "scenarios" / "walk.toml"), duration=3.0, out=out, progress=False)
    assert res["failure"] is None, res["report"]
    log = capture.Log(out)
    walk = log.json("/walking")
    assert len(walk) == 3000
    phases = {m["phase"] for _, m in walk}
    assert {"double", "single"} <= phases
    swings = [m for _, m in walk if m["swing"] is not None]
    assert swings and all(len(m["swing_ref"]) == 3 for m in swings)
    # the swing sole follows its planned profile within 1 cm
    assert max(abs(m["swing"][2] - m["swing_ref"][2]) for m in swings) < 0.01
    written = plot.render(log, str(tmp_path / "plots"), only=["walking", "swing"])
    assert set(written) == {"walking", "swing"}
    top = open(written["walking"], encoding="utf-8").read()
    assert "walking: footprints, CoM and ZMP" in top and "CoM (planned)" in top and "footprints" in top


def test_a_seed_redraws_the_rough_scene():
    """`Session(seed=)` reseeds the scene's random generators: the stones another plant is
    built from (`plant_spec`) follow the seed; the file's own seed (1) is the default; a
    negative seed is a TypeError/OverflowError, not a silent wrap."""
    path = str(ROOT / "scenarios" / "walk_rough.toml")

    def stones(**kw):
        objs = osid.Session(path, keep_history=False, **kw).plant_spec()["scene"]["objects"]
        return [tuple(np.round(o["position"], 9)) for o in objs if o["name"].startswith("stone")]

    own, one, two = stones(), stones(seed=1), stones(seed=2)
    assert own == one and one != two and len(two) == 20
    assert stones(seed=2) == two
    with pytest.raises((OverflowError, TypeError)):
        osid.Session(path, seed=-1)
