"""hrp2c climbs a ladder (thesis §4.1.2), built in code.

The scenario and its ladder are computed here from a handful of geometric parameters (the
ladder's pitch, the rung spacing and tread depth, where the robot stands, where a foot and a hand
go on a rung), then either run closed loop in the native simulator or written out:

    python py/examples/ladder.py                  # run it (osid.run_scenario), print the summary
    python py/examples/ladder.py --out ladder.mcap
    python py/examples/ladder.py --write          # rewrite scenarios/ladder.toml and
                                                  # crates/sim/scenes/ladder.toml from this file

The committed `scenarios/ladder.toml` is this file's output (tests/python/test_examples.py
checks that they agree), so `osid run scenarios/ladder.toml` and this script run the same
scenario.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, Dict, List, Tuple

ROOT = Path(__file__).resolve().parents[2]

# --- geometry ------------------------------------------------------------------------------------
PITCH_DEG = 70.0  # ladder angle from the ground
RAIL_FOOT_X = 0.40  # rails' feet (x, m)
# The rails stand wider than a person's ladder (inner faces at ±0.34 m): hrp2c's shoulders are
# ±0.25 m apart and their inward roll stops at 10°, so its hands go slightly wider than its
# shoulders (HAND_Y). With the hands at ±0.22 m between rails at ±0.27 m the shoulder rolls sat
# on their limits, the grippers rubbed the rails' inner faces and the climb failed with the
# library's default solver tolerances and joint-limit damping.
RAIL_Y = 0.36
RISE = 0.22  # vertical rung spacing (hrp2c's hip height is 0.78 of a person's: 0.28 m → 0.22 m)
N_RUNGS = 5
TREAD = (0.10, 0.68, 0.03)  # depth, width, thickness of a flat rung
STANCE_X = 0.26  # ankle x when standing in front of the ladder
FOOT_BACK = 0.09  # a foot's sole centre lands this far behind the tread's centre
FOOT_Y = 0.09  # hip roll adduction stops at 20°: feet a little wider than the hips (±0.06 m)
HAND_Y = 0.28
SOLE = (0.24, 0.136)
MASS = 58.0  # hrp2c (robots/hrp2c/README.md)
PI = math.pi

# --- the robot's names (another robot's generator, e.g. ladder_romeo.py, sets these) -----------
ROBOT = "hrp2c"
HIP_HEIGHT = 0.705  # m, for the scene's description
KNEE_LINKS = {"right": "RLEG_LINK3", "left": "LLEG_LINK3"}
UPPER_BODY_JOINTS = ["CHEST_*", "HEAD_*"]
IDLE_ARM_JOINTS = ["LARM_*"]  # the left arm's posture until the left hand moves
TRUNK_FRAME = "waist"
# Per hand ("right", "left"): its contact patch in its frame (`{side[0]}_gripper`), the frame's
# orientation on a rung (roll, pitch, yaw), and where the frame's origin is relative to the
# patch's centre once the hand lies on a rung (world axes): the hand targets are the patch's,
# shifted by it.
HAND_CONTACT: Dict[str, Dict[str, Any]] = {s: {"shape": "rectangle", "size": [0.05, 0.05], "normal": [0.0, 0.0, -1.0]} for s in ("right", "left")}
HAND_RPY: Dict[str, List[float]] = {}  # default: DOWN
HAND_OFFSET: Dict[str, Tuple[float, float, float]] = {s: (0.0, 0.0, 0.0) for s in ("right", "left")}
# Where a hand is first raised to, behind (x) and above (z) rung 3's rear edge and top: clear of
# the rung with the finger tips (hrp2c's ride 8.5 cm above its patch and 6 cm ahead of it).
HAND_RAISE = (0.11, 0.14)
HAND_RUNGS = (3, 4)  # the rungs the hands go to (first from the ground, then from rung 0)
COM_Z0 = 0.83  # the CoM's height before the first step; later heights rise with the rungs


def com_z(dz: float) -> float:
    """The CoM target's height `dz` above COM_Z0 on hrp2c's ladder, scaled by the rung spacing."""
    return COM_Z0 + dz * (RISE / 0.22)


def rung_top(k: int) -> float:
    return RISE * (k + 1)


def rung_x(k: int) -> float:
    """x of rung k's centre (the treads are centred on the rails' axis)."""
    zc = rung_top(k) - TREAD[2] / 2
    return RAIL_FOOT_X + zc / math.tan(math.radians(PITCH_DEG))


def rear_edge(k: int) -> float:
    return rung_x(k) - TREAD[0] / 2


def scene_toml() -> str:
    lean = 90.0 - PITCH_DEG
    length = 2.0
    cx = RAIL_FOOT_X + 0.5 * length * math.sin(math.radians(lean))
    cz = 0.5 * length * math.cos(math.radians(lean))
    out = [
        f"# A ladder leaning at {PITCH_DEG:g} degrees from the ground in front of the robot, sized to {ROBOT}",
        f"# (hip height {HIP_HEIGHT:g} m, about {HIP_HEIGHT / 0.9:.2f} of a person's, so its rungs are {RISE:g} m apart where a person's",
        f"# are 0.28 m): two rails (their feet at x = {RAIL_FOOT_X:g} m, y = ±{RAIL_Y:g} m) and {N_RUNGS} flat rungs",
        f"# (treads {TREAD[0] * 100:g} cm deep, {TREAD[1] * 100:g} cm wide, {TREAD[2] * 100:g} cm thick) with level tops at"
        f" {rung_top(0):.2f}, {rung_top(1):.2f}, ..., {rung_top(N_RUNGS - 1):.2f} m,",
        "# centred on the rails' axis. Flat treads, like a ship's ladder's, so that a forefoot and a",
        "# gripper patch can stand on them (scenarios/ladder.toml).",
        "# Generated by py/examples/ladder.py --write; edit that file, not this one.",
        'name = "ladder"',
        "friction = 1.0",
        "",
        "[[object]]",
        'name = "ground"',
        'type = "plane"',
    ]
    for side, y in (("left", RAIL_Y), ("right", -RAIL_Y)):
        out += ["", "[[object]]", f'name = "rail_{side}"', 'type = "box"', f"size = [0.05, 0.04, {length}]",
                f"position = [{cx:.5f}, {y}, {cz:.5f}]", f"rpy_deg = [0.0, {lean:g}, 0.0]"]
    for k in range(N_RUNGS):
        out += ["", "[[object]]", f'name = "rung{k}"', 'type = "box"', f"size = [{TREAD[0]}, {TREAD[1]}, {TREAD[2]}]",
                f"position = [{rung_x(k):.5f}, 0.0, {rung_top(k) - TREAD[2] / 2:.5f}]"]
    return "\n".join(out) + "\n"


# --- the scenario ------------------------------------------------------------------------------
DOWN = [PI, 0.0, 0.0]  # gripper patch facing down, fingers forward
LEVEL = [0.0, 0.0, 0.0]


def r3(v) -> List[float]:
    return [round(float(x), 4) for x in v]


class Timeline:
    def __init__(self) -> None:
        self.steps: List[Dict[str, Any]] = []
        self.tasks: set = set()

    def add(self, **step: Any) -> None:
        self.steps.append(step)


def hand_at(side: str, pos) -> List[float]:
    """The hand frame's target for the patch centre at `pos`."""
    return r3([p + o for p, o in zip(pos, HAND_OFFSET[side])])


