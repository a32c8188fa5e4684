"""The Python examples build the same scenarios as the committed TOML files that `osid run` runs
(issue 7: "Python examples that build the same scenarios in code")."""
from __future__ import annotations

import importlib.util
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def load_example(name: str):
    spec = importlib.util.spec_from_file_location(f"example_{name}", ROOT / "py" / "examples" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def test_ladder_example_builds_the_committed_scenario():
    ex = load_example("ladder")
    built = tomllib.loads(ex.scenario_text())
    committed = tomllib.loads((ROOT / "scenarios" / "ladder.toml").read_text())
    assert built == committed
    assert tomllib.loads(ex.scene_toml()) == tomllib.loads((ROOT / "crates/sim/scenes/ladder.toml").read_text())
    # The sequence the issue asks for, in order: hands to a rung, feet to the first rung, hands
    # one rung up, feet to the second rung; each contact added only when the limb touches.
    phases = [s.get("phase", "") for s in built["timeline"]]
    order = ["right hand on rung 3", "left hand on rung 3", "right foot on rung 0", "left foot on rung 0",
             "right hand on rung 4", "left hand on rung 4", "right foot on rung 1", "left foot on rung 1"]
    idx = [phases.index(p) for p in order]
    assert idx == sorted(idx)
    for p in order:
        step = built["timeline"][phases.index(p)]
        assert "contact" in step["when"] and step["add_contact"]


def test_ladder_romeo_example_builds_the_committed_scenario():
    ex = load_example("ladder_romeo")
    assert tomllib.loads(ex.scenario_text()) == tomllib.loads((ROOT / "scenarios" / "ladder_romeo.toml").read_text())
    assert tomllib.loads(ex.L.scene_toml()) == tomllib.loads((ROOT / "crates/sim/scenes/ladder_romeo.toml").read_text())
    # Romeo's parameters stay in its own copy of ladder.py: hrp2c's scenario is unchanged.
    assert tomllib.loads(load_example("ladder").scenario_text()) == tomllib.loads((ROOT / "scenarios" / "ladder.toml").read_text())


def test_ladder_example_runs_in_code(tmp_path):
    """The scenario built in code runs through the Python session API (first 3 s: the right hand
    reaches its pre-grasp pose)."""
    ex = load_example("ladder")
    import osid

    res = osid.run_scenario(ex.scenario_text(), base_dir=str(ROOT / "scenarios"), duration=3.0, progress=False)
    assert res["ticks"] == 3000
    assert res["min_base_height"] > 0.6


def test_armchair_example_builds_the_committed_scenario():
    ex = load_example("armchair")
    built = tomllib.loads(ex.scenario_text())
    committed = tomllib.loads((ROOT / "scenarios" / "armchair.toml").read_text())
    assert built == committed
    # The grasp poses come from the scene's armrests: tops 0.62 m at y = ±0.28.
    scene = tomllib.loads((ROOT / "crates/sim/scenes/armchair.toml").read_text())
    rests = {o["name"]: o for o in scene["object"]}
    for name, y in (("armrest_left", 0.28), ("armrest_right", -0.28)):
        o = rests[name]
        assert abs(o["position"][2] + o["size"][2] / 2 - ex.ARMREST_TOP) < 1e-12
        assert abs(o["position"][1] - y) < 1e-12
