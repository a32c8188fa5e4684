"""Smoke test of an installed osid wheel, run by scripts/wheel-smoke in a fresh venv (not by
pytest): `python smoke_installed.py REPO_ROOT`. Loads hrp2c, solves one controller tick, runs
the reach scenario for 0.3 s with a log, reads the log back."""
import os
import sys
import tempfile

root = sys.argv[1]
import osid  # noqa: E402

assert not osid.__file__.startswith(root), f"osid imported from the source tree: {osid.__file__}"
model = osid.Model.from_urdf(os.path.join(root, "robots", "hrp2c", "hrp2c.urdf"))
assert (model.nq, model.nv) == (37, 36), (model.nq, model.nv)

scenario = os.path.join(root, "scenarios", "reach.toml")
with tempfile.TemporaryDirectory() as d:
    out = os.path.join(d, "run.mcap")
    s = osid.Session(scenario, out=out, duration=0.3, base_dir=root)
    assert s.step()  # one controller tick, solved, applied to the plant
    s.advance()
    res = s.finish()
    assert res["ticks"] >= 299, res["report"]
    log = osid.capture.Log(out)
    assert not log.truncated
    t, fz = log.series("/contacts", "controller.left_foot.fz")
    assert len(t) == res["ticks"] and 100.0 < fz[-1] < 400.0, (len(t), fz[-1])  # about half of m·g
print(f"smoke: osid {osid.__version__ if hasattr(osid, '__version__') else ''} from {os.path.dirname(osid.__file__)}: ok")
