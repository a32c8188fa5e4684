#!/usr/bin/env python3
"""Generate robots/hrp2c/hrp2c.urdf, an HRP-2-class humanoid ("hrp2c", c for clone).

The model is written from the public HRP-2 specifications (Kaneko et al., "Humanoid Robot HRP-2",
ICRA 2004: 1.54 m, 58 kg, 30 DoF) and the usual HRP-2 link lengths; it is *not* derived from any
published URDF/VRML file. Every link's mass, centre of mass and inertia tensor is computed here from
a small set of solid primitives (boxes, cylinders) with chosen masses, so that the inertias are
physically valid by construction and the model is reproducible. The same primitives are emitted as
collision and visual geometry.

Usage:  python3 robots/hrp2c/generate.py            # (re)writes hrp2c.urdf next to this script
        python3 robots/hrp2c/generate.py --check    # exit 1 if hrp2c.urdf is not up to date

Only the Python standard library is used (no numpy), so the generator runs anywhere.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

PI = math.pi


def deg(x: float) -> float:
    return x * PI / 180.0


# ----------------------------------------------------------------------------------------------
# Small 3x3 linear algebra (lists of lists), enough for inertia bookkeeping and RPY conversion.
# ----------------------------------------------------------------------------------------------


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def matvec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, 0, s], [0, 1, 0], [-s, 0, c]]


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def rpy_to_mat(rpy):
    """URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll)."""
    r, p, y = rpy
    return matmul(rot_z(y), matmul(rot_y(p), rot_x(r)))


def mat_to_rpy(m):
    """Inverse of rpy_to_mat (handles the pitch = +-pi/2 singularity); result is checked."""
    sp = -m[2][0]
    if abs(sp) > 1.0 - 1e-12:
        p = math.copysign(PI / 2, sp)
        r = 0.0
        y = math.atan2(-m[0][1], m[1][1])
    else:
        p = math.asin(sp)
        r = math.atan2(m[2][1], m[2][2])
        y = math.atan2(m[1][0], m[0][0])
    back = rpy_to_mat((r, p, y))
    assert all(abs(back[i][j] - m[i][j]) < 1e-9 for i in range(3) for j in range(3)), (m, back)
    return (r, p, y)


def from_columns(x, y, z):
    """Rotation matrix whose columns are the given frame axes (expressed in the parent frame)."""
    m = [[x[i], y[i], z[i]] for i in range(3)]
    # right-handed orthonormal check
    cross = [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]]
    assert all(abs(cross[i] - z[i]) < 1e-12 for i in range(3)), "frame is not right-handed"
    return m


# ----------------------------------------------------------------------------------------------
# Primitive shapes with mass -> composite rigid-body inertia.
# ----------------------------------------------------------------------------------------------

AXIS_RPY = {"x": (0.0, PI / 2, 0.0), "y": (PI / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}


@dataclass
class Shape:
    kind: str  # "box" | "cylinder" | "sphere"
    dims: tuple  # box: (sx, sy, sz); cylinder: (radius, length); sphere: (radius,)
    xyz: tuple  # centre of the primitive in the link frame
    mass: float  # kg; 0 => geometry only (no contribution to the inertia)
    axis: str = "z"  # cylinder axis in the link frame
    material: str = "grey"
    name: str = ""

    @property
    def rpy(self):
        return AXIS_RPY[self.axis] if self.kind == "cylinder" else (0.0, 0.0, 0.0)

    def local_inertia(self):
        m = self.mass
        if self.kind == "box":
            sx, sy, sz = self.dims
            d = [m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12]
        elif self.kind == "cylinder":
            r, h = self.dims
            a = m * (3 * r**2 + h**2) / 12
            d = [a, a, m * r**2 / 2]
        elif self.kind == "sphere":
            (r,) = self.dims
            d = [2 * m * r**2 / 5] * 3
        else:
            raise ValueError(self.kind)
        return [[d[0], 0, 0], [0, d[1], 0], [0, 0, d[2]]]

    def mirrored(self):
        x, y, z = self.xyz
        return Shape(self.kind, self.dims, (x, -y, z), self.mass, self.axis, self.material, self.name)


def composite_inertia(shapes):
    """Mass, CoM and inertia (about the CoM, link axes) of a union of solid primitives."""
    massive = [s for s in shapes if s.mass > 0]
    mass = sum(s.mass for s in massive)
    com = [sum(s.mass * s.xyz[i] for s in massive) / mass for i in range(3)]
    inertia = [[0.0] * 3 for _ in range(3)]
    for s in massive:
        rot = rpy_to_mat(s.rpy)
        ic = matmul(rot, matmul(s.local_inertia(), transpose(rot)))
        d = [s.xyz[i] - com[i] for i in range(3)]
        dd = sum(v * v for v in d)
        for i in range(3):
            for j in range(3):
                inertia[i][j] += ic[i][j] + s.mass * ((dd if i == j else 0.0) - d[i] * d[j])
    return mass, com, inertia


# ----------------------------------------------------------------------------------------------
# Robot description.
# ----------------------------------------------------------------------------------------------

# Main dimensions (m).
HIP_Y = 0.06  # lateral offset of the hip joint centre from the waist centre line
THIGH = 0.30  # hip pitch axis -> knee axis
SHANK = 0.30  # knee axis -> ankle pitch axis
ANKLE_H = 0.105  # ankle axes -> sole plane
SOLE_L, SOLE_W, SOLE_T = 0.24, 0.136, 0.02  # sole length (x), width (y), plate thickness
SOLE_DX, SOLE_DY = 0.015, 0.015  # sole centre offset from the ankle: forward, outward
ANKLE_FT_Z = -0.07  # F/T sensor frame below the ankle axes (0.035 above the sole)
CHEST_XYZ = (0.032, 0.0, 0.3507)  # waist (hip centre height) -> chest yaw axis
HEAD_XYZ = (-0.007, 0.0, 0.2905)  # chest -> neck yaw axis
SHOULDER_XYZ = (0.008, -0.250, 0.1855)  # chest -> right shoulder
UPPER_ARM = 0.25  # shoulder -> elbow
FOREARM = 0.25  # elbow -> wrist
HEAD_TOP_Z = 0.195  # neck pitch axis -> top of the head
SEAT_XYZ = (-0.105, 0.0, -0.10)  # seat-contact patch centre (bottom of the pelvis), in BODY
GRIP_PATCH = 0.05  # gripper contact patch side (m)
PAD_T = 0.004  # gripper pad thickness (m): the palm's rear face is the pad, the patch's size
WAIST_HEIGHT = ANKLE_H + SHANK + THIGH  # BODY origin above the sole plane, straight stance

# Limits: (lower_deg, upper_deg, effort_Nm, velocity_rad_s). Right side; the left side mirrors
# roll/yaw joints (lower, upper) -> (-upper, -lower) and keeps pitch joints.
LEG = [
    # name suffix, axis, lower, upper, effort, velocity, description
    ("JOINT0", "z", -45.0, 30.0, 100.0, 4.0, "hip yaw"),
    ("JOINT1", "x", -35.0, 20.0, 200.0, 4.0, "hip roll"),
    ("JOINT2", "y", -125.0, 42.0, 250.0, 5.0, "hip pitch"),
    ("JOINT3", "y", -2.0, 150.0, 300.0, 5.0, "knee pitch"),
    ("JOINT4", "y", -75.0, 42.0, 200.0, 5.0, "ankle pitch"),
    ("JOINT5", "x", -20.0, 35.0, 150.0, 4.0, "ankle roll"),
]
TRUNK = [
    ("CHEST_JOINT0", "z", -45.0, 45.0, 150.0, 3.0, "chest yaw"),
    ("CHEST_JOINT1", "y", -5.0, 60.0, 250.0, 3.0, "chest pitch"),
    ("HEAD_JOINT0", "z", -45.0, 45.0, 15.0, 6.0, "neck yaw"),
    ("HEAD_JOINT1", "y", -30.0, 45.0, 15.0, 6.0, "neck pitch"),
]
ARM = [
    ("JOINT0", "y", -180.0, 60.0, 100.0, 4.0, "shoulder pitch"),
    ("JOINT1", "x", -95.0, 10.0, 100.0, 4.0, "shoulder roll"),
    ("JOINT2", "z", -92.0, 92.0, 60.0, 5.0, "shoulder yaw"),
    ("JOINT3", "y", -137.0, 2.0, 80.0, 5.0, "elbow pitch"),
    ("JOINT4", "z", -92.0, 92.0, 30.0, 6.0, "wrist yaw"),
    ("JOINT5", "y", -92.0, 92.0, 30.0, 6.0, "wrist pitch"),
    ("JOINT6", "y", -60.0, 16.0, 10.0, 3.0, "gripper (- opens, + closes)"),
]
AXES = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}
MIRRORED_AXES = {"x", "z"}  # roll and yaw joints get mirrored limits on the left side


@dataclass
class Link:
    name: str
    shapes: list = field(default_factory=list)  # empty => massless frame link


@dataclass
class Joint:
    name: str
    parent: str
    child: str
    xyz: tuple
    rpy: tuple = (0.0, 0.0, 0.0)
    kind: str = "fixed"
    axis: str = "z"
    limits: tuple | None = None  # (lower_rad, upper_rad, effort, velocity)
    description: str = ""


def box(dims, xyz, mass, material="grey", name=""):
    return Shape("box", dims, xyz, mass, material=material, name=name)


def cyl(r, h, xyz, mass, axis="z", material="grey", name=""):
    return Shape("cylinder", (r, h), xyz, mass, axis=axis, material=material, name=name)


def right_leg_links():
    """Right-leg link shapes in each link's own frame (origin on the joint axis)."""
    z_sole = -ANKLE_H
    return {
        "LINK0": [cyl(0.050, 0.060, (0.0, 0.0, 0.040), 1.2, "z", "dark")],  # hip yaw housing
        "LINK1": [box((0.100, 0.080, 0.080), (0.0, 0.0, 0.0), 1.0, "dark")],  # hip roll/pitch block
        "LINK2": [box((0.110, 0.100, 0.240), (0.0, 0.0, -0.150), 4.0, "silver")],  # thigh
        "LINK3": [box((0.100, 0.090, 0.240), (0.0, 0.0, -0.140), 2.2, "silver")],  # shank
        "LINK4": [box((0.060, 0.060, 0.060), (0.0, 0.0, 0.0), 0.7, "dark")],  # ankle cross
        "LINK5": [  # foot: ankle block + sole plate (bottom face == sole plane)
            box((0.100, 0.080, 0.065), (0.0, 0.0, -0.0525), 0.8, "dark", "ankle_block"),
            box((SOLE_L, SOLE_W, SOLE_T), (SOLE_DX, -SOLE_DY, z_sole + SOLE_T / 2), 0.6, "blue",
                "sole"),
        ],
    }


