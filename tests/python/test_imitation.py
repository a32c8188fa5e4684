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


def test_the_scalogram_matches_pywavelets():
    """Oracle: PyWavelets' ``cwt(x, scales, "gaus4")``, an independent implementation: it
    integrates the wavelet sampled on 1024 points, convolves and differentiates, which places
    its coefficient ``b`` half a sample earlier, at ``b − ½``; ours there is the mean of
    ``W(b − 1)`` and ``W(b)``. Away from the cone of influence they agree to 4 % of the row's
    largest at scale 4 (PyWavelets' integration is coarse there), 1 % at 8 and 12, 0.2 % at 20
    and 35 (measured 3.3 %, 0.77 %, 0.50 %, 0.15 %, 0.12 %)."""
    import pywt

    fs = 100.0
    t = np.arange(800) / fs
    rng = np.random.default_rng(5)
    x = np.sin(2 * np.pi * 1.3 * t) + 0.4 * np.sin(2 * np.pi * 4.0 * t + 0.3) * (t > 3) + 0.05 * rng.normal(size=t.size)
    scales = [4.0, 8.0, 12.0, 20.0, 35.0]
    ours = imitation.scalogram(x, fs, scales)
    theirs, freqs = pywt.cwt(x, scales, "gaus4", sampling_period=1 / fs)
    for k, (a, tol) in enumerate(zip(scales, [4e-2, 1e-2, 1e-2, 2e-3, 2e-3])):
        c = ours["cone"][k]
        row = ours["coefficients"][k]
        half_earlier = 0.5 * (row[c - 1:-c - 1] + row[c:-c])
        v = theirs[k][c:-c]
        err = np.abs(half_earlier - v).max() / np.abs(v).max()
        assert err < tol, (a, err)
    # pywt's frequency is fs·0.5/a (its centre frequency); ours the sine peaking at a: 3/(2π)/0.5.
    np.testing.assert_allclose(np.array(ours["frequency"]) / freqs, 3 / (2 * np.pi) / 0.5, rtol=1e-12)
    assert pywt.central_frequency("gaus4") == pytest.approx(0.5)


def test_lost_oscillations_from_python():
    fs = 100.0
    t = np.arange(600) / fs
    burst = np.sin(2 * np.pi * 3.0 * t) * ((t >= 2) & (t < 3))
    lost = imitation.lost_oscillations(0.05 * burst, 0.015 * burst, fs)
    assert len(lost) == 1 and 1.8 < lost[0]["start"] < 2.2 and abs(lost[0]["kept"] - 0.3) < 0.03, lost
    assert imitation.lost_oscillations(0.05 * burst, 0.05 * burst, fs) == []
    with pytest.raises(osid.OsidError, match="samples"):
        imitation.lost_oscillations(burst, burst[:-1], fs)
    with pytest.raises(osid.OsidError, match="finite"):
        imitation.scalogram(np.array([0.0, np.nan]), fs, [3.0])


def test_the_step_detection_gives_the_walk_s_footprints_and_timing():
    """osid.imitation.steps on 08_07 (4 steps in 2.5 s, crates/mocap/tests/cmu.rs): per foot the
    phases in time order covering the clip; two steps each, the footprints moving forward; a
    missing file raises osid.OsidError."""
    p = imitation.steps("08_07.bvh")
    for foot in ("left", "right"):
        phases = p[foot]
        assert phases[0]["start"] == 0.0 and abs(phases[-1]["end"] - 302 / 120) < 0.02
        assert all(a["end"] == b["start"] and a["stepping"] != b["stepping"] for a, b in zip(phases, phases[1:]))
        assert sum(x["stepping"] for x in phases) == 2
        prints = [x["position"][0] for x in phases if not x["stepping"]]
        assert all(b > a + 0.5 for a, b in zip(prints, prints[1:])), prints
    with pytest.raises(osid.OsidError):
        imitation.steps("nope.bvh")
