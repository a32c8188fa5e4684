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


def _plain(v: Any) -> Any:
    """`v` as the plain types a TOML writer takes: arrays (numpy too) as lists, mappings as dicts;
    non-finite numbers and other objects are errors (a scenario holds none)."""
    if isinstance(v, float) and not math.isfinite(v):
        raise ValueError(f"non-finite number {v} in a scenario")
    if isinstance(v, (bool, int, float, str)):
        return v
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if hasattr(v, "tolist"):
        return _plain(v.tolist())
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def scenario_toml(spec: Mapping[str, Any]) -> str:
    """TOML text of a scenario given as nested dicts and lists, e.g.
    ``{"duration": 2.0, "robot": {"urdf": "robots/hrp2c/hrp2c.urdf"}, "contacts": [{...}],
    "tasks": [{...}], "timeline": [{...}]}``. Lists of dicts become arrays of tables. Written by
    tomli-w; numpy arrays become arrays, non-finite numbers are a ValueError."""
    import tomli_w

    return tomli_w.dumps(_plain(spec))
