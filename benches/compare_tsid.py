#!/usr/bin/env python3
"""osid vs TSID 1.10 per control tick on the TALOS stand-and-reach stack (issue 4, "Benches").

`--robot romeo` runs the same stack on Romeo (nv 61; its soles 0.22 × 0.12 m, the right wrist,
armature 0.01 on the actuated dofs on both sides: osid's `Model::with_armature`, TSID's rotor
inertias with unit gear ratios). Everything below says TALOS; for Romeo only the model differs.

Install (once; its own venv, out of scripts/test because libtsid compiles from source for about
6 minutes):

    benches/setup_tsid_venv.sh

which makes .venv-tsid (gitignored) with tsid 1.10.0, pin==4.0.0, libpinocchio==4.0.0 and
example-robot-data, a constraints file pinning pin and libpinocchio to 4.0.0 in PIP_CONSTRAINT, and
libtsid (no wheel: a source build) compiled without build isolation against the venv's own
libpinocchio 4.0.0. pin 4.1 breaks the tsid 1.10 bindings wheel, and so does a libtsid compiled
against libpinocchio 4.1 (MemoryError or "free(): invalid pointer" in RobotWrapper), which is what
a plain `pip install tsid` gave here with pip 26.3: its isolated build environment did not get the
pin. The script's header says more. Run, from the repo root:

    OMP_NUM_THREADS=1 CARGO_TARGET_DIR=/work/target-tsid \\
        .venv-tsid/bin/python benches/compare_tsid.py --out tsid_compare.json

The script
1. locates talos_reduced.urdf in the TSID venv's site-packages
   (cmeel.prefix/share/example-robot-data/robots/talos_data/robots/talos_reduced.urdf);
2. runs osid's timing of the stack in release, `cargo run --release -p osid-benches --example
   talos_tick` (benches/examples/talos_tick.rs: the stack of benches/benches/tasks.rs,
   `talos_stand_reach/{reduced,full}`), with OSID_ERD_DIR pointing at that same model folder, and
   parses its JSON (per-tick median / p99 / max, q0, sanity figures);
3. builds the same problem in TSID (same URDF, same q0 read by joint name from osid's JSON, checked
   against Pinocchio: mass, CoM and hand placement at q0 to 1e-9), runs the same closed loop
   (2,000 measured ticks after the same warm-up, dt 1 ms, the same kinematic integration
   v += q̈ dt, q = pinocchio.integrate(q, v dt)), times `computeProblemData` + `solve` per tick;
4. does 2–3 in `--rounds` alternating rounds (default 3: a load burst from elsewhere hits both);
5. prints a sanity check of each side and round (hand tracks the sinusoid, Σ f_z ≈ m g, solver
   status, the same model) and fails if one is broken, then the table osid reduced / osid full /
   TSID (per statistic, the median over the rounds) and the ratios osid/TSID, and writes everything
   to --out.

The stack, both sides: TALOS (talos_reduced.urdf, free-flyer, nv 38), knees bent, right sole on the
ground; two 4-corner sole contacts (x −0.111…0.100 m, y ±0.062 m, normal +z of the sole frame,
μ = 0.3, 4-sided pyramids); joint position and velocity limits (URDF); CoM (kp 30); right-hand SE3
on gripper_right_base_link following y(t) = y0 + 0.05 sin(2π t) in world axes, with feed-forward
velocity and acceleration (kp 50, all 6 axes, errors in world axes); posture on all 32 joints to q0
(kp 10); every kd = 2√kp.

What differs, and cannot be removed:
- **Priorities.** osid: 6 strict levels (contacts + dynamics; position limits; velocity limits; CoM;
  hand; posture), a lexicographic HQP with a warm-started active set. TSID has two levels only: the
  hard constraints (dynamics of the base, contact motion, friction, joint bounds) and one weighted
  sum: CoM w 10, hand w 1, posture w 1e-3 (the weights of anchor-figures.md), plus TSID's contact
  force regularisation that every rigid contact brings (w 1e-5 towards zero force, TSID's
  exercise value; osid has no force cost). So the solutions differ (the CoM and hand trade off in TSID,
  not in osid): the timing compares solving each library's form of the same stack, not the same
  optimum. The joint limits are met exactly in both (osid: only the posture level, the last, is
  ever infeasible; printed as ticks_infeasible_by_task in the JSON).
- **Formulation / variables.** osid reduced: (u, ψ), motion in the kernel of the contact
  constraints and the force null space (44 variables here); osid full: (q̈, τ, f) (94). TSID: (q̈, f) = 62 variables, 18 equalities (base
  dynamics + contacts), 66 inequalities (2 × 17 friction rows, 32 joint bounds) split by
  eiquadprog into one-sided rows, solved by SolverHQuadProgFast from scratch every tick.
- **Friction pyramid and force distribution.** osid's 4 generators at 0°, 90°, … give the facets
  |f_t1| + |f_t2| ≤ μ f_n (inner); TSID's rows are |f_t1| ≤ μ f_n, |f_t2| ≤ μ f_n (outer). TSID
  also has one row per sole bounding Σ f_n in [0, 1e6] N (fMin 0, fMax 1e6: no bound in osid).
  osid has no force objective, so the force distribution over the 8 corners (which the stack leaves
  free) is whatever the hierarchy's solution gives; TSID's is shaped by its force regularisation.
  On both sides some lightly loaded corners reach their friction bound (the maximum
  tangential/normal ratio, printed, is 0.3), so friction rows are active in both QPs.
- **Joint bounds.** osid: position (3.58) with the preview Δt = 10 T_s intersected with the
  one-period bound, velocity with Δt = 5 T_s. TSID's TaskJointPosVelAccBounds uses one horizon,
  twice its `dt` argument: we pass 5 ms, so 10 ms for both position and velocity; its viability
  bounds need an acceleration limit, which osid does not have, so they are off
  (setImposeBounds(True, True, False, False)). Four joints start on a limit in q0 (both
  arm_*_2_joint at 0, both grippers at 0): the bounds are active on both sides (printed).
- **Contacts.** Both impose a zero 6-D sole acceleration (classical): TSID's contact gains Kp = Kd =
  0, osid has no contact feedback.
- **Timer scope.** osid: `Timings::total_us` inside `Controller::solve` (rigid-body terms,
  contact rows, maps, tasks, assembly, HQP solve, and the recovery of q̈, τ, f; the reference
  sampling of the sinusoid is inside too), native Rust, measured by its own example binary.
  TSID: perf_counter around `formulation.computeProblemData(t, q, v)` (Pinocchio computeAllTerms
  etc., task and contact constraints, HQP data) + `solver.solve(hqp)`, called from Python: two
  boost.python calls with their numpy/Eigen copies of q, v and x are inside (a trivial call, a
  property read, costs about 0.07 µs here, printed; the copies of 39- to 62-vectors are not timed
  apart). TSID's `setReference` of the hand sample (Python) and `getAccelerations`
  (decodeSolution: q̈, τ, f) are timed apart and not in the ratio.
- **Noise.** The rounds alternate osid and TSID; the table takes per statistic the median over the
  rounds, and the lowest median tick of each side over the rounds is printed too (the least
  disturbed estimate on a shared machine).
"""
import argparse
import glob
import importlib.metadata
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The robots of talos_tick's --robot (benches/src/lib.rs `stacks::TALOS`, `stacks::ROMEO`): the
# URDF under example-robot-data's robots/. The feet, sole corners, μ, hand frame and armature come
# from osid's JSON, so that both sides build the same stack.
URDFS = {"talos": "talos_data/robots/talos_reduced.urdf", "romeo": "romeo_description/urdf/romeo.urdf"}
AMPLITUDE = 0.05
KP_COM, KP_HAND, KP_POSTURE = 30.0, 50.0, 10.0
W_COM, W_HAND, W_POSTURE, W_FORCE_REG = 10.0, 1.0, 1e-3, 1e-5
F_MAX = 1e6
# Issue 24: reduced ≤ 0.20 × TSID, full ≤ 1.0 ×.
TARGETS = {"reduced": 0.20, "full": 1.0}