def right_arm_links():
    return {
        "LINK0": [cyl(0.050, 0.080, (0.0, 0.0, 0.0), 1.0, "y", "dark")],  # shoulder pitch housing
        "LINK1": [box((0.080, 0.080, 0.080), (0.0, 0.0, 0.0), 0.6, "dark")],  # shoulder roll
        "LINK2": [cyl(0.045, 0.160, (0.0, 0.0, -0.140), 1.6, "z", "silver")],  # upper arm
        "LINK3": [cyl(0.040, 0.180, (0.0, 0.0, -0.120), 1.0, "z", "silver")],  # elbow + forearm
        "LINK4": [cyl(0.035, 0.050, (0.0, 0.0, 0.0), 0.5, "z", "dark")],  # wrist yaw
        "LINK5": [  # hand: palm box + the gripper pad (its rear face == the patch plane)
            box((0.070 - PAD_T, 0.060, 0.140), (-0.005 + PAD_T / 2, 0.0, -0.090), 0.47, "dark",
                "palm"),
            box((PAD_T, GRIP_PATCH, GRIP_PATCH), (-0.040 + PAD_T / 2, 0.0, -0.100), 0.03, "blue",
                "pad"),
        ],
        "LINK6": [box((0.020, 0.040, 0.100), (0.0, 0.0, -0.050), 0.15, "blue", "finger")],
    }


