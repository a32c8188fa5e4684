"""The README's engine table (``python -m osid engine-table``): a scenario an engine cannot take
is a row naming why, not a crash of the whole table. The MuJoCo plant refuses Romeo's massless
finger links (``ladder_romeo.toml`` allows them in osid's own model only)."""
import os

from osid import engine_table

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_an_engine_that_refuses_a_scenario_is_a_row():
    row = engine_table.outcome(os.path.join(ROOT, "scenarios", "ladder_romeo.toml"), "mujoco")
    assert row["passed"] is False and row["failed"][0].startswith("not run: ") and "inertia" in row["failed"][0], row
    table = engine_table.markdown([row])
    assert "| ladder_romeo | mujoco | FAIL: not run: " in table and table.count("\n") == 3
