"""Geometric retargeting (thesis §4.2, (4.1)–(4.2)) of a CMU recording onto hrp2c from Python.

    python py/examples/retarget.py [CLIP] [STRIDE]

prints the error per body (position RMS / max in m, angle RMS in rad) and the time per frame;
CLIP (default 02_05.bvh) is looked up in ``osid.imitation.mocap_dir()`` ($OSID_MOCAP_DIR); it may
be a C3D file whose markers are named after the CMU nodes (z up).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import osid
from osid import imitation

ROOT = Path(__file__).resolve().parents[2]


def hrp2c() -> osid.Model:
    return osid.Model.from_urdf(str(ROOT / "robots" / "hrp2c" / "hrp2c.urdf"), free_flyer=True, package_dirs=[str(ROOT / "robots")])


def main(clip: str = "02_05.bvh", stride: int = 4) -> dict:
    t0 = time.perf_counter()
    r = imitation.retarget(hrp2c(), clip, stride=stride)
    dt = time.perf_counter() - t0
    print(f"{clip}: {len(r['q'])} frames every {stride}, scale {r['scale']:.3f}, {1e3 * dt / len(r['q']):.2f} ms per frame")
    for b in r["bodies"]:
        pos = "" if b["position_rms"] is None else f"position rms {b['position_rms']:.3f} max {b['position_max']:.3f} m"
        ang = "" if b["angle_rms"] is None else f"angle rms {b['angle_rms']:.2f} rad"
        print(f"  {b['node']:<13} -> {b['frame']:<12} {pos} {ang}")
    return r


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "02_05.bvh", int(sys.argv[2]) if len(sys.argv) > 2 else 4)
