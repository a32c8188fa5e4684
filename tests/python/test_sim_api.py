"""The simulator from Python: scene, torques / PD rollout in Rust with progress, contacts,
ankle wrenches, and bad input raising OsidError."""
import os

import numpy as np
import pytest

import osid
from conftest import ROOT

URDF = os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf")


def standing():
    model = osid.Model.from_urdf(URDF, free_flyer=True, package_dirs=[os.path.join(ROOT, "robots")])
    q = osid.neutral(model)
    q[2] = 0.705
    return model, q


def test_standing_pd_rollout_weight_on_the_feet():
    model, q = standing()
    na = model.nv - 6
    # The simulator's implicit joint servo (stable for the light wrist bodies at 1 ms) around the
    # initial posture, plus gravity compensation as feed-forward, in the rollout.
    sim = osid.Simulator(model, "flat", dt=1e-3, mode="pd", kp=[3000.0] * na, kd=[30.0] * na)
    sim.set_state(q, np.zeros(model.nv))
    sim.set_pd_target(q, np.zeros(model.nv))
    calls = []
    n = sim.rollout(2000, gravity_compensation=True, progress=lambda k, tot, t: calls.append((k, tot, t)))
    assert n == 2000 and abs(sim.time - 2.0) < 1e-9
    assert 90 <= len(calls) <= 101 and calls[-1][0] == 2000
    assert sim.q[2] > 0.68
    cs = sim.contacts()
    fz = sum(c["normal_force"] for c in cs)
    mg = 58.0 * 9.81
    mass = sum(model.inertia(i)[0] for i in range(1, model.njoints))
    assert abs(fz - mass * 9.81) / (mass * 9.81) < 0.005, (fz, mg)
    bodies = {c["body"] for c in cs}
    assert any("LLEG" in b for b in bodies) and any("RLEG" in b for b in bodies), bodies
    assert all(sim.touching_corners(["r_sole_fl", "r_sole_fr", "r_sole_bl", "r_sole_br"]))
    f, m = sim.ankle_wrench("r_ankle")
    assert f.shape == (3,) and m.shape == (3,)


def test_step_with_torques_and_bad_input():
    model, q = standing()
    sim = osid.Simulator(model)
    sim.set_state(q, np.zeros(model.nv))
    sim.step(np.zeros(sim.n_actuated))
    with pytest.raises(osid.OsidError, match="length"):
        sim.step(np.zeros(3))
    with pytest.raises(osid.OsidError, match="non-finite"):
        sim.step(np.full(sim.n_actuated, np.nan))
    with pytest.raises(osid.OsidError):
        osid.Simulator(model, "/nonexistent/scene.toml")
    with pytest.raises(osid.OsidError, match="mode"):
        osid.Simulator(model, mode="position")


def test_scene_file_and_free_fall():
    model, q = standing()
    q[2] = 1.0  # 30 cm above the floor
    sim = osid.Simulator(model, os.path.join(ROOT, "crates", "sim", "scenes", "flat.toml"))
    sim.set_state(q, np.zeros(model.nv))
    sim.rollout(100)  # zero torque: 0.1 s of free fall (4.9 cm), no contact yet
    assert sim.contacts() == []
    assert abs(sim.q[2] - (1.0 - 0.5 * 9.81 * 0.1**2)) < 2e-3
