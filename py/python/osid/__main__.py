"""``python -m osid run SCENARIO [--backend native|rapier|mujoco] [--out run.mcap] [--force]
[--duration S] [--formulation F] [--mode M] [--seed N] [--quiet]``: a scenario closed loop with the summary
printed and exit code 1 when a check failed, as the Rust CLI's ``osid run``, with MuJoCo as a
backend too (``osid.run_scenario``). ``python -m osid plot run.mcap [--out DIR] [--only
NAMES]`` writes the figures of a run log as SVG (``osid.plot``, the Rust figures of ``osid
plot``). ``python -m osid engine-table`` prints the README's table
of scenarios × engines (``osid.engine_table``). ``python -m osid sweep SWEEP.toml [--executor
local|ray]`` runs a robustness sweep (``osid.sweep``). ``python -m osid recover CUT.mcap
FIXED.mcap`` re-indexes a log cut by a crash (``osid.capture.recover``)."""
from __future__ import annotations

import argparse
import sys


def _run(args: argparse.Namespace) -> int:
    from . import OsidError, run_scenario

    options = {k: v for k, v in (("duration", args.duration), ("formulation", args.formulation), ("mode", args.mode),
                                 ("seed", args.seed)) if v is not None}
    try:
        res = run_scenario(args.scenario, backend=args.backend, out=args.out, force=args.force, progress=not args.quiet, **options)
    except (OsidError, ImportError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(res["report"], end="")
    return 0 if res["passed"] else 1


def _recover(args: argparse.Namespace) -> int:
    from . import OsidError
    from .capture import recover

    try:
        r = recover(args.src, args.dst)
    except OsidError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    why = f" ({args.src} was cut: {r['stop_reason']})" if r["stop_reason"] else ""
    last = "no messages" if r["last_t"] is None else f"up to t = {r['last_t']:.3f} s"
    print(f"{args.dst}: {r['messages']} messages on {r['channels']} channels, {last}{why}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m osid")
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scenario closed loop")
    r.add_argument("scenario")
    r.add_argument("--backend", default=None, help="native, rapier or mujoco (default: the scenario's)")
    r.add_argument("--out", "-o", default=None)
    r.add_argument("--force", "-f", action="store_true")
    r.add_argument("--duration", type=float, default=None)
    r.add_argument("--formulation", default=None, help="reduced, full or reduced_explicit_force (default: the scenario's)")
    r.add_argument("--mode", default=None, help="torque or kinematic (default: the scenario's)")
    r.add_argument("--seed", type=int, default=None, help="reseed the scene's random generators (overrides [scene] seed)")
    r.add_argument("--quiet", "-q", action="store_true")
    sub.add_parser("sweep", help="run a robustness sweep (python -m osid sweep --help)", add_help=False)
    sub.add_parser("plot", help="figures of a run log as SVG (python -m osid plot --help)", add_help=False)
    t = sub.add_parser("engine-table", help="run every committed scenario in every engine; print the table")
    t.add_argument("--markdown", action="store_true", help="only the table")
    rc = sub.add_parser("recover", help="re-index a log cut by a crash, so that seeking MCAP readers open it")
    rc.add_argument("src", help="the cut log")
    rc.add_argument("dst", help="the complete, indexed copy to write")
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["plot"]:
        from . import OsidError
        from .plot import main as plot

        try:
            return plot(argv[1:])
        except OsidError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    if argv[:1] == ["sweep"]:
        from .sweep import SweepError, main as sweep

        try:
            return sweep(argv[1:])
        except (SweepError, ImportError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    args = ap.parse_args(argv)
    if args.command == "run":
        return _run(args)
    if args.command == "recover":
        return _recover(args)
    from .engine_table import main as table

    return table(markdown_only=args.markdown)


if __name__ == "__main__":
    sys.exit(main())