# Gripper: the finger (LINK6) pivots about y in front of the palm (LINK5, the fixed jaw); q6 > 0
# swings the finger tip backwards onto the palm (closes), q6 < 0 opens. The contact patch is on
# the rear face of the palm (the rear part of the open gripper), 0.10 m below the wrist axes.
FINGER_PIVOT = (0.045, 0.0, -0.060)  # in RARM_LINK5; 5 mm gap between finger and palm at q6 = 0
GRIP_PATCH_XYZ = (-0.040, 0.0, -0.100)  # on the rear face of the palm box (x = -0.005 - 0.035)
# patch frame: z out of the patch (backwards at q0), x towards the finger tips, y = z cross x
GRIP_PATCH_ROT = from_columns((0, 0, -1), (0, -1, 0), (-1, 0, 0))
# camera (computer-vision convention): z forward (optical axis), x right, y down
CAMERA_ROT = from_columns((0, -1, 0), (0, 0, -1), (1, 0, 0))
CAMERA_XYZ = (0.100, 0.0, 0.100)  # in HEAD_LINK1, just behind the face plate
# waist / seat frame: bottom of the pelvis, z pointing down (out of the seat patch), x forward
WAIST_ROT = from_columns((1, 0, 0), (0, -1, 0), (0, 0, -1))
# seat block: rear-lower part of the pelvis, from the seat plane up to the pelvis box (z = 0.045);
# it stays 5 mm behind the thighs at q = 0 so that no non-adjacent bodies touch in the zero pose.
SEAT_BOX = ((0.090, 0.200, 0.145), (SEAT_XYZ[0], 0.0, SEAT_XYZ[2] + 0.0725))