def hand_task(side: str, pos, duration: float) -> Dict[str, Any]:
    return {"name": f"{side}_hand_task", "type": "se3", "level": 3, "frame": f"{side[0]}_gripper",
            "position": hand_at(side, pos), "rpy": HAND_RPY.get(side, DOWN), "kp": 15.0, "duration": duration}


def grasp(tl: Timeline, side: str, rung: int, first_move: Dict[str, Any], waypoints: List[Tuple[Tuple[float, float], float]],
          pre_dur: float, extra_remove: List[str] = ()) -> None:
    """A hand to `rung`: `first_move` (the first waypoint's step), then the waypoints, the
    pre-grasp 5 cm above the grasp, the grasp, and the contact once the simulator sees it."""
    y = -HAND_Y if side == "right" else HAND_Y
    x = rung_x(rung) - 0.005
    top = rung_top(rung)
    tl.add(**first_move)
    prev = first_move["add_task"][0]["duration"]
    for (wx, wz), d in waypoints:
        tl.add(after=prev, set_target=[{"task": f"{side}_hand_task", "position": hand_at(side, [wx, y, wz]), "duration": d}])
        prev = d
    tl.add(after=prev, phase=f"pre-grasp {side}, rung {rung}",
           set_target=[{"task": f"{side}_hand_task", "position": hand_at(side, [x, y, top + 0.05]), "duration": pre_dur}])
    tl.add(after=pre_dur)
    tl.add(when={"task": f"{side}_hand_task", "error_below": 0.02}, timeout=3.0)
    tl.add(phase=f"grasp {side}, rung {rung}",
           set_target=[{"task": f"{side}_hand_task", "position": hand_at(side, [x, y, top - 0.005]), "duration": 1.0}])
    tl.add(when={"contact": f"{side[0]}_gripper", "min_force": 5.0}, timeout=3.0, phase=f"{side} hand on rung {rung}",
           remove_task=[f"{side}_hand_task"], add_contact=[f"{side}_hand"])


