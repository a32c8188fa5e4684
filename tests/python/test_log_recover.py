"""A run killed with SIGKILL leaves a log that mcap's seeking reader cannot index; `python -m osid
recover` writes a complete copy that it opens, with every message the cut file held."""
import os
import signal
import subprocess
import sys
import time

import pytest

from mcap.reader import make_reader

import osid
from osid import capture

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _count_seeking(path):
    with open(path, "rb") as f:
        r = make_reader(f)
        summary = r.get_summary()
        n = sum(1 for _ in r.iter_messages())
    return summary, n


def _kill_mid_run(path):
    cmd = [sys.executable, "-m", "osid", "run", os.path.join(ROOT, "scenarios", "armchair.toml"), "--out", str(path), "--quiet"]
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    # The writer flushes once per simulated second: wait for about three.
    while time.monotonic() < deadline and p.poll() is None:
        if path.exists() and path.stat().st_size > 3_000_000:
            break
        time.sleep(0.05)
    assert p.poll() is None, "the run ended before it could be killed"
    p.send_signal(signal.SIGKILL)
    p.wait()


def test_killed_run_is_reindexed(tmp_path):
    cut, fixed = tmp_path / "cut.mcap", tmp_path / "fixed.mcap"
    _kill_mid_run(cut)
    log = capture.Log(cut)
    assert log.truncated
    with open(cut, "rb") as f:
        # The seeking reader looks for the footer at the end: it finds none (or reads garbage).
        try:
            summary = make_reader(f).get_summary()
        except Exception:
            summary = None
        assert summary is None, "a killed run has no summary"
    held = sum(n for (_, _, _, n) in log.topics())

    r = subprocess.run([sys.executable, "-m", "osid", "recover", str(cut), str(fixed)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "was cut" in r.stdout
    summary, n = _count_seeking(fixed)
    assert summary is not None and summary.statistics.message_count == held
    assert n == held and n > 1000
    assert len(summary.chunk_indexes) >= 3
    again = capture.Log(fixed)
    assert not again.truncated
    t, fz = again.series("/contacts", "controller.left_foot.fz")
    t_cut, fz_cut = log.series("/contacts", "controller.left_foot.fz")
    assert list(t) == list(t_cut) and list(fz) == list(fz_cut) and t[-1] >= 2.0


def test_recover_bad_input(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not a log")
    with pytest.raises(osid.OsidError, match="not an MCAP file"):
        capture.recover(bad, tmp_path / "out.mcap")
    with pytest.raises(osid.OsidError):
        capture.recover(tmp_path / "missing.mcap", tmp_path / "out.mcap")
