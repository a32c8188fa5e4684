"""The geometric retargeting (thesis §4.2) from Python: CMU 02_05 onto hrp2c gives one
configuration per frame within the joint bounds and the per-body errors the Rust test bounds
(crates/imitation/tests/cmu.rs); bad input raises osid.OsidError."""
from __future__ import annotations

import os

import numpy as np
import pytest

import osid
from osid import imitation

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def hrp2c() -> osid.Model:
    return osid.Model.from_urdf(os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), free_flyer=True,
                                package_dirs=[os.path.join(ROOT, "robots")])


def test_02_05_is_retargeted_within_bounds_and_errors():
    model = hrp2c()
    r = imitation.retarget(model, "02_05.bvh", first=1, end=601, stride=4)
    assert r["frames"] == list(range(1, 601, 4))
    q = np.array(r["q"])
    assert q.shape == (150, model.nq)
    np.testing.assert_allclose(np.linalg.norm(q[:, 3:7], axis=1), 1.0, atol=1e-9)
    lo, hi = np.array(model.lower_position_limit), np.array(model.upper_position_limit)
    assert np.all(q[:, 7:] >= lo[7:]) and np.all(q[:, 7:] <= hi[7:])
    bodies = {b["node"]: b for b in r["bodies"]}
    assert bodies["Hips"]["position_rms"] is None and bodies["Hips"]["angle_rms"] < 0.3
    for hand in ("LeftHand", "RightHand"):
        assert bodies[hand]["position_rms"] < 0.07 and bodies[hand]["angle_rms"] is None
    assert 0.7 < r["scale"] < 1.0


def test_the_example_prints_the_table(capsys):
    import importlib.util
    spec = importlib.util.spec_from_file_location("example_retarget", os.path.join(ROOT, "py", "examples", "retarget.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    r = mod.main("08_07.bvh", 8)
    assert len(r["q"]) == 38
    assert "RightHand" in capsys.readouterr().out


def test_bad_input_raises():
    model = hrp2c()
    with pytest.raises(osid.OsidError, match="nope"):
        imitation.retarget(model, "nope.bvh")
    with pytest.raises(osid.OsidError, match="empty"):
        imitation.retarget(model, "08_07.bvh", first=500)
    with pytest.raises(osid.OsidError, match="l_foot"):
        imitation.retarget(model, "08_07.bvh", sole="l_foot")
    assert str(imitation.mocap_dir())
