"""Robustness sweeps (thesis §4.5 asks how far a balance controller can be pushed): one scenario
run over a grid of parameters and seeded random draws, in parallel on this machine (processes)
or on Ray (the extra ``osid[ray]``), with a progress bar, a results table (CSV) and figures.

A sweep is a TOML file (or the same dict)::

    scenarios = ["../scenarios/push_stand.toml"]   # paths relative to the sweep file
    duration = 3.0                                 # optional: every run's duration (s)
    seeds = 2                                      # seeded repetitions of each grid point
    success = ["did not fall"]                     # checks a run must pass to count as recovered

    [push]                     # the push every run applies (the scenario's [[pushes]] vocabulary)
    body = "BODY"
    at = 0.5
    duration = 0.1

    [grid]                     # the cartesian product of these lists
    push_direction = [0, 45, 90, 135, 180, 225, 270, 315]   # deg, about z, 0 = +x (forward)
    push_impulse = [5, 10, 15, 20]                           # N·s, horizontal

    [random]                   # uniform draws [lo, hi] per run, from its seed
    push_at = [0.4, 0.6]
    mu = [0.6, 0.8]

Parameters: ``scenario`` (an index into ``scenarios``, in the grid or fixed), ``push_impulse``,
``push_direction``, ``push_at``, ``push_duration``, ``push_height`` (the application point's
height above the body's origin, m), ``mu`` (the scene's friction), ``mass_scale`` and
``inertia_scale`` (the plant's model errors), ``scene_seed`` (reseeds the scene's random
obstacles). An unknown parameter, a value out of range or a missing scenario raises
:class:`SweepError` before any run starts.

Every run is deterministic (the simulator is), so the same sweep gives the same table on
either executor; rows come back in run order.
"""
from __future__ import annotations

import csv
import itertools
import math
import os
import random
import time
import tomllib
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence

__all__ = ["Sweep", "SweepError", "load", "runs", "run_one", "run", "write_csv", "read_csv",
           "largest_recovered", "plot_polar"]


class SweepError(ValueError):
    """A sweep definition that cannot run: unknown parameter, value out of range, no scenario."""


# name -> (lower bound, inclusive?) of a parameter's valid range; None = any finite value.
_RANGES: Dict[str, Optional[tuple]] = {
    "scenario": (0, True),
    "push_impulse": (0.0, True),
    "push_direction": None,
    "push_at": (0.0, True),
    "push_duration": (0.0, False),
    "push_height": None,
    "mu": (0.0, False),
    "mass_scale": (0.0, False),
    "inertia_scale": (0.0, False),
    "scene_seed": (0, True),
}


@dataclass
class Sweep:
    """A sweep definition (see the module's documentation); ``base_dir`` resolves its paths."""
    scenarios: List[str]
    grid: Dict[str, List[Any]] = field(default_factory=dict)
    random: Dict[str, List[float]] = field(default_factory=dict)
    fixed: Dict[str, Any] = field(default_factory=dict)
    push: Dict[str, Any] = field(default_factory=dict)
    seeds: int = 1
    duration: Optional[float] = None
    backend: Optional[str] = None
    success: List[str] = field(default_factory=lambda: ["did not fall"])
    base_dir: str = "."

    @staticmethod
    def from_dict(d: Mapping[str, Any], base_dir: str = ".") -> "Sweep":
        known = {"scenarios", "grid", "random", "fixed", "push", "seeds", "duration", "backend", "success"}
        unknown = sorted(set(d) - known)
        if unknown:
            raise SweepError(f"unknown sweep key(s) {unknown}; expected {sorted(known)}")
        sw = Sweep(scenarios=list(d.get("scenarios", [])), grid={k: list(v) for k, v in d.get("grid", {}).items()},
                   random={k: list(v) for k, v in d.get("random", {}).items()}, fixed=dict(d.get("fixed", {})),
                   push=dict(d.get("push", {})), seeds=int(d.get("seeds", 1)), duration=d.get("duration"),
                   backend=d.get("backend"), success=list(d.get("success", ["did not fall"])), base_dir=base_dir)
        sw.validate()
        return sw

    def scenario_path(self, index: int) -> str:
        return os.path.normpath(os.path.join(self.base_dir, self.scenarios[index]))

    def validate(self) -> None:
        """Raises :class:`SweepError` for anything a run would trip on."""
        if not self.scenarios:
            raise SweepError("a sweep needs at least one scenario (scenarios = [...])")
        for k in range(len(self.scenarios)):
            if not os.path.isfile(self.scenario_path(k)):
                raise SweepError(f"scenario {self.scenarios[k]!r} not found (from {self.base_dir})")
        if self.seeds < 1:
            raise SweepError(f"seeds = {self.seeds}: at least 1")
        if self.duration is not None and not (math.isfinite(self.duration) and self.duration > 0):
            raise SweepError(f"duration = {self.duration}: a positive number of seconds")
        names = list(self.grid) + list(self.random) + list(self.fixed)
        for name in names:
            if name not in _RANGES:
                raise SweepError(f"unknown sweep parameter {name!r}; known: {sorted(_RANGES)}")
        if len(set(names)) != len(names):
            raise SweepError(f"a parameter appears twice among grid, random and fixed: {names}")
        for name, values in self.grid.items():
            if not values:
                raise SweepError(f"grid parameter {name!r} has no values")
            for v in values:
                _check_value(name, v, self)
        for name, lohi in self.random.items():
            if len(lohi) != 2 or lohi[0] > lohi[1]:
                raise SweepError(f"random parameter {name!r} = {lohi}: expected [lo, hi] with lo <= hi")
            for v in lohi:
                _check_value(name, v, self)
        for name, v in self.fixed.items():
            _check_value(name, v, self)


