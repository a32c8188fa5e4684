"""A session driven from Python with backend="external": the test steps an osid.Simulator
itself, pushes its state and sensed contacts into the session each tick and applies the torques
the session commands. The run is the native session's, tick for tick and bit for bit."""
import os

import numpy as np
import pytest

import osid

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REACH = os.path.join(ROOT, "scenarios", "reach.toml")
SCENE = os.path.join(ROOT, "crates", "sim", "scenes", "flat.toml")
DURATION = 0.4


def native_run():
    s = osid.Session(REACH, duration=DURATION)
    ticks = []
    while s.step():
        ticks.append((s.q.copy(), s.v.copy()))
    return ticks, s.finish()


def external_run(model):
    s = osid.Session(REACH, duration=DURATION, backend="external")
    sim = osid.Simulator(model, SCENE, dt=1e-3)
    sim.set_state(s.q, np.zeros(model.nv))
    ticks, taus = [], []
    while True:
        s.push_state(sim.time, sim.q, sim.v)
        s.push_contacts(sim.contacts())
        if not s.step():
            break
        ticks.append((s.q.copy(), s.v.copy()))
        tau, qdd = s.command
        assert qdd.shape == (model.nv,)
        taus.append(tau.copy())
        sim.step(tau)
    return ticks, taus, s.finish()


def test_an_external_plant_reproduces_the_native_run(hrp2c):
    native, ns = native_run()
    external, taus, es = external_run(hrp2c)
    assert len(native) == len(external) == round(DURATION / 1e-3)
    for k, ((qa, va), (qb, vb)) in enumerate(zip(native, external)):
        assert np.array_equal(qa, qb) and np.array_equal(va, vb), f"tick {k}"
    assert ns["passed"] == es["passed"] and ns["checks"] == es["checks"]
    assert np.abs(taus[-1]).max() > 1.0  # the robot is held up by the commanded torques


def test_external_plant_errors():
    s = osid.Session(REACH, duration=DURATION, backend="external")
    with pytest.raises(osid.OsidError, match="state of size"):
        s.push_state(0.0, np.zeros(3), np.zeros(2))
    with pytest.raises(osid.OsidError, match="non-finite"):
        s.push_state(0.0, np.full(len(s.q), np.nan), np.zeros(len(s.v)))
    with pytest.raises(osid.OsidError, match="unknown body `nowhere`"):
        s.push_contacts([{"body": "nowhere", "point": [0, 0, 0], "normal": [0, 0, 1], "force": [0, 0, 1]}])
    with pytest.raises(osid.OsidError, match="needs `force`"):
        s.push_contacts([{"joint": 1, "point": [0, 0, 0], "normal": [0, 0, 1]}])
    with pytest.raises(osid.OsidError, match="`gap` must be finite"):
        s.push_contacts([{"joint": 1, "point": [0, 0, 0], "normal": [0, 0, 1], "force": [0, 0, 1], "gap": float("nan")}])
    with pytest.raises(osid.OsidError, match="`gap` must be a number"):
        s.push_contacts([{"joint": 1, "point": [0, 0, 0], "normal": [0, 0, 1], "force": [0, 0, 1], "gap": "near"}])
    native = osid.Session(REACH, duration=DURATION)
    with pytest.raises(osid.OsidError, match="no external plant"):
        native.push_state(0.0, native.q, native.v)