def step(tl: Timeline, side: str, rung: int, off: str, com: List[float], waypoints: List[Tuple[Tuple[float, float], float, float]]) -> None:
    """A foot to `rung`: the CoM moves first, the old contact is ramped out, the foot and its
    knee follow waypoints (foot x, z; knee x; duration), then the foot lands and its contact is
    added once the simulator sees it."""
    y = -FOOT_Y if side == "right" else FOOT_Y
    knee = KNEE_LINKS[side]
    tl.add(after=0.5, phase=f"CoM before the {side} foot's step to rung {rung}",
           set_target=[{"task": "com", "position": r3(com), "duration": 1.5}])
    tl.add(after=1.5, phase=f"{side} foot off", remove_contact=[off])
    for i, ((fx, fz), kx, d) in enumerate(waypoints):
        foot = {"task": f"{side}_foot_task", "position": r3([fx, y, fz]), "duration": d}
        kn = {"task": f"{side}_knee_task", "position": r3([kx, 0.0, 0.0]), "duration": d}
        if i == 0:
            add = [{"name": f"{side}_foot_task", "type": "se3", "level": 3, "frame": f"{side[0]}_sole", "position": foot["position"],
                    "rpy": LEVEL, "kp": 20.0, "duration": d}]
            if f"{side}_knee_task" in tl.tasks:
                tl.add(after=0.5, phase=f"lift {side} foot", add_task=add, set_target=[kn])
            else:
                add.append({"name": f"{side}_knee_task", "type": "se3", "level": 3, "frame": knee, "position": kn["position"],
                            "mask": ["x"], "kp": 20.0, "duration": d})
                tl.add(after=0.5, phase=f"lift {side} foot", add_task=add)
                tl.tasks.add(f"{side}_knee_task")
        else:
            tl.add(after=prev, set_target=[foot, kn])
        prev = d
    land = [rung_x(rung) - FOOT_BACK, y, rung_top(rung) - 0.005]
    tl.add(after=prev, phase=f"step {side}, rung {rung}",
           set_target=[{"task": f"{side}_foot_task", "position": r3(land), "duration": 1.0}])
    # The knee task stays on the standing leg: it keeps the shin off the next rung's rear edge
    # while the body moves over the foot (without it the shins rested on rung 1 with 1.9 kN).
    tl.add(when={"contact": f"{side[0]}_sole", "min_force": 5.0}, timeout=3.0, phase=f"{side} foot on rung {rung}",
           remove_task=[f"{side}_foot_task"], add_contact=[f"{side}_foot_rung"],
           set_target=[{"task": f"{side}_knee_task", "position": r3([rear_edge(rung + 1) - 0.085, 0.0, 0.0]), "duration": 0.5}])