def build():
    links: list[Link] = []
    joints: list[Joint] = []

    links.append(
        Link(
            "BODY",
            [
                box((0.220, 0.260, 0.255), (-0.010, 0.0, 0.1725), 8.0, "grey", "pelvis"),
                box(SEAT_BOX[0], SEAT_BOX[1], 1.2, "blue", "seat"),
            ],
        )
    )

    def lim(lo, up, eff, vel):
        return (deg(lo), deg(up), eff, vel)

    # ---- trunk and head
    links.append(Link("CHEST_LINK0", [cyl(0.060, 0.060, (0.0, 0.0, 0.0), 0.8, "z", "dark")]))
    links.append(
        Link(
            "CHEST_LINK1",
            [
                box((0.240, 0.300, 0.280), (-0.010, 0.0, 0.120), 10.0, "grey", "chest"),
                box((0.100, 0.240, 0.240), (-0.180, 0.0, 0.120), 3.5, "dark", "backpack"),
            ],
        )
    )
    links.append(Link("HEAD_LINK0", [cyl(0.030, 0.050, (0.0, 0.0, 0.0), 0.4, "z", "dark")]))
    links.append(
        Link(
            "HEAD_LINK1",
            [box((0.200, 0.160, 0.200), (0.010, 0.0, HEAD_TOP_Z - 0.100), 2.4, "grey", "head")],
        )
    )
    t = {n: (a, lo, up, e, v, d) for n, a, lo, up, e, v, d in TRUNK}

    def trunk_joint(name, parent, child, xyz):
        a, lo, up, e, v, d = t[name]
        joints.append(Joint(name, parent, child, xyz, kind="revolute", axis=a,
                            limits=lim(lo, up, e, v), description=d))

    trunk_joint("CHEST_JOINT0", "BODY", "CHEST_LINK0", CHEST_XYZ)
    trunk_joint("CHEST_JOINT1", "CHEST_LINK0", "CHEST_LINK1", (0.0, 0.0, 0.0))
    trunk_joint("HEAD_JOINT0", "CHEST_LINK1", "HEAD_LINK0", HEAD_XYZ)
    trunk_joint("HEAD_JOINT1", "HEAD_LINK0", "HEAD_LINK1", (0.0, 0.0, 0.0))

    # ---- arms
    arm_offsets = [SHOULDER_XYZ, (0, 0, 0), (0, 0, 0), (0, 0, -UPPER_ARM), (0, 0, -FOREARM),
                   (0, 0, 0), FINGER_PIVOT]
    for side, sgn in (("R", 1.0), ("L", -1.0)):
        shapes = right_arm_links()
        parent = "CHEST_LINK1"
        for k, (suffix, a, lo, up, e, v, d) in enumerate(ARM):
            link = f"{side}ARM_LINK{k}"
            sh = shapes[f"LINK{k}"]
            if sgn < 0:
                sh = [s.mirrored() for s in sh]
                if a in MIRRORED_AXES:
                    lo, up = -up, -lo
            x, y, z = arm_offsets[k]
            links.append(Link(link, sh))
            joints.append(Joint(f"{side}ARM_{suffix}", parent, link, (x, sgn * y, z),
                                kind="revolute", axis=a, limits=lim(lo, up, e, v), description=d))
            parent = link

    # ---- legs
    leg_offsets = [(0, -HIP_Y, 0), (0, 0, 0), (0, 0, 0), (0, 0, -THIGH), (0, 0, -SHANK), (0, 0, 0)]
    for side, sgn in (("R", 1.0), ("L", -1.0)):
        shapes = right_leg_links()
        parent = "BODY"
        for k, (suffix, a, lo, up, e, v, d) in enumerate(LEG):
            link = f"{side}LEG_LINK{k}"
            sh = shapes[f"LINK{k}"]
            if sgn < 0:
                sh = [s.mirrored() for s in sh]
                if a in MIRRORED_AXES:
                    lo, up = -up, -lo
            x, y, z = leg_offsets[k]
            links.append(Link(link, sh))
            joints.append(Joint(f"{side}LEG_{suffix}", parent, link, (x, sgn * y, z),
                                kind="revolute", axis=a, limits=lim(lo, up, e, v), description=d))
            parent = link

    # ---- frames (massless links on fixed joints; Pinocchio keeps them as frames)
    frames = []  # (name, parent link, xyz, rotation matrix)
    ident = rpy_to_mat((0, 0, 0))
    for side, sgn in (("r", 1.0), ("l", -1.0)):
        foot = f"{side.upper()}LEG_LINK5"
        cx, cy, cz = SOLE_DX, -sgn * SOLE_DY, -ANKLE_H
        frames.append((f"{side}_sole", foot, (cx, cy, cz), ident))
        for tag, dx, dy in (("fl", 1, 1), ("fr", 1, -1), ("bl", -1, 1), ("br", -1, -1)):
            frames.append((f"{side}_sole_{tag}", foot,
                           (cx + dx * SOLE_L / 2, cy + dy * SOLE_W / 2, cz), ident))
        frames.append((f"{side}_ankle", foot, (0.0, 0.0, ANKLE_FT_Z), ident))

        hand = f"{side.upper()}ARM_LINK5"
        frames.append((f"{side}_wrist", hand, (0.0, 0.0, 0.0), ident))
        frames.append((f"{side}_gripper", hand, GRIP_PATCH_XYZ, GRIP_PATCH_ROT))
        h = GRIP_PATCH / 2
        for i, (u, v) in enumerate(((h, h), (-h, h), (-h, -h), (h, -h))):
            off = matvec(GRIP_PATCH_ROT, (u, v, 0.0))
            p = tuple(GRIP_PATCH_XYZ[j] + off[j] for j in range(3))
            frames.append((f"{side}_gripper_c{i}", hand, p, GRIP_PATCH_ROT))

    frames.append(("waist", "BODY", SEAT_XYZ, WAIST_ROT))
    frames.append(("head_camera", "HEAD_LINK1", CAMERA_XYZ, CAMERA_ROT))
    frames.append(("head_top", "HEAD_LINK1", (0.010, 0.0, HEAD_TOP_Z), ident))

    for name, parent, xyz, rot in frames:
        links.append(Link(name))
        joints.append(Joint(f"{name}_joint", parent, name, xyz, mat_to_rpy(rot)))

    return links, joints


