"""hrp2c sits down in an armchair (thesis §4.1.1), built in code.

The same scenario as `scenarios/armchair.toml` (tests/python/test_examples.py checks that the
two agree), computed from the chair's dimensions (crates/sim/scenes/armchair.toml): where the
armrests and the seat are gives the grasp poses, the pre-grasp poses 10 cm above them, the seat
height the waist descends to, and the capture-point box the robot's feet span.

    python py/examples/armchair.py                 # run it closed loop, print the summary
    python py/examples/armchair.py --out armchair.mcap --plots plots_armchair/
    python py/examples/armchair.py --print         # the scenario as TOML
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, Dict, List

ROOT = Path(__file__).resolve().parents[2]

# The chair (crates/sim/scenes/armchair.toml): seat top 0.42 m with its front edge at
# x = -0.075, armrest tops 0.62 m at y = ±0.28.
SEAT_TOP = 0.42
ARMREST_TOP = 0.62
ARMREST_Y = 0.28
GRASP_X = -0.13  # along the armrest, 5.5 cm behind its front edge
PRE_GRASP = 0.10  # pre-grasp height above the grasp
# The robot stands 4 cm in front of the origin, heels 1 cm in front of the seat.
STANCE_X = 0.04
SOLE = (0.24, 0.136)
SOLE_DX = 0.015  # sole centre ahead of the ankle (robots/hrp2c/README.md)
HIP_Y = 0.075  # sole centre's lateral offset
DOWN = [math.pi, 0.0, 0.0]  # gripper patch facing down, fingers forward
GAZE_LEFT = [0.5, 0.4, 0.75]
GAZE_CENTRE = [0.8, 0.0, 0.8]
GAZE_RIGHT = [0.5, -0.4, 0.75]


def r(x: float, nd: int = 3) -> float:
    return round(x, nd)


def balance_box(margin: float = 0.025) -> Dict[str, List[float]]:
    """The feet's support (both soles) shrunk by `margin`: the capture point's box."""
    cx = STANCE_X + SOLE_DX
    x0, x1 = cx - SOLE[0] / 2, cx + SOLE[0] / 2
    y1 = HIP_Y + SOLE[1] / 2
    return {"lo": [r(x0 + margin), r(-(y1 - margin))], "hi": [r(x1 - margin), r(y1 - margin)]}


def hand_reach(tl: List[Dict[str, Any]], side: str, first_step: Dict[str, Any], look_centre: bool) -> None:
    """Pre-grasp 10 cm above the armrest, wait for it, grasp, add the gripper contact."""
    y = ARMREST_Y if side == "left" else -ARMREST_Y
    grasp = [GRASP_X, y, ARMREST_TOP]
    pre = [GRASP_X, y, r(ARMREST_TOP + PRE_GRASP)]
    tl.append({**first_step, "add_task": [
        {"name": "hand", "type": "se3", "level": 3, "frame": f"{side[0]}_gripper", "position": pre, "rpy": DOWN,
         "kp": 15.0, "duration": 3.0},
    ]})
    tl.append({"after": 3.0})
    tl.append({"when": {"task": "hand", "error_below": 0.01}, "timeout": 3.0})
    targets = [{"task": "hand", "position": grasp, "duration": 1.5}]
    if look_centre:
        targets.append({"task": "gaze", "point": GAZE_CENTRE, "duration": 1.5})
    tl.append({"phase": f"grasp {side}" + (", look centre" if look_centre else ""), "set_target": targets})
    tl.append({"after": 1.5})
    tl.append({"when": {"task": "hand", "error_below": 0.01}, "timeout": 2.0})


def scenario() -> Dict[str, Any]:
    contacts: List[Dict[str, Any]] = [
        {"name": "right_foot", "frame": "r_sole", "size": list(SOLE), "mu": 0.7},
        {"name": "left_foot", "frame": "l_sole", "size": list(SOLE), "mu": 0.7},
    ]
    for side in ("left", "right"):
        contacts.append({"name": f"{side}_hand", "frame": f"{side[0]}_gripper", "shape": "rectangle", "size": [0.05, 0.05],
                         "normal": [0.0, 0.0, -1.0], "mu": 0.7, "active": False, "ramp": 0.5})
    contacts.append({"name": "seat", "frame": "waist", "shape": "rectangle", "size": [0.09, 0.20], "normal": [0.0, 0.0, -1.0],
                     "mu": 0.7, "active": False, "ramp": 0.5})
    tasks = [
        {"name": "joint_limits", "type": "joint_position_limits", "level": 0, "margin": 0.02, "preview": 0.2},
        {"name": "velocity_limits", "type": "joint_velocity_limits", "level": 1},
        {"name": "balance", "type": "capture_point", "level": 2, **balance_box()},
        {"name": "waist", "type": "se3", "level": 5, "frame": "waist", "mask": ["z", "ry", "rz"], "kp": 20.0},
        {"name": "com", "type": "com", "level": 5, "mask": ["x", "y"], "kp": 20.0},
        {"name": "posture", "type": "posture", "level": 6, "kp": 10.0},
    ]
    tl: List[Dict[str, Any]] = []
    tl.append({"at": 0.3, "phase": "look left, bend", "set_target": [{"task": "waist", "offset": [0.0, 0.0, -0.10], "duration": 2.0}],
               "add_task": [{"name": "gaze", "type": "gaze", "level": 4, "frame": "head_camera", "point": GAZE_LEFT, "kp": 10.0,
                             "duration": 3.0}]})
    hand_reach(tl, "left", {"after": 2.5, "phase": "pre-grasp left"}, look_centre=False)
    tl.append({"phase": "left armrest contact", "remove_task": ["hand", "balance"], "add_contact": ["left_hand"]})
    tl.append({"after": 0.3, "phase": "shift the CoM back", "set_target": [{"task": "com", "position": [0.0, 0.0, 0.0], "duration": 2.0}]})
    tl.append({"after": 0.6, "phase": "look centre", "set_target": [{"task": "gaze", "point": GAZE_CENTRE, "duration": 2.0}]})
    tl.append({"after": 2.0, "phase": "look right", "set_target": [{"task": "gaze", "point": GAZE_RIGHT, "duration": 3.0}]})
    hand_reach(tl, "right", {"after": 0.3, "phase": "pre-grasp right"}, look_centre=True)
    tl.append({"phase": "right armrest contact", "remove_task": ["hand"], "add_contact": ["right_hand"]})
    # The waist goes to 5 mm below the seat top over 6 s (it touches at 0.74 cm/s; at 2.9 cm/s over
    # 3 s: a 1,316 N impact in the native simulator), the CoM back over the seat with it, and the
    # pelvis roll is levelled so that the seat block lands on its face (rolled 1.3–1.4° on rapier it
    # landed on a corner, then struck the seat with its far one: 2 kN).
    tl.append({"after": 0.6, "phase": "lower the waist", "set_target": [
        {"task": "waist", "position": [0.0, 0.0, r(SEAT_TOP - 0.005)], "duration": 6.0},
        {"task": "com", "position": [-0.08, 0.0, 0.0], "duration": 3.0}],
        "add_task": [{"name": "waist_roll", "type": "se3", "level": 5, "frame": "waist", "mask": ["rx"], "rpy": DOWN,
                      "kp": 20.0, "duration": 3.0}]})
    tl.append({"when": {"contact": "waist", "min_force": 5.0}, "timeout": 5.0, "phase": "seat touched", "add_contact": ["seat"],
               "remove_task": ["waist", "waist_roll"]})
    tl.append({"after": 1.5, "phase": "seated", "stop": True})
    checks = {
        "min_base_height": 0.40,
        "slip_frames": ["r_sole", "l_sole"],
        "max_slip": 0.01,
        "timeline_completed": True,
        "joint_limits": True,
        "load_sharing": {"min_contacts": 4, "min_share": 0.05, "window": 0.2},
        "com_in_support": {},
        "max_unplanned_force": 20.0,
        "max_contact_transient": 300.0,
        "final_frame": [{"frame": "waist", "z": SEAT_TOP, "tol": 0.01, "xy_lo": [-0.48, -0.15], "xy_hi": [-0.12, 0.15],
                         "min_force": 50.0}],
    }
    return {
        "name": "armchair",
        "description": "hrp2c grasps both armrests of an armchair behind it and sits down on the seat",
        "duration": 25.0,
        "dt": 0.001,
        "robot": {"urdf": "../robots/hrp2c/hrp2c.urdf"},
        "scene": {"file": "../crates/sim/scenes/armchair.toml"},
        "initial": {"base_position": [STANCE_X, 0.0, 0.705],
                    "joints": {"RLEG_JOINT2": -0.2, "RLEG_JOINT3": 0.4, "RLEG_JOINT4": -0.2, "LLEG_JOINT2": -0.2,
                               "LLEG_JOINT3": 0.4, "LLEG_JOINT4": -0.2, "RARM_JOINT3": -0.5, "LARM_JOINT3": -0.5}},
        # The waist + CoM level damped (2e-2) towards the regularization's target, as the TOML.
        "controller": {"formulation": "reduced", "level_damping": {"5": 0.02}, "damping_anchor": "start"},
        "sim": {"backend": "native", "mode": "torque"},
        "contacts": contacts,
        "tasks": tasks,
        "timeline": tl,
        "checks": checks,
    }


def scenario_text() -> str:
    import osid

    return osid.scenario_toml(scenario())


def main(argv: List[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--print", action="store_true", help="print the scenario as TOML")
    ap.add_argument("--out", help="MCAP log of the run")
    ap.add_argument("--plots", help="render the thesis's figures from the log into this directory")
    ap.add_argument("--duration", type=float, help="cut the run short (s)")
    args = ap.parse_args(argv)
    if args.print:
        print(scenario_text(), end="")
        return 0
    import osid

    opts: Dict[str, Any] = {"base_dir": str(ROOT / "scenarios")}
    if args.duration:
        opts["duration"] = args.duration
    res = osid.run_scenario(scenario_text(), out=args.out, force=True, **opts)
    print(res.get("report", res))
    if args.plots and args.out:
        import osid.capture
        import osid.plot

        osid.plot.render(osid.capture.Log(args.out), args.plots)
    return 0 if res.get("passed") else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