def scenario() -> Dict[str, Any]:
    rung_patch = [[FOOT_BACK - TREAD[0] / 2 + 0.005, -SOLE[1] / 2, 0.0], [SOLE[0] / 2, -SOLE[1] / 2, 0.0],
                  [SOLE[0] / 2, SOLE[1] / 2, 0.0], [FOOT_BACK - TREAD[0] / 2 + 0.005, SOLE[1] / 2, 0.0]]
    rung_patch = [r3(p) for p in rung_patch]
    contacts = []
    for side in ("right", "left"):
        contacts.append({"name": f"{side}_foot", "frame": f"{side[0]}_sole", "size": list(SOLE), "mu": 0.7, "ramp": 0.5})
    for side in ("right", "left"):
        contacts.append({"name": f"{side}_foot_rung", "frame": f"{side[0]}_sole", "shape": "points", "points": rung_patch,
                         "mu": 0.7, "active": False, "ramp": 0.5})
    for side in ("right", "left"):
        contacts.append({"name": f"{side}_hand", "frame": f"{side[0]}_gripper", **HAND_CONTACT[side], "mu": 0.7, "active": False, "ramp": 0.5})
    tasks = [
        {"name": "torque_limits", "type": "torque_limits", "level": 0},
        {"name": "joint_limits", "type": "joint_position_limits", "level": 0, "margin": 0.01, "preview": 0.2,
},
        {"name": "velocity_limits", "type": "joint_velocity_limits", "level": 1},
        # Force continuity: every contact's resultant force moves by at most 4 N per tick per
        # axis of its frame (0.7 %·m·g). Without this level the strict solutions of the nearly
        # singular CoM level below jumped on the ticks a contact entered or left the set (up to
        # 17.4 N/tick) and during the left foot's swing to rung 0 (18.1 N/tick).
        {"name": "force_rate", "type": "force_rate", "level": 2, "max_rate": 4000.0},
        {"name": "com", "type": "com", "level": 4, "kp": 20.0},
        {"name": "upper_body", "type": "posture", "level": 4, "joints": UPPER_BODY_JOINTS, "kp": 10.0},
        {"name": "left_arm", "type": "posture", "level": 4, "joints": IDLE_ARM_JOINTS, "kp": 10.0},
        {"name": "trunk", "type": "se3", "level": 5, "frame": TRUNK_FRAME, "mask": ["rx", "ry", "rz"], "kp": 20.0},
        {"name": "posture", "type": "posture", "level": 6, "kp": 10.0},
        {"name": "forces", "type": "force_regularization", "level": 7},
    ]
    tl = Timeline()
    # Hands to rung 3: raised behind and above the rung first (the finger rides 8.5 cm above the
    # patch and 6 cm ahead of it), then 5 cm above the grasp.
    h = HAND_RUNGS[0]
    for i, side in enumerate(("right", "left")):
        y = -HAND_Y if side == "right" else HAND_Y
        first = {"phase": f"raise {side} hand", "add_task": [hand_task(side, [rear_edge(h) - HAND_RAISE[0], y, rung_top(h) + HAND_RAISE[1]], 2.0)]}
        if i == 0:
            first = {"at": 0.5, **first}
        else:
            first = {"after": 0.5, "remove_task": ["left_arm"], **first}
        grasp(tl, side, h, first, [], 1.5)
    # Feet to rung 0, then hands to rung 4, then feet to rung 1.
    c0 = STANCE_X + 0.02
    step(tl, "right", 0, "right_foot", [c0, 0.0, com_z(0.0)],
         [((STANCE_X - 0.005, rung_top(0) + 0.03), rear_edge(1) - 0.10, 1.2),
          ((rung_x(0) - FOOT_BACK - 0.005, rung_top(0) + 0.05), rear_edge(1) - 0.07, 1.0)])
    # The CoM stays 8 cm behind rung 0's centre while the left foot leaves the ground: at 6 cm
    # the right knee task held the knee back, the CoM task pitched the trunk forward instead and
    # the head struck rung 4's rear edge (up to 1 kN).
    step(tl, "left", 0, "left_foot", [rung_x(0) - 0.08, -0.03, com_z(-0.01)],
         [((STANCE_X - 0.005, rung_top(0) + 0.03), rear_edge(1) - 0.10, 1.2),
          ((rung_x(0) - FOOT_BACK - 0.005, rung_top(0) + 0.05), rear_edge(1) - 0.07, 1.0)])
    h = HAND_RUNGS[1]
    for side in ("right", "left"):
        y = -HAND_Y if side == "right" else HAND_Y
        com = [rung_x(0) - 0.03, 0.03 if side == "right" else -0.03, com_z(0.17)]
        tl.add(after=0.5, phase=f"CoM before the {side} hand's move", set_target=[{"task": "com", "position": r3(com), "duration": 1.5}])
        tl.add(after=1.5, phase=f"{side} hand off", remove_contact=[f"{side}_hand"])
        # Up and back (the finger tip clears rung 4's rear edge), straight up past it, then over it.
        first = {"after": 0.5, "phase": f"raise {side} hand, rung {h}",
                 "add_task": [hand_task(side, [rear_edge(h) - 0.13, y, rung_top(h - 1) + 0.12], 1.5)]}
        grasp(tl, side, h, first, [((rear_edge(h) - 0.13, rung_top(h) + 0.08), 1.2)], 1.5)
    for side in ("right", "left"):
        com = [rung_x(1) - 0.06, 0.04 if side == "right" else -0.03, com_z(0.19)]
        off = f"{side}_foot_rung"
        # The toe on rung 0 is under rung 1's rear edge: back, up above rung 1, then over it.
        x0 = rung_x(0) - FOOT_BACK
        step(tl, side, 1, off, com,
             [((x0 - 0.06, rung_top(0) + 0.08), rear_edge(2) - 0.15, 1.0),
              ((x0 - 0.06, rung_top(1) + 0.05), rear_edge(2) - 0.11, 1.2),
              ((rung_x(1) - FOOT_BACK - 0.005, rung_top(1) + 0.04), rear_edge(2) - 0.07, 1.0)])
    tl.add(after=0.5, phase="CoM over both feet",
           set_target=[{"task": "com", "position": r3([rung_x(1) - 0.05, 0.0, com_z(0.39)]), "duration": 1.5}])
    tl.add(after=2.0, phase="climbed two rungs", stop=True)
    checks = {
        "min_base_height": 0.40,
        "timeline_completed": True,
        "joint_limits": True,
        "max_unplanned_force": 20.0,
        # 1 % of m·g per tick, the tasks issue's bound for force-continuous contact switches.
        "max_force_jump": round(0.01 * MASS * 9.81, 2),
        "final_frame": [{"frame": f"{s}_sole", "z": rung_top(1), "tol": 0.01, "min_force": 50.0} for s in ("r", "l")],
    }
    return {
        "name": "ladder",
        "description": f"hrp2c climbs two rungs of a {PITCH_DEG:g}° ladder, switching hand and foot contacts",
        "duration": 70.0,
        "dt": 0.001,
        "robot": {"urdf": "../robots/hrp2c/hrp2c.urdf"},
        "scene": {"file": "../crates/sim/scenes/ladder.toml"},
        "initial": {"base_position": [STANCE_X, 0.0, 0.705],
                    "joints": {"RLEG_JOINT2": -0.2, "RLEG_JOINT3": 0.4, "RLEG_JOINT4": -0.2, "LLEG_JOINT2": -0.2,
                               "LLEG_JOINT3": 0.4, "LLEG_JOINT4": -0.2, "RARM_JOINT3": -0.2, "LARM_JOINT3": -0.2}},
        # Damped least squares on the CoM (d = 3e-3), trunk and posture (1e-2) levels: with four
        # limbs constrained these levels are infeasible for long stretches and their strict
        # solutions jumped between ticks (single-tick force spikes of up to 240 N/tick). With
        # 1e-2 on the CoM level too, the ticks where a contact enters or leaves the set jumped
        # instead (up to 38 N/tick); without damping on it, the spikes came back (63 N/tick).
        # They pull towards the regularization's target, so each has one solution, warm or cold.
        "controller": {"formulation": "reduced", "level_damping": {"4": 0.003, "5": 0.01, "6": 0.01},
                       "damping_anchor": "reference"},
        "sim": {"backend": "native", "mode": "torque"},
        "contacts": contacts,
        "tasks": tasks,
        "timeline": tl.steps,
        "checks": checks,
    }