# ----------------------------------------------------------------------------------------------
# URDF writer.
# ----------------------------------------------------------------------------------------------

MATERIALS = {
    "grey": (0.60, 0.62, 0.66, 1.0),
    "silver": (0.80, 0.82, 0.85, 1.0),
    "dark": (0.25, 0.26, 0.30, 1.0),
    "blue": (0.15, 0.30, 0.70, 1.0),
}


def f(x: float) -> str:
    s = f"{x:.12g}"
    return "0" if s in ("-0", "0") else s


def vec(v) -> str:
    return " ".join(f(x) for x in v)


def geometry_xml(s: Shape) -> str:
    if s.kind == "box":
        return f'<box size="{vec(s.dims)}"/>'
    if s.kind == "cylinder":
        return f'<cylinder radius="{f(s.dims[0])}" length="{f(s.dims[1])}"/>'
    return f'<sphere radius="{f(s.dims[0])}"/>'


def link_xml(link: Link) -> list[str]:
    if not link.shapes:
        return [f'  <link name="{link.name}"/>']
    mass, com, inertia = composite_inertia(link.shapes)
    out = [f'  <link name="{link.name}">', "    <inertial>",
           f'      <origin xyz="{vec(com)}" rpy="0 0 0"/>', f'      <mass value="{f(mass)}"/>',
           '      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>'.format(
               *(f(inertia[i][j]) for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)))),
           "    </inertial>"]
    for i, s in enumerate(link.shapes):
        gname = f"{link.name}_{s.name or i}"
        origin = f'<origin xyz="{vec(s.xyz)}" rpy="{vec(s.rpy)}"/>'
        out += [f'    <visual name="{gname}">', f"      {origin}",
                f"      <geometry>{geometry_xml(s)}</geometry>",
                f'      <material name="{s.material}"/>', "    </visual>"]
        out += [f'    <collision name="{gname}">', f"      {origin}",
                f"      <geometry>{geometry_xml(s)}</geometry>", "    </collision>"]
    out.append("  </link>")
    return out