def _check_value(name: str, v: Any, sw: Sweep) -> None:
    if name == "scenario":
        if not isinstance(v, int) or not 0 <= v < len(sw.scenarios):
            raise SweepError(f"scenario = {v!r}: an index into scenarios (0..{len(sw.scenarios) - 1})")
        return
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise SweepError(f"{name} = {v!r}: a finite number")
    bound = _RANGES[name]
    if bound is not None:
        lo, inclusive = bound
        if v < lo or (v == lo and not inclusive):
            raise SweepError(f"{name} = {v!r} is out of range ({'≥' if inclusive else '>'} {lo})")


def load(path: str) -> Sweep:
    """A sweep from a TOML file; its paths are relative to the file."""
    with open(path, "rb") as f:
        try:
            d = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise SweepError(f"{path}: {e}") from None
    return Sweep.from_dict(d, base_dir=os.path.dirname(os.path.abspath(path)))


def runs(sw: Sweep) -> List[Dict[str, Any]]:
    """Every run's parameters, in run order: the grid's product × seeds, with the random draws
    of each run from its own seed (so a run does not depend on the others)."""
    keys = list(sw.grid)
    out = []
    for point in itertools.product(*(sw.grid[k] for k in keys)):
        for seed in range(sw.seeds):
            p: Dict[str, Any] = {"run": len(out), "seed": seed}
            p.update(sw.fixed)
            p.update(zip(keys, point))
            rng = random.Random(f"{seed}:{p['run']}")
            for name, (lo, hi) in sw.random.items():
                p[name] = rng.uniform(lo, hi)
            p.setdefault("scenario", 0)
            out.append(p)
    return out


def scenario_text(sw: Sweep, p: Mapping[str, Any]) -> str:
    """The scenario of one run, as TOML text: the scenario file with the run's push (in place
    of the file's own ``[[pushes]]``), friction and model errors."""
    from .session import scenario_toml

    with open(sw.scenario_path(p["scenario"]), "rb") as f:
        spec = tomllib.load(f)
    if "push_impulse" in p:
        spec["pushes"] = [_push(sw, p)]  # the run's push replaces the scenario's own
    if "mu" in p:
        spec.setdefault("scene", {})["mu"] = float(p["mu"])
    for k in ("mass_scale", "inertia_scale"):
        if k in p:
            spec.setdefault("sim", {})[k] = float(p[k])
    return scenario_toml(spec)


def _push(sw: Sweep, p: Mapping[str, Any]) -> Dict[str, Any]:
    """The run's push in the scenario's `[[pushes]]` vocabulary (impulse in the world frame)."""
    a = math.radians(float(p.get("push_direction", 0.0)))
    j = float(p["push_impulse"])
    push = dict(sw.push)
    push["impulse"] = [j * math.cos(a), j * math.sin(a), 0.0]
    if "push_at" in p:
        push["at"] = float(p["push_at"])
    if "push_duration" in p:
        push["duration"] = float(p["push_duration"])
    if "push_height" in p:
        push["point"] = [0.0, 0.0, float(p["push_height"])]
    if "body" not in push:
        raise SweepError("[push] needs the body to push (body = \"...\")")
    return push