def pct(values, p):
    """Nearest rank on sorted data, the rule of benches/examples/talos_tick.rs."""
    s = sorted(values)
    i = min(max(int(math.ceil(p * len(s))), 1), len(s)) - 1
    return s[i]


def stats(values):
    s = sorted(values)
    return {"median": pct(s, 0.5), "p99": pct(s, 0.99), "max": s[-1], "min": s[0], "mean": float(np.mean(s))}


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "load average: " + loadavg()


def erd_robots_dir():
    import pinocchio
    site = os.path.dirname(os.path.dirname(os.path.abspath(pinocchio.__file__)))
    cands = [os.path.join(site, "cmeel.prefix/share/example-robot-data/robots")]
    cands += glob.glob(os.path.join(sys.prefix, "lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots"))
    for c in cands:
        if os.path.isfile(os.path.join(c, "talos_data/robots/talos_reduced.urdf")):
            return c
    sys.exit("example-robot-data's talos_reduced.urdf not found in this venv: run benches/setup_tsid_venv.sh "
             "and use .venv-tsid/bin/python")


def osid_command(erd, ticks, warmup, osid_bin, robot):
    """The command that prints osid's JSON; builds the example first unless a binary is given."""
    args = ["--ticks", str(ticks), "--warmup", str(warmup), "--form", "all", "--robot", robot]
    if osid_bin:
        return [osid_bin] + args
    build = ["cargo", "build", "--release", "-p", "osid-benches", "--example", "talos_tick"]
    print("building: " + " ".join(build), flush=True)
    subprocess.run(build, cwd=ROOT, env=dict(os.environ, OSID_ERD_DIR=erd), check=True)
    return ["cargo", "run", "-q", "--release", "-p", "osid-benches", "--example", "talos_tick", "--"] + args


