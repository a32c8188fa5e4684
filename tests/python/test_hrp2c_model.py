"""Checks of the hrp2c robot model (robots/hrp2c/hrp2c.urdf) with Pinocchio as the oracle."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

ROOT = Path(__file__).resolve().parents[2]
ROBOT_DIR = ROOT / "robots" / "hrp2c"
URDF = ROBOT_DIR / "hrp2c.urdf"

# Pinocchio (urdfdom) visits the tree depth-first with siblings sorted by joint name, so this is
# the order of the 30 actuated joints in q[7:] / v[6:]. The URDF file lists them in this order too.
EXPECTED_JOINTS = (
    ["CHEST_JOINT0", "CHEST_JOINT1", "HEAD_JOINT0", "HEAD_JOINT1"]
    + [f"LARM_JOINT{i}" for i in range(7)]
    + [f"RARM_JOINT{i}" for i in range(7)]
    + [f"LLEG_JOINT{i}" for i in range(6)]
    + [f"RLEG_JOINT{i}" for i in range(6)]
)
EXPECTED_AXES = {
    **{f"{s}LEG_JOINT{i}": a for s in "RL" for i, a in enumerate("zxyyyx")},
    **{f"{s}ARM_JOINT{i}": a for s in "RL" for i, a in enumerate("yxzyzyy")},
    "CHEST_JOINT0": "z",
    "CHEST_JOINT1": "y",
    "HEAD_JOINT0": "z",
    "HEAD_JOINT1": "y",
}
SOLE_CORNERS = ["fl", "fr", "bl", "br"]
FRAMES = (
    [f"{s}_sole" for s in "rl"]
    + [f"{s}_sole_{c}" for s in "rl" for c in SOLE_CORNERS]
    + [f"{s}_gripper" for s in "rl"]
    + [f"{s}_gripper_c{i}" for s in "rl" for i in range(4)]
    + ["waist", "head_camera", "head_top"]
    + [f"{s}_wrist" for s in "rl"]
    + [f"{s}_ankle" for s in "rl"]
)
SOLE_LENGTH, SOLE_WIDTH = 0.24, 0.136


@pytest.fixture(scope="module")
def model():
    return pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())


@pytest.fixture(scope="module")
def geom(model):
    return pin.buildGeomFromUrdf(model, str(URDF), pin.COLLISION)


def placements(model, q):
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data


def frame(model, data, name):
    assert model.existFrame(name), name
    return data.oMf[model.getFrameId(name)]


def random_configuration(model, rng):
    q = pin.neutral(model)
    q[:3] = rng.uniform(-1.0, 1.0, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[7:] = rng.uniform(model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    return q


def test_generated_file_is_up_to_date():
    spec = importlib.util.spec_from_file_location("hrp2c_generate", ROBOT_DIR / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = gen  # dataclasses need the module to be registered
    try:
        spec.loader.exec_module(gen)
    finally:
        del sys.modules[spec.name]
    assert URDF.read_text() == gen.to_urdf(), "run robots/hrp2c/generate.py"


def test_dimensions(model):
    assert model.nq == 37
    assert model.nv == 36
    assert model.njoints == 32  # universe + free-flyer + 30
    assert model.names[1] == "root_joint"
    assert model.joints[1].shortname() == "JointModelFreeFlyer"
    assert model.frames[model.getFrameId("BODY")].parentJoint == 1  # BODY is the root link


def test_actuated_joints(model):
    names = list(model.names)[2:]
    assert names == EXPECTED_JOINTS
    for jid in range(2, model.njoints):
        joint = model.joints[jid]
        name = model.names[jid]
        assert joint.nq == 1 and joint.nv == 1, name
        assert joint.idx_q == 7 + jid - 2 and joint.idx_v == 6 + jid - 2, name
        assert joint.shortname() == f"JointModelR{EXPECTED_AXES[name].upper()}", name


def test_limits(model):
    lo, up = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    assert np.all(np.isfinite(lo)) and np.all(np.isfinite(up))
    assert np.all(lo < up)
    assert np.all(lo <= 0.0) and np.all(up >= 0.0), "q = 0 (straight stance) must be feasible"
    assert np.all(up - lo <= 2 * np.pi)
    effort, velocity = model.effortLimit[6:], model.velocityLimit[6:]
    assert np.all(effort > 0) and np.all(effort <= 500)
    assert np.all(velocity > 0) and np.all(velocity <= 20)
    # left/right mirror symmetry: pitch joints identical, roll/yaw joints mirrored
    def idx(name):
        return model.joints[model.getJointId(name)].idx_q

    for limb, n in (("LEG", 6), ("ARM", 7)):
        for i in range(n):
            r, l = idx(f"R{limb}_JOINT{i}"), idx(f"L{limb}_JOINT{i}")
            if EXPECTED_AXES[f"R{limb}_JOINT{i}"] == "y":
                expect = (model.lowerPositionLimit[r], model.upperPositionLimit[r])
            else:
                expect = (-model.upperPositionLimit[r], -model.lowerPositionLimit[r])
            assert np.allclose((model.lowerPositionLimit[l], model.upperPositionLimit[l]), expect)


def test_total_mass(model):
    mass = pin.computeTotalMass(model)
    assert 56.0 <= mass <= 60.0
    assert all(model.inertias[j].mass > 0 for j in range(1, model.njoints))


def test_frames_exist(model):
    for name in FRAMES:
        assert model.existFrame(name), name


def test_soles_coplanar_and_level(model, geom):
    data = placements(model, pin.neutral(model))
    r, l = frame(model, data, "r_sole"), frame(model, data, "l_sole")
    assert np.allclose(r.rotation, np.eye(3)) and np.allclose(l.rotation, np.eye(3))
    z0 = r.translation[2]
    assert l.translation[2] == pytest.approx(z0, abs=1e-12)
    assert r.translation[1] < 0 < l.translation[1]
    assert r.translation[0] == pytest.approx(l.translation[0])
    assert r.translation[1] == pytest.approx(-l.translation[1])
    assert z0 == pytest.approx(-0.705, abs=0.02)  # waist height in straight stance ~0.70 m
    for s in "rl":
        c = frame(model, data, f"{s}_sole").translation
        corners = np.array([frame(model, data, f"{s}_sole_{k}").translation for k in SOLE_CORNERS])
        assert np.allclose(corners[:, 2], z0, atol=1e-12)
        assert np.allclose(corners.mean(axis=0), c)
        assert np.ptp(corners[:, 0]) == pytest.approx(SOLE_LENGTH)
        assert np.ptp(corners[:, 1]) == pytest.approx(SOLE_WIDTH)
        fl = frame(model, data, f"{s}_sole_fl").translation
        br = frame(model, data, f"{s}_sole_br").translation
        assert fl[0] > c[0] > br[0] and fl[1] > c[1] > br[1]
        # ankle F/T frame between the ankle axes and the sole
        ankle = frame(model, data, f"{s}_ankle").translation
        assert z0 < ankle[2] < z0 + 0.105
    # the sole collision box's bottom face is the sole plane and covers the sole rectangle
    gdata = geom.createData()
    pin.updateGeometryPlacements(model, placements(model, pin.neutral(model)), geom, gdata)
    for s in "RL":
        parent = model.getFrameId(f"{s}LEG_LINK5")
        boxes = [
            (g, gdata.oMg[k])
            for k, g in enumerate(geom.geometryObjects)
            if g.parentFrame == parent and g.geometry.__class__.__name__ == "Box"
        ]
        bottoms = [M.translation[2] - g.geometry.halfSide[2] for g, M in boxes]
        k = int(np.argmin(bottoms))
        g, M = boxes[k]
        assert bottoms[k] == pytest.approx(z0, abs=1e-12)
        assert 2 * g.geometry.halfSide[0] == pytest.approx(SOLE_LENGTH)
        assert 2 * g.geometry.halfSide[1] == pytest.approx(SOLE_WIDTH)
        sole = frame(model, data, f"{s.lower()}_sole").translation
        assert np.allclose(M.translation[:2], sole[:2])
    # nothing else in the robot reaches below the sole plane at q = 0
    lowest = min(
        (gdata.oMg[k].act(c)[2] for k, g in enumerate(geom.geometryObjects) for c in corners_of(g))
    )
    assert lowest == pytest.approx(z0, abs=1e-9)


def corners_of(g):
    """Bounding points of a box/cylinder/sphere collision object in its local frame."""
    name = g.geometry.__class__.__name__
    if name == "Box":
        h = np.asarray(g.geometry.halfSide)
        return [h * (2 * np.array(idx) - 1) for idx in np.ndindex(2, 2, 2)]
    if name == "Cylinder":
        r, h = g.geometry.radius, g.geometry.halfLength
        angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        return [np.array([r * np.cos(a), r * np.sin(a), z]) for a in angles for z in (-h, h)]
    if name == "Sphere":
        r = g.geometry.radius
        return [r * e for e in np.vstack([np.eye(3), -np.eye(3)])]
    raise AssertionError(f"unexpected collision geometry {name} on {g.name}")


def test_collision_geometry_is_primitive(geom):
    assert geom.ngeoms > 0
    for g in geom.geometryObjects:
        assert g.geometry.__class__.__name__ in ("Box", "Cylinder", "Sphere"), g.name


def test_height(model, geom):
    q = pin.neutral(model)
    data = placements(model, q)
    sole_z = frame(model, data, "r_sole").translation[2]
    head_top = frame(model, data, "head_top").translation[2] - sole_z
    assert 1.50 <= head_top <= 1.60
    gdata = geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata)
    top = max(
        gdata.oMg[k].act(c)[2] for k, g in enumerate(geom.geometryObjects) for c in corners_of(g)
    )
    assert top - sole_z == pytest.approx(head_top, abs=1e-9)


def test_frame_orientations(model):
    data = placements(model, pin.neutral(model))
    ex, ey, ez = np.eye(3)
    cam = frame(model, data, "head_camera").rotation
    assert np.allclose(cam[:, 2], ex)  # optical axis forward
    assert np.allclose(cam[:, 0], -ey)  # x right
    assert np.allclose(cam[:, 1], -ez)  # y down
    waist = frame(model, data, "waist")
    assert np.allclose(waist.rotation[:, 2], -ez)  # z down, out of the seat patch
    assert np.allclose(waist.rotation[:, 0], ex)
    # the waist frame is the bottom of the pelvis: lowest point of the BODY collision geometry
    body = model.getFrameId("BODY")
    assert model.frames[model.getFrameId("waist")].parentJoint == model.frames[body].parentJoint
    head = frame(model, data, "head_camera").translation
    assert head[2] > frame(model, data, "CHEST_LINK1").translation[2] + 0.2
    for s, sign in (("r", -1), ("l", 1)):
        g = frame(model, data, f"{s}_gripper")
        assert np.allclose(g.rotation[:, 2], -ex)  # patch normal backwards at q = 0
        assert np.sign(g.translation[1]) == sign
        corners = np.array([frame(model, data, f"{s}_gripper_c{i}").translation for i in range(4)])
        assert np.allclose(corners.mean(axis=0), g.translation)
        local = (corners - g.translation) @ g.rotation
        assert np.allclose(local[:, 2], 0.0)
        assert np.allclose(np.abs(local[:, :2]), 0.025)
        # counter-clockwise about the patch normal
        for i in range(4):
            a, b = local[i, :2], local[(i + 1) % 4, :2]
            assert a[0] * b[1] - a[1] * b[0] > 0
        wrist = frame(model, data, f"{s}_wrist").translation
        assert g.translation[2] < wrist[2]
        # the gripper frames move with the hand (wrist pitch), not with the finger
        hand = model.frames[model.getFrameId(f"{s.upper()}ARM_LINK5")].parentJoint
        assert model.frames[model.getFrameId(f"{s}_gripper")].parentJoint == hand
    # elbow at -90 deg: the rear patch faces down (for leaning on armrests)
    q = pin.neutral(model)
    for s in "RL":
        q[model.joints[model.getJointId(f"{s}ARM_JOINT3")].idx_q] = -np.pi / 2
    data = placements(model, q)
    for s in "rl":
        assert np.allclose(frame(model, data, f"{s}_gripper").rotation[:, 2], -ez)


def test_gripper_pad_is_the_patch(model, geom):
    # The palm's rear face is a pad the size of the controller's gripper patch: the hand's
    # collision geometry reaches the patch plane exactly over the 5 x 5 cm patch, and the rest of
    # the hand stays at least 3 mm behind it, so that the simulator's contact is the patch (a palm
    # face larger than the patch landed on its far edge, outside the patch, and rocked).
    data = placements(model, pin.neutral(model))
    gdata = geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata)
    for s in "rl":
        g = frame(model, data, f"{s}_gripper")
        parent = model.getFrameId(f"{s.upper()}ARM_LINK5")
        shapes = []
        for k, go in enumerate(geom.geometryObjects):
            if go.parentFrame == parent:
                # corners in the patch frame (z out of the patch)
                shapes.append(np.array([g.actInv(gdata.oMg[k].act(c)) for c in corners_of(go)]))
        assert len(shapes) == 2
        tops = [loc[:, 2].max() for loc in shapes]
        k = int(np.argmax(tops))
        assert tops[k] == pytest.approx(0.0, abs=1e-12)
        face = shapes[k][np.isclose(shapes[k][:, 2], 0.0, atol=1e-12)]
        assert np.allclose(np.sort(np.abs(face[:, 0])), 0.025) and np.allclose(np.abs(face[:, 1]), 0.025)
        assert max(t for i, t in enumerate(tops) if i != k) <= -0.003


def test_waist_is_pelvis_bottom(model, geom):
    data = placements(model, pin.neutral(model))
    gdata = geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata)
    body = model.getFrameId("BODY")
    lowest = min(
        gdata.oMg[k].act(c)[2]
        for k, g in enumerate(geom.geometryObjects)
        if g.parentFrame == body
        for c in corners_of(g)
    )
    assert frame(model, data, "waist").translation[2] == pytest.approx(lowest, abs=1e-12)


def test_inertias_physically_valid(model):
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        assert inertia.mass > 0
        eig = np.linalg.eigvalsh(inertia.inertia)
        assert np.all(eig > 0), model.names[j]
        a, b, c = eig
        assert a + b >= c * (1 - 1e-9), model.names[j]  # triangle inequality
    # also per URDF link (before merging fixed joints)
    for fr in model.frames:
        if fr.type == pin.FrameType.BODY and fr.inertia.mass > 0:
            eig = np.linalg.eigvalsh(fr.inertia.inertia)
            assert np.all(eig > 0) and eig[0] + eig[1] >= eig[2] * (1 - 1e-9), fr.name


def test_mass_matrix_positive_definite(model):
    data = model.createData()
    rng = np.random.default_rng(0)
    configurations = [pin.neutral(model)] + [random_configuration(model, rng) for _ in range(20)]
    for q in configurations:
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        assert np.allclose(m, m.T)
        assert np.linalg.eigvalsh(m)[0] > 1e-8
        np.linalg.cholesky(m)


def convex_hull(points):
    pts = sorted(map(tuple, points))

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]  # counter-clockwise


def test_com_above_support_polygon(model):
    q = pin.neutral(model)
    data = placements(model, q)
    com = pin.centerOfMass(model, data, q)
    corners = [
        frame(model, data, f"{s}_sole_{c}").translation[:2] for s in "rl" for c in SOLE_CORNERS
    ]
    hull = convex_hull(corners)
    margin = 0.02  # at least 2 cm inside every edge
    for i in range(len(hull)):
        a, b = np.array(hull[i]), np.array(hull[(i + 1) % len(hull)])
        edge = b - a
        dist = (edge[0] * (com[1] - a[1]) - edge[1] * (com[0] - a[0])) / np.linalg.norm(edge)
        assert dist > margin
    sole_z = frame(model, data, "r_sole").translation[2]
    assert 0.6 < com[2] - sole_z < 1.0
    assert abs(com[1]) < 1e-9  # left/right symmetric


def test_no_self_collision_at_neutral(model, geom):
    """Bodies that are not on the same or adjacent joints do not touch in the zero pose."""
    geom = geom.copy()
    geom.addAllCollisionPairs()
    q = pin.neutral(model)
    data, gdata = model.createData(), pin.GeometryData(geom)
    pin.computeCollisions(model, data, geom, gdata, q, False)
    hits = []
    for k, cp in enumerate(geom.collisionPairs):
        a, b = geom.geometryObjects[cp.first], geom.geometryObjects[cp.second]
        ja, jb = a.parentJoint, b.parentJoint
        if ja == jb or model.parents[ja] == jb or model.parents[jb] == ja:
            continue
        if gdata.collisionResults[k].isCollision():
            hits.append((a.name, b.name))
    assert hits == []
