"""Figures of an osid run log (MCAP), in the style of the thesis figures.

    python plot.py run.mcap --out DIR [--only joints,forces,com,timing] [--dpi 100]

or ``osid.plot.main([...])`` / ``osid.plot.render(Log(path), out_dir)``. Works as ``osid.plot`` and
as a standalone script next to ``capture.py``. Matplotlib is used through ``Figure`` objects and
the Agg canvas only (no pyplot, the global backend is not touched). Figures:

- ``joints.png``: normalized joint positions (q − lower)/(upper − lower), limit lines at 0 and 1,
  limit events marked (thesis Fig. 4.3);
- ``forces.png``: vertical contact forces, controller (solid) and simulator (dashed), m·g, contact
  changes (Fig. 4.4);
- ``com.png``: CoM and capture-point ground traces with the support polygon at the start, the end
  and each contact change (Fig. 4.41);
- ``timing.png``: compute time per tick against the 4.5 ms budget (Fig. 4.6);
- ``walking.png``, ``swing.png``: a walk's footprints, CoM and ZMP, and the swing feet (Fig. 4.34);
- ``stepping.png``: a capture-point step (``[stepping]``, §4.5.2): the real, extended and new
  support polygons, the CoM and CP traces with lift-off and touchdown, top view and x over time
  (Fig. 4.41).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from matplotlib.figure import Figure
from matplotlib import colormaps
from matplotlib.cm import ScalarMappable
from matplotlib.colors import ListedColormap, Normalize
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
from matplotlib.transforms import blended_transform_factory

try:
    from . import capture
except ImportError:  # run as a script next to capture.py
    import capture  # type: ignore[no-redef]

G = 9.81
BUDGET_US = 4500.0  # the thesis' control period budget (4.5 ms)
FIGSIZE = (10.0, 5.0)
MAX_PROMINENT = 6  # joints drawn prominently when there are many
FIGURES = ("joints", "forces", "com", "timing", "walking", "swing", "stepping")

__all__ = ["render", "main", "plot_joints", "plot_forces", "plot_com", "plot_timing", "plot_walking", "plot_swing", "plot_stepping", "FIGURES"]


# ------------------------------------------------------------------------------- helpers
def _title(log: "capture.Log", what: str) -> str:
    m = log.model()
    robot = m.get("robot") or "robot"
    scene = m.get("scenario") or m.get("scene")
    if isinstance(scene, dict):
        scene = scene.get("name") or scene.get("scenario")
    if not scene:
        scene = os.path.splitext(os.path.basename(log.path))[0]
    return f"{robot} · {scene} — {what}" + (" (truncated log)" if log.truncated else "")


def _figure() -> Figure:
    fig = Figure(figsize=FIGSIZE)
    return fig


def _legend(ax, n_entries: int) -> None:
    if n_entries > 7:
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)
    else:
        ax.legend(loc="best", fontsize=8, framealpha=0.85)


def _us(x: float) -> str:
    return f"{x / 1000:.2f} ms" if x >= 1000 else f"{x:.0f} µs"


def _finish(fig: Figure, ax, log: "capture.Log", what: str) -> Figure:
    """Title, grid, legend and layout of a one-axes figure."""
    fig.suptitle(_title(log, what), fontsize=11)
    ax.grid(alpha=0.3)
    _legend(ax, len(ax.get_legend_handles_labels()[1]))
    fig.tight_layout()
    return fig


def _event_lines(ax, events: List[dict], kinds: Sequence[str], label: str) -> float:
    """Grey vertical lines at the events of ``kinds``, ``+name`` (…_added) or ``−name`` written at
    the top of the axes (events of the same tick share one label; names are left out past 40
    lines); one legend entry ``label``. Returns the fraction of the axes height the labels need."""
    groups: List[List[Any]] = []  # [t, [texts]]
    for e in events:
        if e.get("kind") not in kinds:
            continue
        text = ("+" if e["kind"].endswith("added") else "−") + str(e.get("name", ""))
        if groups and abs(groups[-1][0] - float(e["t"])) < 1e-6:
            groups[-1][1].append(text)
        else:
            groups.append([float(e["t"]), [text]])
    tr = blended_transform_factory(ax.transData, ax.transAxes)
    longest = 0
    for k, (t, texts) in enumerate(groups):
        ax.axvline(t, color="0.35", lw=0.9, ls="-.", alpha=0.8, label=label if k == 0 else None)
        if len(groups) <= 40:
            text = " ".join(texts)
            longest = max(longest, len(text))
            ax.text(t, 0.99, text + " ", transform=tr, rotation=90, va="top", ha="right", fontsize=7,
                    color="0.25")
    return min(0.45, 0.014 * (longest + 1) + 0.02) if longest else 0.0


# ------------------------------------------------------------------------------- joints
def plot_joints(log: "capture.Log") -> Optional[Figure]:
    """Normalized joint positions with the limits and the limit events (None without data)."""
    js = log.json("/joint_states")
    if not js:
        return None
    names: List[str] = []
    for _, m in js:
        for n in m.get("name", []):
            if n not in names:
                names.append(n)
    col = {n: i for i, n in enumerate(names)}
    t = np.array([tt for tt, _ in js])
    q = np.full((len(js), len(names)), np.nan)
    for i, (_, m) in enumerate(js):
        for n, x in zip(m.get("name", []), m.get("position", [])):
            if x is not None:
                q[i, col[n]] = x
    limits = {}
    for j in log.model().get("joints", []):
        lo, hi = j.get("lower"), j.get("upper")
        if lo is not None and hi is not None and np.isfinite(lo) and np.isfinite(hi) and hi > lo:
            limits[j["name"]] = (float(lo), float(hi))
    shown = [n for n in names if n in limits]
    if not shown:
        return None
    qn = {n: (q[:, col[n]] - limits[n][0]) / (limits[n][1] - limits[n][0]) for n in shown}
    margin = {n: float(np.nanmin(np.minimum(qn[n], 1 - qn[n]))) if np.isfinite(qn[n]).any() else np.inf
              for n in shown}
    limit_events = [e for e in log.events() if e.get("kind") == "limit"]
    if len(shown) <= MAX_PROMINENT + 2:
        prominent = list(shown)
    else:
        by_margin = sorted(shown, key=lambda n: margin[n])
        prominent = [n for n in by_margin if any(e.get("name") == n for e in limit_events)][:MAX_PROMINENT]
        prominent += [n for n in by_margin if n not in prominent][: MAX_PROMINENT - len(prominent)]
    faint = [n for n in shown if n not in prominent]

    fig = _figure()
    ax = fig.add_subplot()
    ax.axhspan(1, 10, color="tab:red", alpha=0.07, lw=0)
    ax.axhspan(-10, 0, color="tab:red", alpha=0.07, lw=0)
    for k, n in enumerate(faint):
        ax.plot(t, qn[n], color="0.55", lw=0.7, alpha=0.45,
                label=f"{len(faint)} other joints" if k == 0 else None)
    colors = colormaps["tab10"].colors
    color_of = {}
    for k, n in enumerate(sorted(prominent, key=lambda n: margin[n])):
        color_of[n] = colors[k % len(colors)]
        ax.plot(t, qn[n], color=color_of[n], lw=1.6, label=f"{n} (min. margin {margin[n]:.1%} of range)")
    ax.axhline(0, color="k", lw=1.1, ls="--")
    ax.axhline(1, color="k", lw=1.1, ls="--")
    tr = blended_transform_factory(ax.transAxes, ax.transData)
    ax.text(0.005, 1, "upper limit", transform=tr, va="bottom", fontsize=8)
    ax.text(0.005, 0, "lower limit", transform=tr, va="top", fontsize=8)
    labelled = False
    for e in limit_events:
        n = e.get("name")
        te = float(e["t"])
        if n in qn and np.isfinite(qn[n]).any():
            ok = np.isfinite(qn[n])
            y = float(np.interp(te, t[ok], qn[n][ok]))
        else:
            y = 1.0
        ax.plot([te], [y], ls="none", marker="X", ms=9, mfc=color_of.get(n, "tab:red"), mec="k", mew=0.8,
                label=None if labelled else "limit event", zorder=5)
        labelled = True
    finite = np.concatenate([v[np.isfinite(v)] for v in qn.values()])
    lo = min(-0.05, float(finite.min()) - 0.03) if finite.size else -0.05
    hi = max(1.05, float(finite.max()) + 0.03) if finite.size else 1.05
    ax.set_ylim(lo, hi)
    ax.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + 1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("normalized position (q − lower)/(upper − lower) [–]")
    skipped = len(names) - len(shown)
    fig.suptitle(_title(log, "joint positions within their limits"), fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False,  # outside
              title=f"{len(shown)} joints" + (f" ({skipped} without limits not shown)" if skipped else ""),
              title_fontsize=8)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------------- forces
def _names(msgs, key: str) -> List[str]:
    out: List[str] = []
    for _, m in msgs:
        for n in (m.get(key) or {}):
            if n not in out:
                out.append(n)
    return out


def _match(body: str, tb: np.ndarray, fb: np.ndarray, ctrl: Dict[str, tuple]) -> Optional[str]:
    """The controller contact a simulator body belongs to: same name, one name inside the other,
    else the contact whose fz it follows (RMS difference under half the contact's RMS force)."""
    for c in ctrl:
        if c == body:
            return c
    for c in ctrl:
        if c in body or body in c:
            return c
    best, best_err = None, np.inf
    for c, (tc, fc) in ctrl.items():
        if len(tc) != len(tb) or not np.allclose(tc, tb):
            continue
        both = np.isfinite(fc) & np.isfinite(fb)
        if both.sum() < 2 or np.isfinite(fc).sum() != both.sum():
            continue
        err = float(np.sqrt(np.mean((fc[both] - fb[both]) ** 2)))
        if err < 0.5 * float(np.sqrt(np.mean(fc[both] ** 2))) and err < best_err:
            best, best_err = c, err
    return best


def plot_forces(log: "capture.Log") -> Optional[Figure]:
    """Vertical force per contact: controller (solid), simulator (dashed), m·g and contact events."""
    msgs = log.json("/contacts")
    if not msgs:
        return None
    ctrl, sim = _names(msgs, "controller"), _names(msgs, "sim")
    if not ctrl and not sim:
        return None
    fig = _figure()
    ax = fig.add_subplot()
    colors = colormaps["tab10"].colors
    color_of = {c: colors[i % len(colors)] for i, c in enumerate(ctrl)}
    series = {c: log.series("/contacts", f'controller."{c}".fz', fill=True) for c in ctrl}
    total = None
    for c, (t, fz) in series.items():
        ax.plot(t, fz, color=color_of[c], lw=1.5, label=f"{c} (controller)")
        total = np.nan_to_num(fz) if total is None else total + np.nan_to_num(fz)
    if total is not None and len(ctrl) > 1:
        ax.plot(t, total, color="k", lw=0.8, alpha=0.5, label="sum (controller)")
    k = len(ctrl)
    for b in sim:
        tb, fz = log.series("/contacts", f'sim."{b}".fz', fill=True)
        c = _match(b, tb, fz, series)
        if c is None:
            color_of[b] = colors[k % len(colors)]
            k += 1
        ax.plot(tb, fz, color=color_of[c or b], lw=1.2, ls="--", label=f"{b} (simulator)")
    mass = log.model().get("mass")
    if mass:
        ax.axhline(mass * G, color="k", lw=1.0, ls=":", label=f"m·g = {mass * G:.0f} N")
    ymin, ymax = ax.get_ylim()
    ymin = min(ymin, -0.03 * ymax)
    frac = _event_lines(ax, log.events(), ("contact_added", "contact_removed"), "contact change (+ added, − removed)")
    ax.set_ylim(ymin, ymax + (ymax - ymin) * frac / (1 - frac))  # room for the event names
    ax.set_xlabel("time [s]")
    ax.set_ylabel("vertical force f$_z$ [N]")
    return _finish(fig, ax, log, "vertical contact forces")


# ------------------------------------------------------------------------------- CoM / CP
def plot_com(log: "capture.Log") -> Optional[Figure]:
    """CoM and CP ground traces (x–y) with the support polygon at the start, the end and each
    contact change (the polygon of the tick after the event's)."""
    st = log.json("/state")
    if not st:
        return None
    t, com = log.series("/state", "com")
    if com.ndim != 2 or len(t) == 0:
        return None
    tc, cp = log.series("/state", "cp")
    fig = _figure()
    ax = fig.add_subplot()
    # support polygons
    tp = np.array([tt for tt, _ in st])
    polys = [m.get("support_polygon") for _, m in st]
    have = [i for i, p in enumerate(polys) if p]
    if have:
        picks = [have[0]]
        for e in log.events():
            if e.get("kind") in ("contact_added", "contact_removed"):
                i = min(int(np.searchsorted(tp, float(e["t"]), "left")) + 1, len(tp) - 1)
                cand = [j for j in have if j >= i]
                if cand:
                    picks.append(cand[0])
        picks.append(have[-1])
        kept: List[int] = []
        for i in sorted(set(picks)):  # drop a polygon identical to the one drawn before it
            if not kept or np.shape(polys[i]) != np.shape(polys[kept[-1]]) or not np.allclose(polys[i], polys[kept[-1]]):
                kept.append(i)
        picks = kept
        cmap = ListedColormap(colormaps["viridis"](np.linspace(0, 0.85, 256)))  # no pale yellow
        span = max(tp[have[-1]] - tp[have[0]], 1e-9)
        few = len(picks) <= 8  # one legend entry per polygon, else a colour bar
        for k, i in enumerate(picks):
            p = np.asarray(polys[i], dtype=float)[:, :2]
            loop = np.vstack([p, p[:1]])
            c = cmap((tp[i] - tp[have[0]]) / span)
            ax.fill(p[:, 0], p[:, 1], color=c, alpha=0.07, lw=0)
            label = f"support polygon, t = {tp[i]:.2f} s" if few else ("support polygon" if k == 0 else None)
            ax.plot(loop[:, 0], loop[:, 1], color=c, lw=1.4, label=label)
        if not few:
            sm = ScalarMappable(Normalize(tp[have[0]], tp[have[0]] + span), cmap)
            fig.colorbar(sm, ax=ax, label="support polygon time [s]", pad=0.01)
    ax.plot(com[:, 0], com[:, 1], color="k", lw=1.6, label="CoM")
    if cp.ndim == 2 and len(tc):
        ax.plot(cp[:, 0], cp[:, 1], color="tab:red", lw=1.0, alpha=0.9, label="capture point")
    ax.plot(com[0, 0], com[0, 1], "o", color="w", mec="k", ms=7, label=f"CoM start (t = {t[0]:.2f} s)")
    ax.plot(com[-1, 0], com[-1, 1], "s", color="k", mec="k", ms=6, label=f"CoM end (t = {t[-1]:.2f} s)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return _finish(fig, ax, log, "CoM and capture point on the ground")


# ------------------------------------------------------------------------------- walking
def _footprints(walk: List[tuple]) -> List[np.ndarray]:
    """The distinct footprints the feet stood on (the first two footsteps of each tick)."""
    seen: List[tuple] = []
    out = []
    for _, m in walk:
        l, w = m.get("foot_size", [0.0, 0.0])
        for side, x, y, yaw in m.get("footsteps", [])[:2]:
            key = (round(x, 3), round(y, 3), round(yaw, 2))
            if key in seen:
                continue
            seen.append(key)
            c, s = np.cos(yaw), np.sin(yaw)
            pts = [(x + c * a - s * b, y + s * a + c * b) for a, b in
                   ((l / 2, w / 2), (-l / 2, w / 2), (-l / 2, -w / 2), (l / 2, -w / 2), (l / 2, w / 2))]
            out.append(np.array(pts))
    return out


def plot_walking(log: "capture.Log") -> Optional[Figure]:
    """Top view of a walk: the footprints the feet stood on, the CoM and the ZMP, planned by the
    pattern generator (dashed) and measured (the CoM of the state, the ZMP of the simulator's
    contact forces)."""
    walk = log.json("/walking")
    if not walk:
        return None
    fig = _figure()
    ax = fig.add_subplot()
    for k, p in enumerate(_footprints(walk)):
        ax.fill(p[:, 0], p[:, 1], color="0.6", alpha=0.15, lw=0)
        ax.plot(p[:, 0], p[:, 1], color="0.35", lw=0.9, label="footprints" if k == 0 else None)
    cr = np.array([m["com_ref"] for _, m in walk])
    zr = np.array([m["zmp_ref"] for _, m in walk])
    _, com = log.series("/state", "com")
    zmp = np.array([m["zmp"][:2] for _, m in log.json("/state") if m.get("zmp")])
    if len(zmp):
        ax.plot(zmp[:, 0], zmp[:, 1], color="tab:blue", lw=0.6, alpha=0.6, label="ZMP (simulator)")
    ax.plot(zr[:, 0], zr[:, 1], "--", color="navy", lw=1.0, label="ZMP (planned)")
    if com.ndim == 2 and len(com):
        ax.plot(com[:, 0], com[:, 1], color="k", lw=1.6, label="CoM (measured)")
    ax.plot(cr[:, 0], cr[:, 1], "--", color="tab:green", lw=1.2, label="CoM (planned)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    return _finish(fig, ax, log, "walking: footprints, CoM and ZMP")


def plot_swing(log: "capture.Log") -> Optional[Figure]:
    """Side view of the swing feet: the height of the swinging sole against its planned profile
    (the two interpolation stages tracked exactly), as in the thesis's Fig. 4.34."""
    walk = [(t, m) for t, m in log.json("/walking") if m.get("swing") is not None]
    if not walk:
        return None
    t = np.array([tt for tt, _ in walk])
    z = np.array([m["swing"][2] for _, m in walk])
    zr = np.array([m["swing_ref"][2] for _, m in walk])
    gap = np.concatenate([[False], np.diff(t) > 0.0015])  # a new step starts
    z[gap], zr[gap] = np.nan, np.nan
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(t, zr, "--", color="tab:green", lw=1.2, label="planned")
    ax.plot(t, z, color="k", lw=1.2, label="measured")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("swing sole height [m]")
    return _finish(fig, ax, log, "walking: swing feet")


# ------------------------------------------------------------------------------- timing
def plot_timing(log: "capture.Log") -> Optional[Figure]:
    """Compute time per tick (total, solve, formulation, rbd) against the 4.5 ms budget."""
    t, total = log.series("/controller", "timings.total_us")
    if len(t) == 0:
        return None
    parts = [("solve", "tab:blue"), ("formulation", "tab:orange"), ("rbd", "tab:purple")]
    fig = _figure()
    ax = fig.add_subplot()
    allv = [total]
    for name, c in parts:
        tt, v = log.series("/controller", f"timings.{name}_us")
        if len(tt):
            ax.plot(tt, v, color=c, lw=0.8, alpha=0.85, label=f"{name} (median {_us(float(np.median(v)))})")
            allv.append(v)
    med, mx = float(np.median(total)), float(np.max(total))
    ax.plot(t, total, color="k", lw=1.0, label=f"total (median {_us(med)}, max {_us(mx)})", zorder=3)
    v = np.concatenate(allv)
    pos = v[np.isfinite(v) & (v > 0)]
    log_scale = pos.size > 0 and pos.max() / max(pos.min(), 1e-3) > 30
    if log_scale:
        ax.set_yscale("log")
    ymax = float(pos.max()) if pos.size else mx
    top = ymax
    if BUDGET_US <= (20 if log_scale else 1.5) * ymax:
        ax.axhline(BUDGET_US, color="tab:red", lw=1.2, ls="--", label="4.5 ms budget (thesis)")
        top = max(top, BUDGET_US)
    else:
        ax.plot([], [], ls="none", label=f"4.5 ms budget (thesis) above the axis: max total = {mx / BUDGET_US:.1%} of it")
    room = 0.72  # the data in the lower 72 % of the axes, the legend above
    if log_scale:
        lo = float(pos.min()) / 1.3
        ax.set_ylim(lo, 10 ** (np.log10(lo) + (np.log10(top * 1.15) - np.log10(lo)) / room))
        ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
    else:
        ax.set_ylim(0, top * 1.05 / room)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("compute time per tick [µs]")
    fig.suptitle(_title(log, f"controller compute time ({len(t)} ticks)"), fontsize=11)
    ax.grid(alpha=0.3, which="both" if log_scale else "major")
    ax.legend(loc="upper left", ncol=2, fontsize=8, framealpha=0.85)
    fig.tight_layout()
    return fig


def _stepping_events(log: "capture.Log") -> Tuple[Optional[Dict[str, Any]], Optional[float], Optional[Dict[str, Any]], Optional[float]]:
    """The capture-point step's logged polygons and times: ({real, extended}, lift-off time,
    {support, cp_margin} at touchdown, touchdown time)."""
    polys = lift = land = t_land = None
    for e in log.events():
        if e.get("kind") != "phase":
            continue
        if e.get("name") == "stepping polygons":
            polys = json.loads(e["detail"])
        elif e.get("name") == "step lift-off":
            lift = float(e["t"])
        elif e.get("name") == "step touchdown":
            land, t_land = json.loads(e["detail"]), float(e["t"])
    return polys, lift, land, t_land


def plot_stepping(log: "capture.Log") -> Optional[Figure]:
    """Capture-point stepping (§4.5.2, the analogue of the thesis's Fig. 4.41): top view of the
    real and extended support polygons, the support after the step, the CoM and capture-point
    traces with lift-off and touchdown marked; and the CoM's and CP's x over time against the
    polygons' front edges."""
    polys, lift, land, t_land = _stepping_events(log)
    if polys is None:
        return None
    t, com = log.series("/state", "com")
    tc, cp = log.series("/state", "cp")
    if com.ndim != 2 or cp.ndim != 2 or len(t) == 0:
        return None
    fig = Figure(figsize=(FIGSIZE[0] * 1.5, FIGSIZE[1]))
    top, side = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    shapes = [("real support polygon", polys["real"], "tab:blue", "-"), ("extended polygon", polys["extended"], "tab:orange", "--")]
    if land:
        shapes.append(("support after the step", land["support"], "tab:green", "-"))
    for label, p, c, ls in shapes:
        q = np.asarray(p, dtype=float)
        loop = np.vstack([q, q[:1]])
        top.fill(q[:, 0], q[:, 1], color=c, alpha=0.06, lw=0)
        top.plot(loop[:, 0], loop[:, 1], ls, color=c, lw=1.3, label=label)
    top.plot(com[:, 0], com[:, 1], color="k", lw=1.6, label="CoM")
    top.plot(cp[:, 0], cp[:, 1], color="tab:red", lw=1.0, label="capture point")
    for tt, mark, name in ((lift, "^", "lift-off"), (t_land, "v", "touchdown")):
        if tt is None:
            continue
        i = min(int(np.searchsorted(tc, tt)), len(tc) - 1)
        top.plot(cp[i, 0], cp[i, 1], mark, color="tab:red", ms=8, label=f"CP at {name} ({tt:.2f} s)")
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title("top view", fontsize=10)
    top.grid(alpha=0.3)
    top.legend(fontsize=7, loc="best")
    front = lambda p: float(np.max(np.asarray(p, dtype=float)[:, 0]))
    t_end = float(t[-1])
    t_sw = t_land if t_land is not None else t_end
    side.plot([0.0, t_sw], [front(polys["real"])] * 2, color="tab:blue", lw=1.2, label="real support, front edge")
    side.plot([0.0, t_sw], [front(polys["extended"])] * 2, "--", color="tab:orange", lw=1.2, label="extended polygon, front edge")
    if land:
        side.plot([t_sw, t_end], [front(land["support"])] * 2, color="tab:green", lw=1.2, label="support after the step, front edge")
    side.plot(t, com[:, 0], color="k", lw=1.6, label="CoM x")
    side.plot(tc, cp[:, 0], color="tab:red", lw=1.0, label="capture point x")
    for tt, name in ((lift, "lift-off"), (t_land, "touchdown")):
        if tt is not None:
            side.axvline(tt, color="0.4", ls=":", lw=1.0)
            side.annotate(f"{name}\n{tt:.2f} s", (tt, side.get_ylim()[1]), fontsize=7, ha="left", va="top")
    side.set_xlabel("t [s]")
    side.set_ylabel("x [m]")
    side.set_title("forward (x) over time", fontsize=10)
    side.grid(alpha=0.3)
    side.legend(fontsize=7, loc="lower right")
    fig.suptitle(_title(log, "capture-point stepping"), fontsize=11)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------------- driver
PLOTTERS: Dict[str, Callable[["capture.Log"], Optional[Figure]]] = {
    "joints": plot_joints, "forces": plot_forces, "com": plot_com, "timing": plot_timing,
    "walking": plot_walking, "swing": plot_swing, "stepping": plot_stepping}


def render(log: "capture.Log", out_dir: str, only: Optional[Sequence[str]] = None, dpi: int = 100
           ) -> Dict[str, str]:
    """Write ``<name>.png`` for each figure (all, or ``only``) that has data; returns name → path."""
    os.makedirs(out_dir, exist_ok=True)
    written = {}
    for name in only or FIGURES:
        if name not in PLOTTERS:
            raise ValueError(f"unknown figure {name!r} (one of {', '.join(FIGURES)})")
        fig = PLOTTERS[name](log)
        if fig is None:
            continue
        path = os.path.join(out_dir, f"{name}.png")
        fig.savefig(path, dpi=dpi)
        written[name] = path
    return written


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command line: ``plot.py run.mcap --out DIR [--only joints,forces,com,timing] [--dpi N]``."""
    ap = argparse.ArgumentParser(description="Figures of an osid run log (MCAP).")
    ap.add_argument("log", help="run log (.mcap)")
    ap.add_argument("--out", default=".", help="output folder (default: .)")
    ap.add_argument("--only", default=None, help=f"comma-separated subset of {','.join(FIGURES)}")
    ap.add_argument("--dpi", type=int, default=100)
    a = ap.parse_args(argv)
    only = [s.strip() for s in a.only.split(",") if s.strip()] if a.only else None
    if only:
        bad = [s for s in only if s not in PLOTTERS]
        if bad:
            ap.error(f"unknown figure(s) {', '.join(bad)} (choose from {', '.join(FIGURES)})")
    log = capture.Log(a.log)
    if log.truncated:
        print(f"{a.log}: truncated log (no footer), using what could be read", file=sys.stderr)
    written = render(log, a.out, only, a.dpi)
    for name in only or FIGURES:
        print(written.get(name, f"{name}: no data, skipped"))
    return 0 if written else 1


if __name__ == "__main__":
    sys.exit(main())