HEADER = """# Thesis case study §4.1.2: a humanoid climbs a ladder by switching hand and foot
# contacts, closed loop in the native simulator with torque control.
#
#   cargo run --release -p osid --features cli -- run scenarios/ladder.toml --out ladder.mcap --plots plots_ladder/ --force
#
# Generated by py/examples/ladder.py --write, which builds it in code from the ladder's geometry
# (edit that file, not this one; tests/python/test_examples.py checks that the two agree).
#
# Robot: hrp2c, our own checked model (robots/hrp2c) with the gripper-patch and sole frames (and
# the tuned stack) the armchair case study already uses. Romeo (the thesis's robot) on the same
# sequence is scenarios/ladder_romeo.toml (py/examples/ladder_romeo.py); it does not climb, see
# scenarios/README.md.
#
# Sequence (thesis Fig. 4.8): right hand, then left hand to rung 3 (each raised clear of the rung
# first, then a pre-grasp pose 5 cm above); right foot, then left foot to rung 0; the hands one
# after the other to rung 4; the feet one after the other to rung 1. Each limb's contact is
# removed (its force ramped to zero over 0.5 s) before it moves, and added (ramped up) when the
# simulator reports that the limb touches. A foot stands on a rung with its front (the ball of
# the foot), the heel over the gap, and a knee task keeps the knee behind the next rung while the
# foot moves and while it stands, as people climb. Before a foot leaves, the CoM moves towards the new support.
#
# Stack (lexicographic, level 0 first): [dynamics + contacts, on top] ≺ torque and joint
# position limits ≺ joint velocity limits ≺ contact-force rate (each contact's resultant within
# 4 N per tick of the last tick's, per axis) ≺ placement tasks of the free limbs (thesis (3.51))
# ≺ CoM, head and chest posture, the idle arm's posture ≺ pelvis orientation ≺ posture ≺
# least-norm contact forces. The head/chest and idle-arm postures sit at the CoM's level: with
# four limbs constrained, the least-norm solution otherwise spends the cheapest joints (the
# chest yawed 25° and swung the idle arm into the rungs).
#
# Ladder: rails at ±0.36 m (wider than a person's ladder) so that the hands go at ±0.28 m, a
# little wider than hrp2c's shoulders (±0.25 m; their inward roll stops at 10°), as the
# armchair's armrests do. With the hands at ±0.22 m between rails at ±0.27 m the shoulder rolls
# rested on their limits, the grippers rubbed the rails and the climb needed a tuned path.
#
# Solver settings: the library's defaults (joint-limit braking critically damped, ζ = 1;
# osid-hqp's tolerances 1e-12), plus damped least squares on the CoM level (3e-3), the trunk
# and the posture levels (1e-2); these levels stay infeasible for long stretches with four
# contacts, and their strict solutions jumped from tick to tick (force spikes up to 240 N/tick).
# The force-rate level is what makes the contact switches force-continuous: without it the
# strict solutions of the nearly singular CoM level (four limbs constrained) jumped on the ticks
# a contact entered or left the set, where the hierarchy changes shape and is solved cold (up to
# 17.4 N/tick, at 5 of the 14 switches over the tasks issue's bound), and during the left foot's
# swing to rung 0 (18.1 N/tick at 19.2 s, the hands).
#
# What holds (crates/scenario/tests/ladder.rs asserts it): all steps fire, no fall, joint
# limits kept, normal forces ≥ 0, both soles loaded on rung 1 and both grippers on rung 4 at
# the end, no unplanned contact (no other body touches the ladder with more than 20 N), and no
# contact's vertical force changes by more than the tasks issue's 1 %·m·g = 5.69 N in one tick,
# at the contact switches or anywhere else in the run (the largest is 4.00 N, the rate bound).
"""