def joint_xml(j: Joint) -> list[str]:
    out = [f'  <joint name="{j.name}" type="{j.kind}">',
           f'    <parent link="{j.parent}"/>', f'    <child link="{j.child}"/>',
           f'    <origin xyz="{vec(j.xyz)}" rpy="{vec(j.rpy)}"/>']
    if j.kind == "revolute":
        lo, up, e, v = j.limits
        out += [f'    <axis xyz="{vec(AXES[j.axis])}"/>',
                f'    <limit lower="{f(lo)}" upper="{f(up)}" effort="{f(e)}" velocity="{f(v)}"/>']
    out.append("  </joint>")
    return out


def pinocchio_order(links, joints):
    """Depth-first order, siblings sorted by joint name (what urdfdom/Pinocchio produce).

    Writing the file in this order makes a file-order parser agree with Pinocchio."""
    children = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    out = []

    def visit(link):
        for j in sorted(children.get(link, []), key=lambda j: j.name):
            out.append(j)
            visit(j.child)

    visit("BODY")
    assert len(out) == len(joints)
    return out


def to_urdf() -> str:
    links, joints = build()
    joints = pinocchio_order(links, joints)
    by_name = {l.name: l for l in links}
    total = sum(composite_inertia(l.shapes)[0] for l in links if l.shapes)
    lines = ['<?xml version="1.0"?>',
             "<!-- hrp2c: HRP-2-class humanoid (30 DoF). GENERATED by robots/hrp2c/generate.py;",
             "     do not edit by hand. See robots/hrp2c/README.md for sources and conventions.",
             f"     total mass {total:.3f} kg; BODY origin {WAIST_HEIGHT:.3f} m above the soles"
             " at q = 0. -->",
             '<robot name="hrp2c">']
    for name, rgba in MATERIALS.items():
        lines.append(f'  <material name="{name}"><color rgba="{vec(rgba)}"/></material>')
    lines += link_xml(by_name["BODY"])
    for j in joints:  # each child link right before its parent joint, in tree order
        lines += link_xml(by_name[j.child])
        lines += joint_xml(j)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


URDF_PATH = Path(__file__).resolve().with_name("hrp2c.urdf")


def main(argv) -> int:
    text = to_urdf()
    if "--check" in argv:
        if not URDF_PATH.exists() or URDF_PATH.read_text() != text:
            print(f"{URDF_PATH} is out of date; run {Path(__file__).name}", file=sys.stderr)
            return 1
        return 0
    URDF_PATH.write_text(text)
    print(f"wrote {URDF_PATH}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
