"""Capture-point stepping (§4.5.2) from Python: `scenarios/cp_reach_step.toml` through
`osid.Session` — the step report in the summary (`finish()`), and the Fig. 4.41 analogue drawn
from the run's log by `osid.plot` (`stepping.svg`)."""
from __future__ import annotations

import json
from pathlib import Path

import osid

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = str(ROOT / "scenarios" / "cp_reach_step.toml")


def test_the_capture_point_step_reaches_the_ball_and_draws_its_figure(tmp_path):
    from osid import capture, plot

    out = str(tmp_path / "step.mcap")
    s = osid.Session(SCENARIO, out=out, keep_history=False)
    s.advance()
    res = s.finish()
    assert res["passed"], res["report"]
    assert res["final_task_error"]["hand"] < 0.02, res["report"]
    st = res["stepping"]
    assert st["foot"] == "right_foot"
    assert st["t_cp_exit"] <= st["t_lift"] < st["t_stage2"] < st["t_land"], st
    assert st["t_com_exit"] is None or st["t_lift"] < st["t_com_exit"], st
    assert st["cp_margin_at_land"] >= 0.0 and st["t_cp_inside_new"] == st["t_land"], st
    # the log: the polygons and the step's events, and the figure
    log = capture.Log(out)
    events = {e["name"]: e for e in log.events() if e["kind"] == "phase"}
    polys = json.loads(events["stepping polygons"]["detail"])
    assert len(polys["real"]) >= 4 and len(polys["extended"]) >= 4
    assert abs(events["step lift-off"]["t"] - st["t_lift"]) < 1e-9
    touchdown = json.loads(events["step touchdown"]["detail"])
    assert len(touchdown["support"]) >= 4
    written = plot.render(log, str(tmp_path / "plots"), only=["stepping"])
    assert set(written) == {"stepping"} and Path(written["stepping"]).stat().st_size > 10_000
    svg = Path(written["stepping"]).read_text(encoding="utf-8")
    assert "capture-point stepping" in svg and "extended polygon" in svg and "<polyline" in svg