def run_one(sw: Sweep, p: Mapping[str, Any]) -> Dict[str, Any]:
    """One run: its parameters, whether it recovered (it ran to its end, with no controller or
    plant failure, and every check named in ``success`` passed), every failed check, and the
    plant's margins."""
    from .session import run_scenario

    options: Dict[str, Any] = {"base_dir": os.path.dirname(sw.scenario_path(p["scenario"])), "keep_history": False}
    if sw.duration is not None:
        options["duration"] = sw.duration
    if sw.backend is not None:
        options["backend"] = sw.backend
    if "scene_seed" in p:
        options["seed"] = int(p["scene_seed"])
    from . import OsidError

    t0 = time.perf_counter()
    try:
        res = run_scenario(scenario_text(sw, p), progress=False, **options)
    except OsidError as e:  # re-raised as a picklable error, so that it crosses processes
        raise SweepError(f"run {p['run']} ({_describe(p)}): {e}") from None
    wall = time.perf_counter() - t0
    checks = {c["name"]: c["passed"] for c in res["checks"]}
    missing = [s for s in sw.success if s not in checks]
    if missing:
        raise SweepError(f"success check(s) {missing} not among the scenario's checks {sorted(checks)}")
    row = dict(p)
    row["scenario"] = sw.scenarios[p["scenario"]]
    failure = res.get("failure")
    row.update(recovered=failure is None and all(checks[s] for s in sw.success), passed=bool(res["passed"]),
               failure=failure or "",
               failed=";".join(n for n, ok in checks.items() if not ok), t_end=res["t_end"],
               min_base_height=res["min_base_height"], wall_s=round(wall, 3))
    return row


def _describe(p: Mapping[str, Any]) -> str:
    return ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in p.items() if k != "run")


def _run_indexed(args: tuple) -> Dict[str, Any]:
    sw, p = args
    return run_one(sw, p)


def run(sw: Sweep, *, executor: str = "local", workers: int = 2, progress: bool = True,
        limit: Optional[int] = None, out: Optional[str] = None) -> List[Dict[str, Any]]:
    """Runs the sweep on ``executor`` ("local": processes on this machine; "ray": Ray tasks, on
    the cluster ``ray.init`` finds or a local one with ``workers`` CPUs) and returns the rows in
    run order; ``out`` also writes them as CSV. ``limit`` keeps the first runs only."""
    todo = runs(sw)[:limit]
    bar = _bar(len(todo), progress)
    try:
        if executor == "local":
            rows = _local(sw, todo, workers, bar)
        elif executor == "ray":
            rows = _ray(sw, todo, workers, bar)
        else:
            raise SweepError(f"executor {executor!r}: expected 'local' or 'ray'")
    finally:
        bar.close()
    rows.sort(key=lambda r: r["run"])
    if out:
        write_csv(rows, out)
    return rows


def _local(sw: Sweep, todo: List[dict], workers: int, bar) -> List[dict]:
    if workers <= 1:
        return [_tick(bar, run_one(sw, p)) for p in todo]
    import multiprocessing as mp

    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
        return [_tick(bar, r) for r in pool.map(_run_indexed, [(sw, p) for p in todo])]


def _ray(sw: Sweep, todo: List[dict], workers: int, bar) -> List[dict]:
    try:
        import ray
    except ImportError as e:
        raise ImportError("executor='ray' needs Ray: pip install 'osid[ray]'") from e
    started = not ray.is_initialized()
    if started:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(run_one)
        sw_ref = ray.put(sw)
        pending = [task.remote(sw_ref, p) for p in todo]
        rows = []
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            rows.append(_tick(bar, ray.get(done[0])))
        return rows
    finally:
        if started:
            ray.shutdown()


class _NoBar:
    def update(self, n: int = 1) -> None: ...
    def set_postfix_str(self, s: str) -> None: ...
    def close(self) -> None: ...


def _bar(total: int, progress: bool):
    if not progress:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is optional
        return _NoBar()
    bar = tqdm(total=total, unit="run", desc="sweep")
    bar.recovered = 0
    return bar


def _tick(bar, row: Dict[str, Any]) -> Dict[str, Any]:
    bar.update(1)
    if hasattr(bar, "recovered"):
        bar.recovered += bool(row["recovered"])
        bar.set_postfix_str(f"recovered {bar.recovered}")
    return row


_COLUMNS = ["run", "scenario", "seed", "push_direction", "push_impulse", "push_at", "push_duration",
            "push_height", "mu", "mass_scale", "inertia_scale", "scene_seed", "recovered", "passed",
            "failure", "failed", "t_end", "min_base_height", "wall_s"]


