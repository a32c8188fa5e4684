#!/usr/bin/env python3
"""rbd against Pinocchio compiled natively (C++, -O3 -march=native), in one run on one machine.

Pinocchio's side is `benches/pinocchio_native/bench.cpp`, compiled here against the headers of
the TSID venv's Pinocchio 4.0.0 (`benches/setup_tsid_venv.sh` makes it) with every algorithm
instantiated for this machine; rbd's side is `benches/examples/rbd_timing.rs`. Both time the same
algorithms on the same models (Pinocchio builds them from the URDFs and saves them; Romeo gets
the same armature of 0.01 as in benches/src/lib.rs) and the same 32 states (written by
rbd_timing), as the median over batches of the mean time per call. Each round times every robot
on both sides back to back, robot by robot; the times are medians over the rounds and the ratio
is the median of the per-round ratios (their range is printed beside it). A checksum per algorithm (the outputs summed over
the states) must agree to 1e-9 relative, or the run fails.

Usage: .venv-tsid/bin/python benches/compare_pinocchio_native.py [--rounds 5] [--reps 200]
         [--osid-bin target/release/examples/rbd_timing]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

import numpy as np
import pinocchio as pin

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "target", "pinocchio_native")
SRC = os.path.join(ROOT, "benches", "pinocchio_native", "bench.cpp")
FRAMES = {"hrp2c": "r_wrist", "talos": "gripper_right_joint", "romeo": "RWristPitch"}
# What Pinocchio's CMake targets add (boost::variant over 25 joint types).
DEFINES = ["BOOST_MPL_LIMIT_LIST_SIZE=30", "BOOST_MPL_LIMIT_VECTOR_SIZE=30", "BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
           "BOOST_FUSION_INVOKE_MAX_ARITY=12"]
TARGET = 0.7


def prefix():
    """The cmeel prefix Pinocchio was installed in (headers, libraries, example-robot-data)."""
    d = os.path.dirname(pin.__file__)
    while os.path.basename(d) != "cmeel.prefix":
        if d == os.path.dirname(d):
            sys.exit(f"no cmeel.prefix above {pin.__file__}: run with the TSID venv's python")
        d = os.path.dirname(d)
    return d


def compile_bench():
    exe = os.path.join(OUT, "bench")
    if os.path.exists(exe) and os.path.getmtime(exe) > os.path.getmtime(SRC):
        return exe
    p = prefix()
    cmd = ["g++", "-std=c++17", "-O3", "-march=native", "-DNDEBUG", "-w", *[f"-D{d}" for d in DEFINES],
           f"-I{p}/include", f"-I{p}/include/eigen3", SRC, "-o", exe, f"-L{p}/lib", "-lboost_serialization",
           f"-Wl,-rpath,{p}/lib"]
    print("compiling the Pinocchio bench (-O3 -march=native, about 3 min) ...", flush=True)
    subprocess.run(cmd, check=True)
    return exe


def erd_robots():
    share = os.path.join(prefix(), "share", "example-robot-data", "robots")
    return share, {
        "hrp2c": os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"),
        "talos": os.path.join(share, "talos_data", "robots", "talos_reduced.urdf"),
        "romeo": os.path.join(share, "romeo_description", "urdf", "romeo.urdf"),
    }


def save_models(paths):
    for name, path in paths.items():
        m = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
        if name == "romeo":
            m.armature[6:] = 0.01
        m.saveToBinary(os.path.join(OUT, f"{name}.bin"))


def run_osid(exe, env, reps, write=False, robot=None):
    cmd = [exe, "--states", OUT, "--reps", str(reps)] + (["--write"] if write else []) + (["--robot", robot] if robot else [])
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    return {r["robot"]: r for r in map(json.loads, out.split("\n")[:-1])}


def run_pin(exe, reps, robots):
    res = {}
    for name in robots:
        cmd = [exe, os.path.join(OUT, f"{name}.bin"), os.path.join(OUT, f"{name}.states"), FRAMES[name], str(reps)]
        res[name] = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    return res


def check_same(o, p):
    for robot in o:
        assert o[robot]["nv"] == p[robot]["nv"], robot
        for algo, c in o[robot]["checksum"].items():
            cp = p[robot]["checksum"][algo]
            assert abs(c - cp) <= 1e-9 * max(1.0, abs(cp)), f"{robot} {algo}: osid {c} vs Pinocchio {cp}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--reps", type=int, default=200)
    ap.add_argument("--osid-bin", default=None, help="a release build of the rbd_timing example")
    args = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    share, paths = erd_robots()
    env = dict(os.environ, OSID_ERD_DIR=share)
    osid = args.osid_bin
    if osid is None:
        subprocess.run(["cargo", "build", "--release", "-p", "osid-benches", "--example", "rbd_timing"], cwd=ROOT,
                       check=True)
        osid = os.path.join(ROOT, "target", "release", "examples", "rbd_timing")
    first = run_osid(osid, env, 1, write=True)
    save_models({k: v for k, v in paths.items() if k in first})
    exe = compile_bench()
    check_same(first, run_pin(exe, 1, first))
    print(f"pinocchio {pin.__version__} (native, {exe}); checksums agree; {args.rounds} rounds", flush=True)
    # Each round times one robot on both sides back to back, so that a ratio pairs two
    # measurements seconds apart (this VM's speed drifts by up to 2x over minutes); the table
    # gives the medians of the times and of the per-round ratios.
    rounds = []
    for k in range(args.rounds):
        o, p = {}, {}
        for robot in first:
            o.update(run_osid(osid, env, args.reps, robot=robot))
            p.update(run_pin(exe, args.reps, [robot]))
        rounds.append((o, p))
        print(f"  round {k + 1}/{args.rounds}", flush=True)
    print(f"\n{'robot':<6} {'algorithm':<24} {'pin µs':>9} {'osid µs':>9} {'ratio':>7}  per round")
    worst = (0.0, "")
    for robot in first:
        for algo in first[robot]["us"]:
            tp = statistics.median(p[robot]["us"][algo] for _, p in rounds)
            to = statistics.median(o[robot]["us"][algo] for o, _ in rounds)
            per = sorted(o[robot]["us"][algo] / p[robot]["us"][algo] for o, p in rounds)
            ratio = statistics.median(per)
            worst = max(worst, (ratio, f"{robot} {algo}"))
            print(f"{robot:<6} {algo:<24} {tp:>9.3f} {to:>9.3f} {ratio:>7.2f}  {per[0]:.2f}–{per[-1]:.2f}")
    print(f"\nworst ratio {worst[0]:.2f} ({worst[1]}); target <= {TARGET}")


if __name__ == "__main__":
    sys.exit(main())
