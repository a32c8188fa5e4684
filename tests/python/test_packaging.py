"""The wheel's metadata: the extras name real distributions (installed here by
requirements-test.txt), the console script `osid-py` runs the Python command line, and the
version comes from Cargo (one version source)."""
import importlib.metadata as md
import os
import re
import subprocess
import sys
import tomllib

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _pyproject():
    with open(os.path.join(ROOT, "py", "pyproject.toml"), "rb") as f:
        return tomllib.load(f)


def _name(req: str) -> str:
    return re.split(r"[<>=!~\[ ;]", req, maxsplit=1)[0]


def test_extras_are_installable_distributions():
    extras = _pyproject()["project"]["optional-dependencies"]
    assert {"log", "plot", "mujoco", "sweep", "all"} <= set(extras)
    for extra, reqs in extras.items():
        for req in reqs:
            name = _name(req)
            if name == "osid":
                continue
            assert md.version(name), f"osid[{extra}]: {name} is not a distribution"
    # Every module behind an extra imports with that extra's distributions.
    from osid import capture, sweep  # noqa: F401  (log, sweep)


def test_version_is_cargos():
    project = _pyproject()["project"]
    assert "version" not in project and "version" in project["dynamic"]
    with open(os.path.join(ROOT, "Cargo.toml"), "rb") as f:
        cargo = tomllib.load(f)["workspace"]["package"]["version"]
    assert md.version("osid") == cargo


def test_console_script():
    scripts = _pyproject()["project"]["scripts"]
    module, func = scripts["osid-py"].split(":")
    assert callable(getattr(__import__(module, fromlist=[func]), func))
    eps = [e for e in md.entry_points(group="console_scripts") if e.name == "osid-py"]
    assert eps and eps[0].value == scripts["osid-py"]
    r = subprocess.run([sys.executable, "-c", f"import sys; from {module} import {func}; sys.exit({func}(['--help']))"], capture_output=True, text=True)
    assert r.returncode == 0 and "recover" in r.stdout and "sweep" in r.stdout, r.stdout + r.stderr
