"""Pushes ([[pushes]]) and model errors ([sim] mass_scale, inertia_scale) from Python: the
scenario's pushes reach every plant (native and rapier in Rust; MuJoCo through
``Session.external_forces`` and ``data.xfrc_applied``), a push is a ``push`` event in the MCAP
log, and bad input raises OsidError naming the line.

Oracle for MuJoCo: a limp hrp2c in free fall pushed with an impulse I on its base gains linear
momentum I + m g T (T the time stepped), measured as m times the velocity of the CoM
(``subtree_linvel`` of the root), with MuJoCo's RK4 integrator to 1e-4 relative."""
import os

import numpy as np
import pytest

import osid
from osid import capture

import mujoco  # noqa: E402  (requirements-test.txt pins it: no skip)
from osid.mujoco import MujocoPlant  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PUSH_STAND = os.path.join(ROOT, "scenarios", "push_stand.toml")
HRP2C = os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf")


def push_stand(impulse_x=5.0, extra_sim=""):
    text = open(PUSH_STAND).read().replace("impulse = [5.0, 0.0, 0.0]", f"impulse = [{impulse_x}, 0.0, 0.0]")
    text = text.replace('mode = "torque"', f'mode = "torque"\n{extra_sim}')
    return text.replace("../robots/", os.path.join(ROOT, "robots") + "/").replace("../crates/", os.path.join(ROOT, "crates") + "/")


def free_plant(mass_scale=1.0, integrator="rk4"):
    plant = {"urdf": HRP2C, "package_dirs": [os.path.join(ROOT, "robots")], "free_flyer": True, "armature": 0.0,
             "dt": 1e-3, "substeps": 1, "duration": 1.0, "scene": {"name": "empty", "objects": []},
             "mass_scale": mass_scale, "inertia_scale": 1.0}
    model = osid.Model.from_urdf(HRP2C, free_flyer=True, package_dirs=[os.path.join(ROOT, "robots")])
    q0 = osid.neutral(model)
    q0[2] = 2.0
    return MujocoPlant(plant, q0, osid.mujoco.MujocoOptions(integrator=integrator)), model


def linear_momentum(p):
    mujoco.mj_forward(p.model, p.data)
    mujoco.mj_subtreeVel(p.model, p.data)
    return p.model.body_subtreemass[1] * p.data.subtree_linvel[1]


@pytest.mark.parametrize("point", [[0.0, 0.0, 0.0], [0.05, -0.1, 0.2]])
def test_mujoco_push_changes_linear_momentum_by_the_impulse(point):
    p, model = free_plant()
    impulse, duration, n = np.array([15.0, -4.0, 6.0]), 0.1, 100
    h0 = linear_momentum(p)
    tau = np.zeros(model.nv - 6)
    p.set_external_forces([{"joint": 1, "point": point, "force": impulse / duration}])
    for _ in range(n):
        p.step(tau)
    p.set_external_forces([])
    for _ in range(n):
        p.step(tau)
    m = p.model.body_subtreemass[1]
    gravity = m * np.array([0.0, 0.0, -9.81]) * 2 * n * 1e-3
    err = np.linalg.norm(linear_momentum(p) - h0 - gravity - impulse)
    # RK4: measured 4e-6 N·s at the base origin, 2.4e-4 N·s off it (the robot spins faster);
    # MuJoCo's Euler and implicitfast, first order, 0.05 N·s (0.3 %) as osid-sim's semi-implicit
    # Euler (0.6 %).
    assert err < 1e-4 * np.linalg.norm(impulse), (linear_momentum(p) - h0 - gravity, impulse)


def test_mujoco_mass_scale_scales_the_plant():
    p1, _ = free_plant(1.0)
    p2, _ = free_plant(1.1)
    assert mujoco.mj_getTotalmass(p2.model) == pytest.approx(1.1 * mujoco.mj_getTotalmass(p1.model), rel=1e-12)
    assert p2.model.body_subtreemass[1] == pytest.approx(1.1 * p1.model.body_subtreemass[1], rel=1e-12)


def test_plant_spec_carries_the_model_errors():
    s = osid.Session(push_stand(extra_sim="mass_scale = 1.1\ninertia_scale = 0.9"))
    spec = s.plant_spec()
    assert spec["mass_scale"] == 1.1 and spec["inertia_scale"] == 0.9


def test_external_plant_exposes_the_push_on_its_ticks():
    s = osid.Session(push_stand(), backend="external", duration=0.7)
    active = []
    q, v = s.q, np.zeros(len(s.v))
    while True:
        s.push_state(s.time, q, v)
        if not s.step():
            break
        active.append(len(s.external_forces) > 0)
        if len(active) == 501:
            (f,) = s.external_forces
            assert f["joint"] == 1 and f["body"] == "BODY"
            np.testing.assert_allclose(f["force"], [50.0, 0.0, 0.0])
            np.testing.assert_allclose(f["point"], [0.0, 0.0, 0.0])
    ticks = np.flatnonzero(active)
    assert ticks[0] == 500 and ticks[-1] == 599 and len(ticks) == 100


def test_a_push_is_logged_as_an_event(tmp_path):
    out = tmp_path / "push.mcap"
    res = osid.run_scenario(push_stand(), duration=0.8, out=str(out), progress=False)
    assert res["passed"], res["report"]
    events = [e for e in capture.Log(out).events() if e["kind"] == "push"]
    assert len(events) == 1 and events[0]["name"] == "BODY" and events[0]["t"] == pytest.approx(0.5)


@pytest.mark.parametrize("backend", ["native", "mujoco"])
def test_the_standing_stack_falls_under_a_large_push(backend):
    res = osid.run_scenario(push_stand(60.0), backend=backend, progress=False)
    # It falls (the base below the check's height) or, in MuJoCo, leaves the ground feet first
    # and the run ends on a diverging motion (measured: base 0.72 m, 113 rad/s at 0.71 s).
    assert not res["passed"]
    fall = next(c for c in res["checks"] if c["name"] == "did not fall")
    assert not fall["passed"] or "diverged" in res["failure"], res["report"]


def test_the_standing_stack_recovers_a_small_push_in_mujoco():
    res = osid.run_scenario(push_stand(5.0), backend="mujoco", progress=False)
    assert res["passed"], res["report"]


@pytest.mark.parametrize("field, bad, what", [
    ("body", '"BODDY"', "unknown frame `BODDY`"),
    ("duration", "0.0", "duration must be a positive number"),
    ("impulse", "[nan, 0.0, 0.0]", "impulse must be finite"),
    ("at", "7.0", "out of range"),
])
def test_bad_pushes_raise_naming_the_line(field, bad, what):
    text = push_stand()
    lines = text.splitlines()
    k = max(i for i, l in enumerate(lines) if l.startswith(f"{field} ="))  # the push's, last
    lines[k] = f"{field} = {bad}"
    with pytest.raises(osid.OsidError, match=f":{k + 1}: .*{what.replace('`', '.')}"):
        osid.Session("\n".join(lines))


def test_bad_model_errors_and_kinematic_pushes_raise():
    with pytest.raises(osid.OsidError, match="mass_scale must be finite and > 0"):
        osid.Session(push_stand(extra_sim="mass_scale = -1.0"))
    with pytest.raises(osid.OsidError, match="cannot be pushed"):
        osid.Session(push_stand(), mode="kinematic")