def run_osid(erd, cmd):
    out = subprocess.run(cmd, cwd=ROOT, env=dict(os.environ, OSID_ERD_DIR=erd), check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def binding_overhead_us(formulation, n=20000):
    """Median cost of a trivial boost.python call (a property read), per call."""
    res = []
    for _ in range(5):
        t0 = time.perf_counter_ns()
        for _ in range(n):
            formulation.nVar
        res.append((time.perf_counter_ns() - t0) / n / 1000.0)
    return float(np.median(res))


def run_tsid(o, urdf, erd, ticks, warmup, bounds_dt):
    import pinocchio as pin
    import tsid

    robot = tsid.RobotWrapper(urdf, [erd], pin.JointModelFreeFlyer(), False)
    if o["armature"] > 0.0:
        # osid's armature on the actuated dofs: TSID adds rotor inertia × gear ratio² to M's
        # diagonal.
        robot.set_rotor_inertias(np.full(robot.na, o["armature"]))
        robot.set_gear_ratios(np.ones(robot.na))
    model = robot.model()
    hand_frame = o["hand_frame"]
    feet = [tuple(f) for f in o["feet"]]
    corners = np.array(o["corners"]).T
    mu = o["mu"]
    dt = o["dt"]
    # --- the same model and initial state as osid
    assert model.nq == o["nq"] and model.nv == o["nv"], (model.nq, model.nv, o["nq"], o["nv"])
    q = np.zeros(model.nq)
    q[:7] = o["q0_base"]
    names = list(model.names)
    for n, x in zip(o["joint_names"], o["q0_joints"]):
        j = names.index(n)
        assert model.joints[j].nq == 1, n
        q[model.joints[j].idx_q] = x
    assert sorted(o["joint_names"]) == sorted(names[2:]), "joint sets differ"
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    com0 = pin.centerOfMass(model, data, q)
    hid = model.getFrameId(hand_frame)
    h0 = data.oMf[hid]
    mass = sum(i.mass for i in model.inertias)
    same = {
        "mass_diff": abs(mass - o["mass"]),
        "com0_diff": float(np.abs(com0 - np.array(o["com0"])).max()),
        "hand0_translation_diff": float(np.abs(h0.translation - np.array(o["hand0_translation"])).max()),
        "hand0_rotation_diff": float(np.abs(h0.rotation - np.array(o["hand0_rotation_rowmajor"]).reshape(3, 3)).max()),
        "urdf_armature_max": float(np.abs(model.armature).max()) if hasattr(model, "armature") else 0.0,
    }
    for k, x in same.items():
        assert x < 1e-9, f"osid and Pinocchio disagree on the model: {k} = {x}"
    for fn in (feet[0][1], feet[1][1]):
        z = data.oMf[model.getFrameId(fn)].translation[2]
        assert abs(z) < 1e-9, f"{fn} not on the ground: z = {z}"

    v = np.zeros(model.nv)
    form = tsid.InverseDynamicsFormulationAccForce("tsid", robot, False)
    form.computeProblemData(0.0, q, v)
    fdata = form.data()
    contacts = []
    for name, frame in feet:
        c = tsid.Contact6d(name, robot, frame, corners, np.array([0.0, 0.0, 1.0]), mu, 0.0, F_MAX)
        c.setKp(np.zeros(6))
        c.setKd(np.zeros(6))
        c.setReference(robot.framePosition(fdata, model.getFrameId(frame)))
        form.addRigidContact(c, W_FORCE_REG)
        contacts.append(c)
    na = robot.na
    bounds = tsid.TaskJointPosVelAccBounds("joint_bounds", robot, bounds_dt, False)
    bounds.setPositionBounds(model.lowerPositionLimit[7:].copy(), model.upperPositionLimit[7:].copy())
    bounds.setVelocityBounds(model.velocityLimit[6:].copy())
    bounds.setImposeBounds(True, True, False, False)
    form.addMotionTask(bounds, 1.0, 0, 0.0)
    com = tsid.TaskComEquality("com", robot)
    com.setKp(KP_COM * np.ones(3))
    com.setKd(2.0 * math.sqrt(KP_COM) * np.ones(3))
    com.setReference(tsid.TrajectoryEuclidianConstant("traj_com", robot.com(fdata)).computeNext())
    form.addMotionTask(com, W_COM, 1, 0.0)
    hand = tsid.TaskSE3Equality("right_hand", robot, hand_frame)
    hand.setKp(KP_HAND * np.ones(6))
    hand.setKd(2.0 * math.sqrt(KP_HAND) * np.ones(6))
    hand.useLocalFrame(False)
    hsample = tsid.TrajectorySE3Constant("traj_hand", robot.framePosition(fdata, hid)).computeNext()
    hpos, hvel, hacc = hsample.value().copy(), hsample.derivative().copy(), hsample.second_derivative().copy()
    y0 = float(hpos[1])
    hand.setReference(hsample)
    form.addMotionTask(hand, W_HAND, 1, 0.0)
    posture = tsid.TaskJointPosture("posture", robot)
    posture.setKp(KP_POSTURE * np.ones(na))
    posture.setKd(2.0 * math.sqrt(KP_POSTURE) * np.ones(na))
    posture.setReference(tsid.TrajectoryEuclidianConstant("traj_posture", q[7:].copy()).computeNext())
    form.addMotionTask(posture, W_POSTURE, 1, 0.0)
    solver = tsid.SolverHQuadProgFast("qp")
    solver.resize(form.nVar, form.nEq, form.nIn)
    sizes = {"variables": form.nVar, "equalities": form.nEq, "inequalities": form.nIn}

    w = 2.0 * math.pi
    t_cpd, t_solve, t_ref, t_decode = [], [], [], []
    hand_err, hand_y, fz, tn, status_bad = [], [], [], 0.0, 0
    pc = time.perf_counter_ns
    for k in range(warmup + ticks):
        t = k * dt
        r0 = pc()
        hpos[1] = y0 + AMPLITUDE * math.sin(w * t)
        hvel[1] = AMPLITUDE * w * math.cos(w * t)
        hacc[1] = -AMPLITUDE * w * w * math.sin(w * t)
        hsample.value(hpos)
        hsample.derivative(hvel)
        hsample.second_derivative(hacc)
        hand.setReference(hsample)
        t0 = pc()
        hqp = form.computeProblemData(t, q, v)
        t1 = pc()
        sol = solver.solve(hqp)
        t2 = pc()
        dv = form.getAccelerations(sol)
        t3 = pc()
        if k >= warmup:
            t_ref.append((t0 - r0) / 1e3)
            t_cpd.append((t1 - t0) / 1e3)
            t_solve.append((t2 - t1) / 1e3)
            t_decode.append((t3 - t2) / 1e3)
            if sol.status != 0:
                status_bad += 1
            # computeProblemData updated the data at (q, v): the hand at this tick vs its reference.
            p = robot.framePosition(form.data(), hid).translation
            e = p - np.array([hpos[0], hpos[1], hpos[2]])
            hand_err.append(float(np.linalg.norm(e)))
            hand_y.append(float(p[1]))
            s = 0.0
            for c in contacts:
                f = form.getContactForce(c.name, sol).reshape(4, 3)  # per corner, the sole frame's axes
                s += float(f[:, 2].sum())
                for fi in f:
                    if fi[2] > 1e-6:
                        tn = max(tn, max(abs(fi[0]), abs(fi[1])) / fi[2])
            fz.append(s)
        v = v + dv * dt
        q = pin.integrate(model, q, v * dt)
    total = [a + b for a, b in zip(t_cpd, t_solve)]
    g = 9.81
    res = {
        "sizes": sizes,
        "total_us": stats(total),
        "compute_problem_data_us": stats(t_cpd),
        "solve_us": stats(t_solve),
        "set_reference_us_not_in_total": stats(t_ref),
        "get_accelerations_us_not_in_total": stats(t_decode),
        "binding_call_overhead_us": binding_overhead_us(form),
        "same_model_checks": same,
        "sanity": {
            "hand_err_max_m": max(hand_err),
            "hand_err_median_m": pct(hand_err, 0.5),
            "hand_y_half_range_m": 0.5 * (max(hand_y) - min(hand_y)),
            "fz_sum": stats(fz),
            "mg": mass * g,
            "max_tangential_over_normal": tn,
            "ticks_not_optimal": status_bad,
            # In osid's joint order (o["joint_names"]), as osid's final_q.
            "final_q": [float(x) for x in q[:7]] + [float(q[model.joints[names.index(n)].idx_q]) for n in o["joint_names"]],
        },
        "versions": {p: importlib.metadata.version(p) for p in ("tsid", "libtsid", "pin", "libpinocchio", "example-robot-data")},
        "bounds_dt_argument_s": bounds_dt,
        "weights": {"com": W_COM, "hand": W_HAND, "posture": W_POSTURE, "force_regularisation": W_FORCE_REG},
    }
    return res


def near_limits(o, q):
    """Joints within 1 mrad of a URDF position limit, at q (None: q0), from osid's JSON limits."""
    lim = o["position_limits"]
    qj = o["q0_joints"] if q is None else q[7:]
    return [n for n, x, lo, hi in zip(o["joint_names"], qj, lim["lower"], lim["upper"]) if x - lo < 1e-3 or hi - x < 1e-3]


def check(name, s, lines):
    """Appends a sanity report; returns False if the run is broken."""
    ok = True
    fz = s["fz_sum"]
    rel = max(abs(fz["min"] - s["mg"]), abs(fz["max"] - s["mg"])) / s["mg"]
    amp = s["hand_y_half_range_m"]
    lines.append(f"  {name:<13} hand error median {1e3 * s['hand_err_median_m']:6.2f} mm, max {1e3 * s['hand_err_max_m']:6.2f} mm;"
                 f" hand y half-range {1e3 * amp:5.1f} mm (reference {1e3 * AMPLITUDE:.0f});"
                 f" Σf_z {fz['min']:.1f}…{fz['max']:.1f} N (m g = {s['mg']:.1f}, worst {100 * rel:.2f} %);"
                 f" max |f_t|/f_n {s['max_tangential_over_normal']:.3f}; ticks not optimal {s['ticks_not_optimal']}")
    if not (s["hand_err_max_m"] < 0.01 and abs(amp - AMPLITUDE) < 0.005):
        lines.append(f"  !! {name}: the hand does not track the 1 Hz sinusoid")
        ok = False
    if rel > 0.05:
        lines.append(f"  !! {name}: the contact forces do not carry the robot's weight")
        ok = False
    if s["ticks_not_optimal"]:
        lines.append(f"  !! {name}: solver failures")
        ok = False
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=None, help="write the results as JSON to this file")
    ap.add_argument("--ticks", type=int, default=2000)
    ap.add_argument("--warmup", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=3, help="alternating osid / TSID runs (default 3)")
    ap.add_argument("--osid-bin", default=None, help="a built talos_tick binary (default: cargo run --release)")
    ap.add_argument("--robot", default="talos", choices=sorted(URDFS), help="the stand-and-reach robot (default talos)")
    ap.add_argument("--bounds-dt", type=float, default=5e-3,
                    help="dt argument of TaskJointPosVelAccBounds (its horizon is twice that)")
    a = ap.parse_args()
    if os.environ.get("OMP_NUM_THREADS") != "1":
        # libtsid links OpenMP; with 2 threads solves stall at 10-20 ms (anchor-figures.md).
        os.environ["OMP_NUM_THREADS"] = "1"
        os.execv(sys.executable, [sys.executable] + sys.argv)
    erd = erd_robots_dir()
    urdf = os.path.join(erd, URDFS[a.robot])
    print(f"model: {urdf}", flush=True)
    cmd = osid_command(erd, a.ticks, a.warmup, a.osid_bin, a.robot)
    # Rounds alternate osid and TSID, so that a load burst from elsewhere hits both; the summary
    # takes, per statistic, the median over the rounds.
    rounds = []
    for k in range(a.rounds):
        up0 = uptime()
        print(f"round {k + 1}/{a.rounds}: {up0}\n  osid: " + " ".join(cmd), flush=True)
        o = run_osid(erd, cmd)
        assert os.path.samefile(o["urdf"], urdf), (o["urdf"], urdf)
        up1 = uptime()
        print(f"  TSID ({a.warmup} + {a.ticks} ticks, OMP_NUM_THREADS=1)", flush=True)
        ts = run_tsid(o, urdf, erd, a.ticks, a.warmup, a.bounds_dt)
        up2 = uptime()
        line = "  medians (µs): " + ", ".join(f"osid {f} {r['total_us']['median']:.1f}" for f, r in o["formulations"].items())
        print(line + f", TSID {ts['total_us']['median']:.1f}", flush=True)
        rounds.append({"uptime": {"before": up0, "after_osid": up1, "after_tsid": up2}, "osid": o, "tsid": ts})
    print(f"machine after: {uptime()}")

    def summary(get):
        return {k: float(np.median([get(r)[k] for r in rounds])) for k in ("median", "p99", "max")}
    o, ts = rounds[-1]["osid"], rounds[-1]["tsid"]  # sanity, sizes: the last round (all are checked)
    osid_sum = {f: summary(lambda r, f=f: r["osid"]["formulations"][f]["total_us"]) for f in o["formulations"]}
    tsid_sum = summary(lambda r: r["tsid"]["total_us"])
    cpd_sum = summary(lambda r: r["tsid"]["compute_problem_data_us"])
    solve_sum = summary(lambda r: r["tsid"]["solve_us"])

    lines = ["", "sanity (measured ticks):"]
    ok = True
    shown = None
    for k, rd in enumerate(rounds):
        sub = []
        for f, r in rd["osid"]["formulations"].items():
            ok &= check(f"osid {f}", r["sanity"], sub)
        ok &= check("TSID", rd["tsid"]["sanity"], sub)
        if sub == shown:
            lines.append(f" round {k + 1}: the same")
        else:
            lines += [f" round {k + 1}:"] + sub
            shown = sub
    sm = ts["same_model_checks"]
    lines.append(f"  same model: |Δmass| {sm['mass_diff']:.1e} kg, |Δcom(q0)| {sm['com0_diff']:.1e} m,"
                 f" |Δhand(q0)| {sm['hand0_translation_diff']:.1e} m / {sm['hand0_rotation_diff']:.1e}")
    near = {name: near_limits(o, r["sanity"]["final_q"]) for name, r in list(o["formulations"].items()) + [("TSID", ts)]}
    lines.append(f"  joints within 1 mrad of a position limit: at q0 {near_limits(o, None)}; at the end "
                 + "; ".join(f"{k} {v}" for k, v in near.items()))
    print("\n".join(lines))

    rows = []
    for f, r in o["formulations"].items():
        rows.append((f"osid {f} (n = {r['n_variables']}, 6 strict levels)", osid_sum[f]))
    sz = ts["sizes"]
    rows.append((f"TSID cPD+solve ({sz['variables']}/{sz['equalities']}/{sz['inequalities']}, 2 levels)", tsid_sum))
    print(f"\nper tick (µs), {a.ticks} ticks after {a.warmup} warm-up, dt 1 ms; median over {a.rounds} rounds of each statistic:")
    print(f"  {'':<46} {'median':>8} {'p99':>8} {'max':>8}")
    for n, s in rows:
        print(f"  {n:<46} {s['median']:8.1f} {s['p99']:8.1f} {s['max']:8.1f}")
    for n, s in (("  TSID computeProblemData", cpd_sum), ("  TSID solve (SolverHQuadProgFast)", solve_sum)):
        print(f"  {n:<46} {s['median']:8.1f} {s['p99']:8.1f} {s['max']:8.1f}")
    print(f"  (last round, not in the total: TSID setReference {ts['set_reference_us_not_in_total']['median']:.1f}, getAccelerations "
          f"{ts['get_accelerations_us_not_in_total']['median']:.1f} µs median; a trivial boost.python call (property read) "
          f"{ts['binding_call_overhead_us']:.2f} µs)")
    best = {f: min(r["osid"]["formulations"][f]["total_us"]["median"] for r in rounds) for f in o["formulations"]}
    best_tsid = min(r["tsid"]["total_us"]["median"] for r in rounds)
    ratios, per_round, ratios_best = {}, {}, {}
    print(f"\nratio osid / TSID (targets {TARGETS}), from the medians over the rounds; then the median tick's ratio"
          " in each round (osid and TSID run one after the other):")
    for f in o["formulations"]:
        ratios[f] = {k: osid_sum[f][k] / tsid_sum[k] for k in ("median", "p99", "max")}
        per_round[f] = [r["osid"]["formulations"][f]["total_us"]["median"] / r["tsid"]["total_us"]["median"] for r in rounds]
        ratios_best[f] = best[f] / best_tsid
        x = ratios[f]
        print(f"  osid {f:<8} median {x['median']:.3f}  p99 {x['p99']:.3f}  max {x['max']:.3f}"
              f"   {'meets' if x['median'] <= TARGETS.get(f, 1.0) else 'MISSES'} the target ≤ {TARGETS.get(f, 1.0)} (median)"
              f"   per round: {', '.join(f'{y:.3f}' for y in per_round[f])}")
    print("  least disturbed round of each (lowest median tick): "
          + ", ".join(f"osid {f} {best[f]:.1f}" for f in best) + f", TSID {best_tsid:.1f} µs; ratios "
          + ", ".join(f"{f} {ratios_best[f]:.3f}" for f in best))
    result = {
        "command": " ".join([os.path.relpath(sys.executable, ROOT) if sys.executable.startswith(ROOT) else sys.executable]
                            + [os.path.relpath(sys.argv[0], ROOT)] + sys.argv[1:]),
        "osid_command": " ".join(cmd),
        "urdf": urdf,
        "ticks": a.ticks,
        "warmup": a.warmup,
        "rounds": rounds,
        "summary_us": {"osid": osid_sum, "tsid": tsid_sum, "tsid_compute_problem_data": cpd_sum, "tsid_solve": solve_sum},
        "ratio_osid_over_tsid": ratios,
        "ratio_osid_over_tsid_median_tick_per_round": per_round,
        "lowest_median_tick_us": {"osid": best, "tsid": best_tsid},
        "ratio_osid_over_tsid_lowest_median_tick": ratios_best,
        "robot": a.robot,
        "targets": TARGETS,
        "sane": bool(ok),
    }
    if a.out:
        with open(a.out, "w") as f:
            json.dump(result, f, indent=1)
        print(f"\nwrote {a.out}")
    if not ok:
        sys.exit("a sanity check failed: the ratio above is not meaningful")


if __name__ == "__main__":
    main()