def write_csv(rows: Sequence[Mapping[str, Any]], path: str) -> None:
    """The results table: one row per run; columns of parameters the sweep did not set are empty."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=_COLUMNS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def read_csv(path: str) -> List[Dict[str, Any]]:
    """A results table back as rows (numbers as floats, ``recovered``/``passed`` as bools)."""
    def value(k: str, v: str) -> Any:
        if v == "" or k in ("scenario", "failed", "failure"):
            return v
        if k in ("recovered", "passed"):
            return v == "True"
        return float(v)

    with open(path, newline="") as f:
        return [{k: value(k, v) for k, v in r.items()} for r in csv.DictReader(f)]


def largest_recovered(rows: Iterable[Mapping[str, Any]]) -> Dict[tuple, Dict[str, float]]:
    """Per (scenario, direction): ``largest`` the largest impulse any run recovered from, and
    ``all_below`` the largest impulse up to which every run recovered (0 if the smallest failed)."""
    groups: Dict[tuple, Dict[float, List[bool]]] = {}
    for r in rows:
        g = groups.setdefault((r["scenario"], float(r["push_direction"])), {})
        g.setdefault(float(r["push_impulse"]), []).append(bool(r["recovered"]))
    out = {}
    for key, by_j in sorted(groups.items()):
        largest = max((j for j, ok in by_j.items() if any(ok)), default=0.0)
        all_below = 0.0
        for j in sorted(by_j):
            if not all(by_j[j]):
                break
            all_below = j
        out[key] = {"largest": largest, "all_below": all_below}
    return out


def recovered_fraction(rows: Iterable[Mapping[str, Any]], scenario: str) -> tuple:
    """(directions, impulses, fraction[direction][impulse]) of one scenario's runs."""
    cells: Dict[tuple, List[bool]] = {}
    for r in rows:
        if r["scenario"] == scenario:
            cells.setdefault((float(r["push_direction"]), float(r["push_impulse"])), []).append(bool(r["recovered"]))
    dirs = sorted({d for d, _ in cells})
    imps = sorted({j for _, j in cells})
    frac = [[(sum(cells[(d, j)]) / len(cells[(d, j)])) if (d, j) in cells else float("nan") for j in imps] for d in dirs]
    return dirs, imps, frac


def plot_polar(rows: Sequence[Mapping[str, Any]], path: Optional[str] = None) -> Any:
    """Polar figure, one panel per scenario: the recovered fraction per push direction (angle)
    and impulse (radius), with the largest recovered impulse per direction drawn over it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    scenarios = sorted({r["scenario"] for r in rows})
    fig, axes = plt.subplots(1, len(scenarios), subplot_kw={"projection": "polar"}, figsize=(5 * len(scenarios), 5), squeeze=False)
    best = largest_recovered(rows)
    for ax, sc in zip(axes[0], scenarios):
        dirs, imps, frac = recovered_fraction(rows, sc)
        th = np.radians(dirs)
        width = 2 * np.pi / max(len(dirs), 1)
        dj = (imps[1] - imps[0]) if len(imps) > 1 else max(imps[0], 1.0)
        for i, t in enumerate(th):
            for k, j in enumerate(imps):
                ax.bar(t, dj, width=width * 0.95, bottom=j - dj / 2, color=plt.cm.RdYlGn(frac[i][k]), edgecolor="none")
        lb = [best[(sc, d)]["largest"] for d in dirs]
        ax.plot(np.append(th, th[:1]), lb + lb[:1], "k.-", label="largest recovered")
        ax.set_title(f"{os.path.basename(sc)}\nrecovered fraction (N·s radially)")
        ax.legend(loc="lower left", fontsize=8)
    fig.colorbar(plt.cm.ScalarMappable(cmap=plt.cm.RdYlGn), ax=axes[0].tolist(), shrink=0.7, label="recovered fraction")
    if path:
        fig.savefig(path, dpi=100)
    return fig


def main(argv: Optional[Sequence[str]] = None, *, log: Callable[[str], None] = print) -> int:
    """``python -m osid sweep SWEEP.toml [--executor local|ray] [--workers N] [--out table.csv]
    [--plot polar.png] [--limit N]``."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m osid sweep")
    ap.add_argument("sweep")
    ap.add_argument("--executor", default="local", choices=["local", "ray"])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", "-o", default=None, help="results table (CSV)")
    ap.add_argument("--plot", default=None, help="polar figure (PNG)")
    ap.add_argument("--limit", type=int, default=None, help="only the first N runs")
    ap.add_argument("--quiet", "-q", action="store_true")
    args = ap.parse_args(argv)
    sw = load(args.sweep)
    t0 = time.perf_counter()
    rows = run(sw, executor=args.executor, workers=args.workers, progress=not args.quiet, limit=args.limit, out=args.out)
    log(f"{len(rows)} runs on {args.executor} ({args.workers} workers) in {time.perf_counter() - t0:.1f} s; "
        f"{sum(r['recovered'] for r in rows)} recovered")
    pushed = [r for r in rows if "push_impulse" in r]
    for (sc, d), b in largest_recovered(pushed).items():
        log(f"  {os.path.basename(sc)}  direction {d:5.0f}°  largest recovered {b['largest']:6.1f} N·s  "
            f"all recovered up to {b['all_below']:6.1f} N·s")
    if args.plot and pushed:
        plot_polar(pushed, args.plot)
    return 0
