"""Robustness sweeps (issue 19): the definition's validation, the runs' parameters, the same
table from the local process pool and from a local Ray with two workers, the results table and
the polar figure."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from osid import sweep

ROOT = Path(__file__).resolve().parents[2]
REACH = str(ROOT / "scenarios" / "reach.toml")
STAND = str(ROOT / "scenarios" / "push_stand.toml")


def small(**extra):
    d = {"scenarios": [REACH], "duration": 0.08, "seeds": 2, "grid": {"mu": [0.3, 0.7]}, "fixed": {"scene_seed": 3}}
    d.update(extra)
    return sweep.Sweep.from_dict(d)


@pytest.mark.parametrize("bad, message", [
    ({"grid": {"push_strength": [1.0]}}, "unknown sweep parameter 'push_strength'"),
    ({"grid": {"push_impulse": [-1.0]}}, "push_impulse = -1.0 is out of range"),
    ({"grid": {"mu": [0.0]}}, "mu = 0.0 is out of range"),
    ({"grid": {"mass_scale": [float("nan")]}}, "mass_scale = nan: a finite number"),
    ({"random": {"push_at": [0.6, 0.4]}}, "expected [lo, hi] with lo <= hi"),
    ({"grid": {"scenario": [1]}}, "scenario = 1: an index into scenarios"),
    ({"scenarios": ["nowhere.toml"]}, "scenario 'nowhere.toml' not found"),
    ({"scenarios": []}, "at least one scenario"),
    ({"seeds": 0}, "seeds = 0"),
    ({"duration": -1.0}, "duration = -1.0"),
    ({"pushes": {}}, "unknown sweep key(s) ['pushes']"),
    ({"grid": {"mu": [0.5]}, "fixed": {"mu": 0.6}}, "appears twice"),
])
def test_a_bad_definition_is_a_clear_error(bad, message):
    d = {"scenarios": [REACH], "grid": {"mu": [0.5]}}
    d.update(bad)
    with pytest.raises(sweep.SweepError) as e:
        sweep.Sweep.from_dict(d)
    assert message in str(e.value)


def test_runs_are_the_grid_product_times_seeds_with_draws_from_each_runs_seed():
    sw = sweep.Sweep.from_dict({"scenarios": [REACH], "seeds": 3, "grid": {"push_direction": [0, 90], "push_impulse": [5, 10]},
                                "random": {"push_at": [0.4, 0.6]}, "push": {"body": "BODY"}})
    rs = sweep.runs(sw)
    assert len(rs) == 2 * 2 * 3
    assert [r["run"] for r in rs] == list(range(12))
    assert {(r["push_direction"], r["push_impulse"]) for r in rs} == {(0, 5), (0, 10), (90, 5), (90, 10)}
    assert all(0.4 <= r["push_at"] <= 0.6 for r in rs)
    assert len({r["push_at"] for r in rs}) == 12
    assert sweep.runs(sw) == rs  # deterministic


def test_a_runs_scenario_carries_its_push_friction_and_model_errors():
    import tomllib

    sw = sweep.Sweep.from_dict({"scenarios": [REACH], "grid": {"push_direction": [90], "push_impulse": [12.0]},
                                "fixed": {"mu": 0.4, "mass_scale": 1.1, "push_height": 0.05},
                                "push": {"body": "BODY", "at": 0.5, "duration": 0.1}})
    spec = tomllib.loads(sweep.scenario_text(sw, sweep.runs(sw)[0]))
    (push,) = spec["pushes"]
    assert push["body"] == "BODY" and push["at"] == 0.5 and push["duration"] == 0.1
    assert push["impulse"][0] == pytest.approx(0.0, abs=1e-12)
    assert push["impulse"][1] == pytest.approx(12.0, rel=1e-15)
    assert push["point"] == [0.0, 0.0, 0.05]
    assert spec["scene"]["mu"] == 0.4 and spec["sim"]["mass_scale"] == 1.1
    # the rest of the scenario is the file's
    assert [t["name"] for t in spec["tasks"]] == ["joint_limits", "velocity_limits", "com", "posture"]


def test_a_runs_push_replaces_the_files_own():
    import tomllib

    step = str(ROOT / "scenarios" / "push_step.toml")
    sw = sweep.Sweep.from_dict({"scenarios": [step], "grid": {"push_direction": [180], "push_impulse": [20.0]},
                                "push": {"body": "BODY", "at": 0.5, "duration": 0.1}})
    spec = tomllib.loads(sweep.scenario_text(sw, sweep.runs(sw)[0]))
    (push,) = spec["pushes"]
    assert push["impulse"][0] == pytest.approx(-20.0, rel=1e-15)
    assert spec["stepping"]["trigger_margin"] == 0.03


def test_a_push_needs_a_body():
    sw = sweep.Sweep.from_dict({"scenarios": [REACH], "grid": {"push_impulse": [1.0]}})
    with pytest.raises(sweep.SweepError, match="needs the body"):
        sweep.scenario_text(sw, sweep.runs(sw)[0])


def pushes(**extra):
    d = {"scenarios": [STAND], "duration": 1.5, "seeds": 1, "push": {"body": "BODY", "at": 0.5, "duration": 0.1},
         "grid": {"push_direction": [0, 180], "push_impulse": [5, 60]}, "random": {"push_at": [0.45, 0.55]}}
    d.update(extra)
    return sweep.Sweep.from_dict(d)


def test_local_and_ray_give_the_same_table(tmp_path):
    import ray  # scripts/test installs it (requirements-test.txt)

    sw = pushes()
    local = sweep.run(sw, executor="local", workers=2, progress=False, out=str(tmp_path / "local.csv"))
    on_ray = sweep.run(sw, executor="ray", workers=2, progress=False, out=str(tmp_path / "ray.csv"))
    assert not ray.is_initialized()
    assert len(local) == 4
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]  # noqa: E731
    assert strip(local) == strip(on_ray)
    back = sweep.read_csv(str(tmp_path / "local.csv"))
    assert [(r["push_direction"], r["push_impulse"]) for r in back] == [(0, 5), (0, 60), (180, 5), (180, 60)]
    # the plant recovers from 5 N·s and falls from 60 N·s, in both directions
    assert [r["recovered"] for r in back] == [True, False, True, False]
    assert all(r["failed"] == "" or "did not fall" in r["failed"] or r["failure"] for r in back if not r["recovered"])


def test_friction_and_model_errors_reach_the_plant():
    sw = small(grid={"mu": [0.3]}, fixed={"scene_seed": 3, "mass_scale": 1.2}, seeds=1)
    (row,) = sweep.run(sw, executor="local", workers=1, progress=False)
    assert row["recovered"] and row["mass_scale"] == 1.2


def test_a_failing_run_names_itself():
    sw = small(grid={"mu": [0.5]}, seeds=1)
    sw.success = ["no such check"]
    with pytest.raises(sweep.SweepError, match="no such check"):
        sweep.run(sw, executor="local", workers=1, progress=False)
    bad = pushes(push={"body": "NO_SUCH_BODY", "at": 0.5, "duration": 0.1}, grid={"push_impulse": [5]})
    with pytest.raises(sweep.SweepError, match="run 0 .*NO_SUCH_BODY"):
        sweep.run(bad, executor="local", workers=2, progress=False)


def test_an_unknown_executor_is_an_error():
    with pytest.raises(sweep.SweepError, match="executor 'slurm'"):
        sweep.run(small(), executor="slurm", progress=False)


def synthetic_rows():
    rows = []
    for d in (0.0, 90.0, 180.0, 270.0):
        for j in (5.0, 10.0, 15.0, 20.0):
            limit = 10.0 if d == 180.0 else 15.0
            rows.append({"scenario": "a.toml", "push_direction": d, "push_impulse": j, "recovered": j <= limit})
    rows.append({"scenario": "a.toml", "push_direction": 0.0, "push_impulse": 10.0, "recovered": False})
    return rows


def test_largest_recovered_per_direction():
    best = sweep.largest_recovered(synthetic_rows())
    assert best[("a.toml", 180.0)] == {"largest": 10.0, "all_below": 10.0}
    assert best[("a.toml", 90.0)] == {"largest": 15.0, "all_below": 15.0}
    # direction 0: one run at 10 N·s failed, so not every run recovered beyond 5 N·s
    assert best[("a.toml", 0.0)] == {"largest": 15.0, "all_below": 5.0}
    dirs, imps, frac = sweep.recovered_fraction(synthetic_rows(), "a.toml")
    assert dirs == [0.0, 90.0, 180.0, 270.0] and imps == [5.0, 10.0, 15.0, 20.0]
    assert frac[0][1] == 0.5 and frac[2][2] == 0.0 and frac[1][0] == 1.0
    assert not math.isnan(frac[3][3])


def test_polar_figure(tmp_path):
    out = tmp_path / "polar.png"
    sweep.plot_polar(synthetic_rows(), str(out))
    assert out.stat().st_size > 10_000


def test_the_cli_reports_errors(tmp_path, capsys):
    from osid.__main__ import main

    bad = tmp_path / "bad.toml"
    bad.write_text('scenarios = ["nowhere.toml"]\n')
    assert main(["sweep", str(bad)]) == 2
    assert "not found" in capsys.readouterr().err
