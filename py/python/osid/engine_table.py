"""The README's table: every committed scenario (``scenarios/*.toml``) in every engine (native,
rapier, MuJoCo) with its checks' outcome, slip, the plant's force transient when contacts are
added (``max_contact_transient``) and the smallest normal force the plant sensed.

    python -m osid engine-table            # runs them all (2 processes), prints the table
"""
from __future__ import annotations

import glob
import os
import time
from concurrent.futures import ProcessPoolExecutor

ENGINES = ("native", "rapier", "mujoco")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def scenarios(root: str = ROOT) -> list[str]:
    return sorted(glob.glob(os.path.join(root, "scenarios", "*.toml")))


def outcome(path: str, engine: str) -> dict:
    """One run's row: outcome, failed checks, measures."""
    from . import OsidError, run_scenario

    t0 = time.time()
    name = os.path.basename(path)[:-5]
    try:
        res = run_scenario(path, backend=engine, progress=False)
    except OsidError as e:
        # An engine that cannot take the scenario (e.g. a model it refuses) is a row, not a crash.
        return {"scenario": name, "engine": engine, "passed": False, "failed": [f"not run: {str(e).splitlines()[0]}"], "steps": "–",
                "slip_mm": None, "transient": None, "transient_at": None, "sensed_peak": None, "min_sensed": None,
                "wall_s": time.time() - t0}
    failed = [c["name"] for c in res["checks"] if not c["passed"]]
    if res["failure"]:
        failed.insert(0, f"ended at {res['t_end']:.1f} s")
    return {
        "scenario": name, "engine": engine, "passed": res["passed"], "failed": failed,
        "steps": f"{res['steps_fired']}/{res['steps_total']}",
        "slip_mm": max(res["max_slip"].values()) * 1e3 if res["max_slip"] else None,
        "transient": res["max_contact_transient"], "transient_at": res["contact_transient_at"],
        "sensed_peak": res["max_contact_sensed_peak"], "min_sensed": res["min_sensed_normal_force"],
        "wall_s": time.time() - t0,
    }


def markdown(rows: list[dict]) -> str:
    head = ("| scenario | engine | checks | timeline | max slip | contact addition: plant above controller (peak sensed) "
            "| min plant normal force |\n|---|---|---|---|---|---|---|\n")
    out = []
    for r in rows:
        checks = "all pass" if r["passed"] else "FAIL: " + ", ".join(r["failed"])
        slip = f"{r['slip_mm']:.2f} mm" if r["slip_mm"] is not None else "–"
        at = r["transient_at"]
        tr = f"{r['transient']:.0f} N on {at[0]} at {at[1]:.2f} s ({r['sensed_peak']:.0f} N)" if at else "–"
        mn = f"{r['min_sensed']:.2g} N" if r["min_sensed"] is not None else "–"
        out.append(f"| {r['scenario']} | {r['engine']} | {checks} | {r['steps']} | {slip} | {tr} | {mn} |")
    return head + "\n".join(out) + "\n"


def main(markdown_only: bool = False, workers: int = 2) -> int:
    root = os.getcwd() if os.path.isdir("scenarios") else ROOT
    jobs = [(p, e) for p in scenarios(root) for e in ENGINES]
    t0 = time.time()
    with ProcessPoolExecutor(workers) as ex:
        rows = list(ex.map(outcome, *zip(*jobs)))
    print(markdown(rows), end="")
    if not markdown_only:
        print(f"\n{len(rows)} runs, {time.time() - t0:.0f} s wall ({workers} processes); "
              + ", ".join(f"{r['scenario']}/{r['engine']} {r['wall_s']:.0f} s" for r in rows))
    return 0
