#!/usr/bin/env python3
"""Times MuJoCo (mujoco==4.0.0, `pip install mujoco==4.0.0` into .venv) and osid-sim on the same task:
hrp2c standing on flat ground on two feet (8 contact points), dt = 1 ms, joint PD + gravity
compensation around q = 0. Runs `cargo bench -p osid-benches --bench sim` (criterion, for the
rapier row) in the same run, then `--rounds` rounds that each time osid's native step
(`benches/examples/sim_timing.rs`, a release build) and MuJoCo's back to back, and prints the
time per step, steps/s, real-time factor and the ratio osid/MuJoCo: the median of the per-round
ratios, with their range (this VM's speed drifts by up to 2x over minutes, so a ratio pairs two
measurements seconds apart).

MuJoCo model: hrp2c.urdf loaded through MjSpec, a free joint added to the root body, a floor plane,
timestep 1e-3, robot geoms collide with the floor only (as in osid-sim), default solver
(Newton, pyramidal cone, soft constraints). The joint PD is MuJoCo position actuators (legs and
chest kp 3000 / kv 30, others 300 / 3) with the `implicitfast` integrator, which treats the
actuator damping implicitly: with the default Euler integrator and an explicit PD the light wrist
bodies go unstable at 1 ms. Gravity compensation is `qfrc_bias` applied as a generalized force.
The MuJoCo number is a loop of bare mj_step with the control held (no Python work inside the
timed loop); the compensation is refreshed in Python between timed batches of 10 steps.

Usage: .venv/bin/python benches/compare_mujoco.py [--skip-cargo] [--steps N] [--rounds R]
"""
import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np
import mujoco

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
URDF = os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf")


def cargo_bench():
    env = dict(os.environ, CARGO_TARGET_DIR=os.path.join(ROOT, "target", "bench"))
    print("running: cargo bench -p osid-benches --bench sim  (a few minutes)", flush=True)
    subprocess.run(["cargo", "bench", "-p", "osid-benches", "--bench", "sim"], cwd=ROOT, env=env, check=True,
                   stdout=subprocess.DEVNULL)


def osid_timing_bin():
    subprocess.run(["cargo", "build", "--release", "-p", "osid-benches", "--example", "sim_timing"], cwd=ROOT,
                   check=True, stdout=subprocess.DEVNULL)
    return os.path.join(ROOT, "target", "release", "examples", "sim_timing")


def criterion_ns(name):
    p = os.path.join(ROOT, "target", "bench", "criterion", "sim_step", name, "new", "estimates.json")
    with open(p) as f:
        return json.load(f)["median"]["point_estimate"]


def build_mujoco():
    spec = mujoco.MjSpec.from_file(URDF)
    spec.option.timestep = 1e-3
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    root = spec.worldbody.first_body()
    root.add_freejoint()
    for g in spec.geoms:
        g.contype = 1
        g.conaffinity = 0
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [5.0, 5.0, 0.1]
    floor.contype = 0
    floor.conaffinity = 1
    floor.friction = [0.8, 0.005, 0.0001]
    for j in spec.joints:
        if j.type == mujoco.mjtJoint.mjJNT_FREE:
            continue
        a = spec.add_actuator()
        a.target = j.name
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        kp, kv = (3000.0, 30.0) if ("LEG" in j.name or "CHEST" in j.name) else (300.0, 3.0)
        a.set_to_position(kp=kp, kv=kv)
    model = spec.compile()
    return model


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skip-cargo", action="store_true", help="reuse the last criterion results")
    ap.add_argument("--steps", type=int, default=5000, help="MuJoCo steps per round")
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    if not args.skip_cargo:
        cargo_bench()

    m = build_mujoco()
    d = mujoco.MjData(m)
    d.qpos[:] = 0.0
    d.qpos[2] = 0.705
    d.qpos[3] = 1.0  # quaternion w, x, y, z
    q0 = d.qpos.copy()
    mujoco.mj_forward(m, d)
    d.ctrl[:] = q0[7:]

    def control():
        # Gravity compensation (plus the tiny Coriolis terms of a standing robot).
        d.qfrc_applied[6:] = d.qfrc_bias[6:]

    for _ in range(500):
        control()
        mujoco.mj_step(m, d)
    ncon = d.ncon

    def mj_us(steps):
        t_total, n = 0.0, 0
        while n < steps:
            control()
            t0 = time.perf_counter_ns()
            for _ in range(10):
                mujoco.mj_step(m, d)
            t_total += time.perf_counter_ns() - t0
            n += 10
        return t_total / n / 1000

    exe = osid_timing_bin()
    rounds = []
    for k in range(args.rounds):
        o = json.loads(subprocess.run([exe], check=True, capture_output=True, text=True).stdout)
        assert o["contacts"] == 8 and o["base_z"] > 0.65, f"osid robot did not stand: {o}"
        rounds.append((o["us"], mj_us(args.steps)))
        print(f"  round {k + 1}/{args.rounds}: osid {rounds[-1][0]:.2f} us, MuJoCo {rounds[-1][1]:.2f} us", flush=True)
    n = args.rounds * args.steps + 500
    print(f"MuJoCo {mujoco.__version__}: {ncon} contacts, base z {d.qpos[2]:.4f} after {0.5 + n * 1e-3:.1f} s, "
          f"max |v| {np.abs(d.qvel).max():.2e}")
    if not (d.qpos[2] > 0.65 and np.abs(d.qvel).max() < 0.1):
        raise SystemExit("MuJoCo robot did not stand: the timing is not comparable")
    osid_ns = 1000 * statistics.median(o for o, _ in rounds)
    mj_ns = 1000 * statistics.median(mj for _, mj in rounds)
    per = sorted(o / mj for o, mj in rounds)
    try:
        rapier_ns = criterion_ns("rapier")
    except FileNotFoundError:
        rapier_ns = float("nan")
    print(f"{'engine':<16}{'us/step':>10}{'steps/s':>12}{'x real time':>13}")
    for name, ns in [("osid native", osid_ns), ("osid rapier", rapier_ns), ("MuJoCo mj_step", mj_ns)]:
        print(f"{name:<16}{ns / 1000:>10.2f}{1e9 / ns:>12.0f}{1e6 / ns:>13.1f}")
    print(f"ratio osid native / MuJoCo (time per step): {statistics.median(per):.2f}, per round {per[0]:.2f}-{per[-1]:.2f}"
          "  (< 1: osid faster)")
    print(f"ratio osid rapier / MuJoCo (time per step): {rapier_ns / mj_ns:.2f}")


if __name__ == "__main__":
    main()
