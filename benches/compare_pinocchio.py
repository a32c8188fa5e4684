#!/usr/bin/env python3
"""Times Pinocchio (4.1, from Python) and osid on the same models (hrp2c, TALOS, Romeo) and the same
configurations (q_k = osid.random_configuration(model, seed=k), k < 32, exactly what the Rust bench
uses), in one run, and prints the ratios osid/Pinocchio.

Three columns per algorithm:
  pin/py    Pinocchio called from Python (median per call, loop overhead included, as the anchors);
  osid/py   osid called from Python the same way (same overhead: the fair like-for-like ratio);
  osid/rs   osid natively (criterion median, `cargo bench -p osid-benches --bench rbd`).

Usage: .venv/bin/python benches/compare_pinocchio.py [--skip-cargo] [--reps N]
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np
import pinocchio as pin

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "python"))
import osid  # noqa: E402
from conftest import robot_paths  # noqa: E402

N_STATES = 32
FRAMES = {"hrp2c": "r_wrist", "talos": "gripper_right_joint", "romeo": "RWristPitch"}
ALGOS = ["forward_kinematics_q", "forward_kinematics_qva", "rnea", "crba", "aba", "nonlinear_effects",
         "frame_jacobian", "com_and_jacobian", "centroidal_map"]


def per_call_us(fn, states, reps):
    """Median over `reps` batches of the mean time per call over all states."""
    out = []
    for _ in range(reps):
        t0 = time.perf_counter_ns()
        for s in states:
            fn(*s)
        out.append((time.perf_counter_ns() - t0) / len(states) / 1000.0)
    return float(np.median(out))


def pin_calls(pm, pd, fid):
    return {
        "forward_kinematics_q": lambda q, v, a, t: pin.forwardKinematics(pm, pd, q),
        "forward_kinematics_qva": lambda q, v, a, t: pin.forwardKinematics(pm, pd, q, v, a),
        "rnea": lambda q, v, a, t: pin.rnea(pm, pd, q, v, a),
        "crba": lambda q, v, a, t: pin.crba(pm, pd, q),
        "aba": lambda q, v, a, t: pin.aba(pm, pd, q, v, t),
        "nonlinear_effects": lambda q, v, a, t: pin.nonLinearEffects(pm, pd, q, v),
        "frame_jacobian": lambda q, v, a, t: (pin.computeJointJacobians(pm, pd, q),
                                              pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)),
        "com_and_jacobian": lambda q, v, a, t: (pin.centerOfMass(pm, pd, q), pin.jacobianCenterOfMass(pm, pd, q)),
        "centroidal_map": lambda q, v, a, t: pin.computeCentroidalMap(pm, pd, q),
    }


def osid_calls(om, od, fname):
    return {
        "forward_kinematics_q": lambda q, v, a, t: osid.forward_kinematics(om, od, q),
        "forward_kinematics_qva": lambda q, v, a, t: osid.forward_kinematics(om, od, q, v, a),
        "rnea": lambda q, v, a, t: osid.rnea(om, od, q, v, a),
        "crba": lambda q, v, a, t: osid.crba(om, od, q),
        "aba": lambda q, v, a, t: osid.aba(om, od, q, v, t),
        "nonlinear_effects": lambda q, v, a, t: osid.nonlinear_effects(om, od, q, v),
        "frame_jacobian": lambda q, v, a, t: (osid.forward_kinematics(om, od, q),
                                              osid.frame_jacobian(om, od, fname, "local_world_aligned")),
        "com_and_jacobian": lambda q, v, a, t: osid.jacobian_center_of_mass(om, od, q),
        "centroidal_map": lambda q, v, a, t: osid.centroidal_map(om, od, q),
    }


def cargo_bench():
    env = dict(os.environ, CARGO_TARGET_DIR=os.path.join(ROOT, "target", "bench"))
    print("running: cargo bench -p osid-benches --bench rbd  (a few minutes)", flush=True)
    subprocess.run(["cargo", "bench", "-p", "osid-benches", "--bench", "rbd"], cwd=ROOT, env=env, check=True,
                   stdout=subprocess.DEVNULL)


def criterion_us(robot, algo):
    p = os.path.join(ROOT, "target", "bench", "criterion", robot, algo, "new", "estimates.json")
    if not os.path.exists(p):
        return float("nan")
    with open(p) as f:
        return json.load(f)["median"]["point_estimate"] / 1000.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-cargo", action="store_true", help="reuse the last criterion results")
    ap.add_argument("--reps", type=int, default=200)
    args = ap.parse_args()
    print(f"pinocchio {pin.__version__}, numpy {np.__version__}")
    if not args.skip_cargo:
        cargo_bench()
    rows = []
    for name, path, dirs in robot_paths():
        pm = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        om = osid.Model.from_urdf(path, free_flyer=True, package_dirs=dirs, allow_massless=True)
        if name == "romeo":  # massless fingers: same armature in both libraries (see benches/src/lib.rs)
            arm = np.zeros(om.nv)
            arm[6:] = 0.01
            om = om.with_armature(arm)
            pm.armature[:] = arm
        pd, od = pm.createData(), om.create_data()
        rng = np.random.default_rng(0)
        states = [(osid.random_configuration(om, seed=k), rng.uniform(-1, 1, om.nv), rng.uniform(-1, 1, om.nv),
                   rng.uniform(-1, 1, om.nv)) for k in range(N_STATES)]
        fname = FRAMES[name]
        pc, oc = pin_calls(pm, pd, pm.getFrameId(fname)), osid_calls(om, od, fname)
        print(f"timing {name} (nv = {om.nv}) ...", flush=True)
        for algo in ALGOS:
            tp = per_call_us(pc[algo], states, args.reps)
            to = per_call_us(oc[algo], states, args.reps)
            tr = criterion_us(name, algo)
            rows.append((name, algo, tp, to, tr))
    print()
    print(f"{'robot':<6} {'algorithm':<24} {'pin/py µs':>10} {'osid/py µs':>11} {'osid/rs µs':>11} {'py/py':>7} {'rs/py':>7}")
    worst = 0.0
    for name, algo, tp, to, tr in rows:
        worst = max(worst, to / tp)
        print(f"{name:<6} {algo:<24} {tp:>10.2f} {to:>11.2f} {tr:>11.2f} {to / tp:>7.2f} {tr / tp:>7.2f}")
    print()
    print("py/py: osid and Pinocchio both called from Python (like for like); rs/py: native osid over")
    print(f"Pinocchio-from-Python (the anchor figures' setting). Worst py/py ratio: {worst:.2f} (target <= 1.0)")


if __name__ == "__main__":
    main()
