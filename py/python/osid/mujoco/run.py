"""A scenario run closed loop in MuJoCo: the session's external plant (``backend="external"``)
fed each tick with MuJoCo's state and contacts, MuJoCo stepped with the session's torques. The
timeline, the checks, the summary and the MCAP log are the session's, as for the native plant;
the scenario's pushes (``[[pushes]]``) reach MuJoCo through ``Session.external_forces``."""
from __future__ import annotations

from typing import Callable, Optional

from .._osid import OsidError, Session
from .model import MujocoOptions
from .plant import MujocoPlant


def session_with_mujoco(scenario: str, *, options: MujocoOptions | None = None, mode: Optional[str] = None,
                        **session_options) -> tuple[Session, MujocoPlant]:
    """A session on an external plant and the MuJoCo plant built from its scenario, at its
    initial state. ``mode`` other than torque is refused: MuJoCo takes torques."""
    if mode not in (None, "torque"):
        raise OsidError(f"MuJoCo plant: mode `{mode}` is not available (the plant is torque-controlled)")
    s = Session(scenario, backend="external", **session_options)
    return s, MujocoPlant(s.plant_spec(), s.q, options)


def advance(s: Session, plant: MujocoPlant, progress: Optional[Callable[[int, int, float], None]] = None,
            on_tick: Optional[Callable[[MujocoPlant], None]] = None) -> int:
    """Runs the session to its end against the plant; returns the ticks run. ``on_tick(plant)``
    is called after each plant step (to read what the session does not record, e.g.
    ``plant.self_contacts()``)."""
    every = max(1, s.ticks // 100)
    tick = 0
    while True:
        q, v = plant.state()
        s.push_state(plant.time, q, v)
        s.push_contacts(plant.contacts())
        if not s.step():
            return tick
        tau, _ = s.command
        plant.set_external_forces(s.external_forces)
        plant.step(tau)
        if on_tick is not None:
            on_tick(plant)
        tick += 1
        if progress is not None and tick % every == 0:
            progress(tick, s.ticks, plant.time)


def run(scenario: str, *, options: MujocoOptions | None = None,
        progress: Optional[Callable[[int, int, float], None]] = None, **session_options) -> dict:
    """``osid.run_scenario(..., backend="mujoco")``: the summary dict with ``"history"``, and
    ``"mujoco"``: the plant's options and its self-collision exclusions."""
    s, plant = session_with_mujoco(scenario, options=options, **session_options)
    return run_to_end(s, plant, progress)


def run_to_end(s: Session, plant: MujocoPlant, progress: Optional[Callable[[int, int, float], None]] = None) -> dict:
    """Advances to the end and finishes: the summary dict of :func:`run`."""
    advance(s, plant, progress)
    res = s.finish()
    res["history"] = s.history()
    res["mujoco"] = {"version": _version(), "options": vars(plant.options), "excluded_pairs": plant.excluded}
    return res


def _version() -> str:
    from . import _mujoco

    return _mujoco.module().__version__
