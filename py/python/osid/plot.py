"""Figures of an osid run log (MCAP), in the style of the thesis figures, as SVG files.

    python -m osid plot run.mcap --out DIR [--only joints,forces,com,timing]

or ``osid.plot.render(path_or_log, out_dir)`` / ``osid.plot.main([...])``. The figures are drawn
by the extension (osid-capture's Rust figures, the same code as the CLI's ``osid plot``); there
is no Python plotting code and no matplotlib. Figures (``FIGURES``):

- ``joints.svg``: normalized joint positions (q − lower)/(upper − lower), limit lines at 0 and 1,
  limit events marked (thesis Fig. 4.3);
- ``forces.svg``: vertical contact forces, controller (solid) and simulator (dashed), m·g, contact
  changes (Fig. 4.4);
- ``com.svg``: CoM and capture-point ground traces with the support polygons (Fig. 4.41);
- ``timing.svg``: compute time per tick against the 4.5 ms budget (Fig. 4.6);
- ``walking.svg``, ``swing.svg``: a walk's footprints, CoM and ZMP, and the swing feet (Fig. 4.34);
- ``stepping.svg``: a capture-point step (``[stepping]``, §4.5.2).
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Dict, Optional, Sequence

from ._osid import figure_names, render_figures

FIGURES = tuple(figure_names())

__all__ = ["render", "main", "FIGURES"]


def _path(log: Any) -> str:
    """The file of a run log given as a path or as an ``osid.capture.Log``."""
    return os.fspath(log.path if hasattr(log, "path") else log)


def render(log: Any, out_dir: str, only: Optional[Sequence[str]] = None, dpi: Optional[int] = None) -> Dict[str, str]:
    """Write ``<name>.svg`` into ``out_dir`` for each figure (all, or ``only``) that the log
    (a path or an ``osid.capture.Log``) has data for; returns name → path. ``dpi`` is accepted
    for the callers of the PNG version and ignored (SVG)."""
    only = list(only) if only else None
    bad = [n for n in only or () if n not in FIGURES]
    if bad:
        raise ValueError(f"unknown figure {bad[0]!r} (one of {', '.join(FIGURES)})")
    return render_figures(_path(log), os.fspath(out_dir), only)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line: ``run.mcap [--out DIR] [--only joints,forces,com,timing]``; 0 if a figure
    was written."""
    ap = argparse.ArgumentParser(prog="python -m osid plot", description="Figures of an osid run log (MCAP), as SVG.")
    ap.add_argument("log", help="run log (.mcap)")
    ap.add_argument("--out", "-o", default=".", help="output folder (default: .)")
    ap.add_argument("--only", default=None, help=f"comma-separated subset of {','.join(FIGURES)}")
    a = ap.parse_args(argv)
    only = [s.strip() for s in a.only.split(",") if s.strip()] if a.only else None
    bad = [s for s in only or () if s not in FIGURES]
    if bad:
        ap.error(f"unknown figure(s) {', '.join(bad)} (choose from {', '.join(FIGURES)})")
    if not os.path.isfile(a.log):
        print(f"{a.log}: no such file", file=sys.stderr)
        return 2
    written = render(a.log, a.out, only)
    for name in only or FIGURES:
        print(written.get(name, f"{name}: no data, skipped"))
    return 0 if written else 1


if __name__ == "__main__":
    sys.exit(main())