def scenario_text() -> str:
    import osid

    return HEADER + osid.scenario_toml(scenario())


def cli(argv: List[str], doc: str, scenario_text_, scenario_file: str, scene_file: str) -> int:
    """`--write` (the scenario and its scene into the repository), else run it (`--out`,
    `--duration`) and print the summary. Shared with the other robots' generators."""
    ap = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help=f"rewrite {scenario_file} and {scene_file}")
    ap.add_argument("--out", help="MCAP log of the run")
    ap.add_argument("--duration", type=float, help="cut the run short (s)")
    args = ap.parse_args(argv)
    if args.write:
        (ROOT / scene_file).write_text(scene_toml())
        (ROOT / scenario_file).write_text(scenario_text_())
        print(f"wrote {scenario_file} and {scene_file}")
        return 0
    import osid

    opts: Dict[str, Any] = {"base_dir": str(ROOT / "scenarios")}
    if args.duration:
        opts["duration"] = args.duration
    res = osid.run_scenario(scenario_text_(), out=args.out, force=True, **opts)
    print(res["report"] if "report" in res else res)
    return 0 if res.get("passed") else 1


def main(argv: List[str]) -> int:
    return cli(argv, __doc__, scenario_text, "scenarios/ladder.toml", "crates/sim/scenes/ladder.toml")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
