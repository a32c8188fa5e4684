"""`osid.scenario_toml` writes TOML that reads back as the same data (tomllib), whatever the
strings and keys hold (issue 23: the writer broke on a newline in a string)."""
from __future__ import annotations

import math
import tomllib

import pytest

import osid


def test_strings_and_keys_round_trip():
    awkward = ["line one\nline two", "tab\there", 'quote " and \\ backslash', "bell \x07 del \x7f nul \x00",
               "unicode: é, 足, 🤖", "carriage\r\nreturn", ""]
    spec = {
        "name": "x",
        "description": "\n".join(awkward),
        "robot": {"urdf": "a b/c.urdf", "package_dirs": awkward},
        "scene": {"weird key": 1, "dotted.key": 2, "é": 3, "": 4, "ok_key-2": 5},
        "tasks": [{"name": s, "type": "posture", "nested": {"k": s, "list": [s, 1.5, True]}} for s in awkward],
    }
    back = tomllib.loads(osid.scenario_toml(spec))
    assert back == spec


def test_numbers_and_arrays():
    spec = {"duration": 2.0, "dt": 0.001, "n": 3, "flags": [True, False], "grid": [[1, 2], [3.5, -0.0]],
            "big": 1e300, "small": 5e-324}
    back = tomllib.loads(osid.scenario_toml(spec))
    assert back == spec
    assert math.copysign(1.0, back["grid"][1][1]) == -1.0


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), object()])
def test_values_toml_cannot_hold_are_errors(bad):
    with pytest.raises((ValueError, TypeError)):
        osid.scenario_toml({"x": bad})
