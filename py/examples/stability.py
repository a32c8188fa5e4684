"""CHIMP's tools (thesis §4.6, ``osid.stability``) on hrp2c postures from closed-loop runs in the
native simulator: standing (reach.toml at 0.3 s), seated (armchair.toml at its end) and on the
ladder (ladder.toml at 6 s). For each: the support polygon of the plant's sensed contact points
(ground projection), the CoM's static margin (4.22), the most stable point by the LP and by the
gradient method (4.23)–(4.24), the mobility (4.10) against ``nv − rank J_c``, and the M-stop
bounds (4.17), (4.21).

    python py/examples/stability.py [standing|armchair|ladder]
"""
from __future__ import annotations

import os
import sys
from collections import defaultdict

import numpy as np

import osid
from osid import stability as st

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
POSTURES = {"standing": ("reach.toml", 0.3), "armchair": ("armchair.toml", None), "ladder": ("ladder.toml", 6.0)}


def posture(name: str) -> dict:
    """The tools' numbers for one posture (a dict, printed by main)."""
    file, t = POSTURES[name]
    s = osid.Session(os.path.join(ROOT, "scenarios", file), duration=t, keep_history=False)
    s.advance()
    bodies = defaultdict(list)
    for c in s.sensed_contacts():
        if np.linalg.norm(c["force"]) > 1.0:
            bodies[c["body"]].append(c["point"])
    pts = [p[:2] for ps in bodies.values() for p in ps]
    model = osid.Model.from_urdf(os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), free_flyer=True)
    com = osid.center_of_mass(model, model.create_data(), s.q)
    ground = min(p[2] for ps in bodies.values() for p in ps)
    welds = [b for b, ps in bodies.items() if len(ps) >= 3]
    points = [b for b, ps in bodies.items() if len(ps) < 3 for _ in ps]
    out = {
        "time": s.time,
        "points": len(pts),
        "bodies": len(bodies),
        "margin": st.margin(pts, com[:2]),
        "lp": st.chebyshev_centre(pts),
        "gradient": st.gradient_balance_point(pts),
        "mobility": st.posture_mobility(model, s.q, welds=welds, points=points),
    }
    if out["margin"] >= 0:
        z0 = com[2] - ground
        out["forward"] = st.speed_limit(pts, com[:2], z0, [1.0, 0.0])
        out["backward"] = st.speed_limit(pts, com[:2], z0, [-1.0, 0.0])
        out["acceleration"] = st.acceleration_limit(com[0] - min(p[0] for p in pts), z0)
    return out


def main(names: list[str]) -> None:
    for name in names or list(POSTURES):
        r = posture(name)
        m = r["mobility"]
        print(f"{name} at t = {r['time']:.2f} s: {r['points']} sensed points on {r['bodies']} bodies, CoM margin {1e3 * r['margin']:.1f} mm")
        print(f"  most stable point: LP {1e3 * r['lp']['margin']:.1f} mm ({r['lp']['iterations']} iterations), "
              f"gradient {1e3 * r['gradient']['margin']:.1f} mm ({r['gradient']['iterations']} iterations)")
        print(f"  mobility: Grübler {m['grubler']}, nv − rank J_c = {m['instantaneous']}")
        if "forward" in r:
            print(f"  M-stop: forward {r['forward']:.3f} m/s, backward {r['backward']:.3f} m/s, ẍ_max {r['acceleration']:.2f} m/s²")


if __name__ == "__main__":
    main(sys.argv[1:])
