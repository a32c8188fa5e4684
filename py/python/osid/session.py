"""Closed-loop runs: a scenario (robot, scene, contacts, stack of tasks, timeline) driven in the
native simulator under torque control (or rapier, or kinematic integration), logged to MCAP.

    >>> import osid
    >>> res = osid.run_scenario("scenarios/reach.toml", out="run.mcap", force=True)
    >>> res["passed"], res["final_task_error"]["hand"]
    >>> h = res["history"]; h["t"], h["q"], h["tau"], h["task_error"]["hand"]

A scenario can be written in code as a dict and turned into TOML with `scenario_toml`; the
keys are those of the scenario file format (crates/scenario/src/spec.rs).
"""
from __future__ import annotations

import contextlib
import math
from typing import Any, Callable, Mapping, Optional

from ._osid import Session

__all__ = ["Session", "run_scenario", "scenario_toml"]


def run_scenario(
    scenario: str,
    *,
    out: Optional[str] = None,
    force: bool = False,
    progress: bool | Callable[[int, int, float], None] = True,
    **options: Any,
) -> dict:
    """Runs a scenario (a file path or TOML text) to its end and returns the summary dict, with
    the per-tick arrays under ``"history"``.

    ``progress=True`` shows a tqdm bar (when tqdm is installed); a callable receives
    ``(tick, ticks, t)`` about 100 times. Other keyword options go to :class:`Session`
    (``backend``, ``mode``, ``duration``, ``formulation``, ``base_dir``, ``seed``: reseeds the
    scene's random generators).

    ``backend="mujoco"`` steps the plant in MuJoCo (``osid.mujoco``, the extra ``osid[mujoco]``;
    ImportError naming ``mujoco`` without it) through the session's external plant: the same
    timeline, checks and log. ``mujoco_options`` (an ``osid.mujoco.MujocoOptions``) tunes it.
    """
    if options.get("backend") == "mujoco":
        from . import mujoco as mj

        options.pop("backend")
        mj_options = options.pop("mujoco_options", None)
        s, plant = mj.session_with_mujoco(scenario, out=out, force=force, options=mj_options, **options)
        with _progress(s.ticks, progress) as cb:
            return mj.run_to_end(s, plant, cb)
    options.pop("mujoco_options", None)
    s = Session(scenario, out=out, force=force, **options)
    with _progress(s.ticks, progress) as cb:
        s.advance(progress=cb)
    res = s.finish()
    res["history"] = s.history()
    return res


@contextlib.contextmanager
def _progress(ticks: int, progress: bool | Callable[[int, int, float], None]):
    """The progress callback of a run: the caller's, a tqdm bar's, or None."""
    if callable(progress) or not progress:
        yield progress or None
        return
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is optional
        yield None
        return
    bar = tqdm(total=ticks, unit="tick", desc="osid", leave=False)
    last = [0]

    def cb(tick: int, ticks: int, t: float) -> None:
        bar.update(tick - last[0])
        last[0] = tick
        bar.set_postfix(t=f"{t:.2f} s")

    try:
        yield cb
    finally:
        bar.close()


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int,)) and not isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"non-finite number {v} in a scenario")
        return repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    if hasattr(v, "tolist"):
        return _toml_value(v.tolist())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_string(v: str) -> str:
    """A TOML basic string: quotes, backslashes and control characters escaped."""
    out = []
    for c in v:
        if c in _ESCAPES:
            out.append(_ESCAPES[c])
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04X}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def _key(k: str) -> str:
    """A bare key when TOML allows one (A–Z, a–z, 0–9, _ and -), else a quoted key."""
    return k if k and all(c.isascii() and (c.isalnum() or c in "_-") for c in k) else _toml_string(k)


def scenario_toml(spec: Mapping[str, Any]) -> str:
    """TOML text of a scenario given as nested dicts and lists, e.g.
    ``{"duration": 2.0, "robot": {"urdf": "robots/hrp2c/hrp2c.urdf"}, "contacts": [{...}],
    "tasks": [{...}], "timeline": [{...}]}``. Lists of dicts become arrays of tables."""
    top, tables, arrays = [], [], []
    for k, v in spec.items():
        if isinstance(v, Mapping):
            tables.append((k, v))
        elif isinstance(v, (list, tuple)) and v and all(isinstance(x, Mapping) for x in v):
            arrays.append((k, v))
        else:
            top.append(f"{_key(k)} = {_toml_value(v)}")
    out = top[:]
    for k, v in tables:
        out.append(f"\n[{_key(k)}]")
        out += [f"{_key(a)} = {_toml_value(b)}" for a, b in v.items()]
    for k, items in arrays:
        for item in items:
            out.append(f"\n[[{_key(k)}]]")
            out += [f"{_key(a)} = {_toml_value(b)}" for a, b in item.items()]
    return "\n".join(out) + "\n"
