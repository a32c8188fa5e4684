"""Shared fixtures: robot model paths (example-robot-data and our own hrp2c)."""
import os
import sysconfig

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def erd_robots_dir():
    base = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share", "example-robot-data", "robots")
    return base if os.path.isdir(base) else None


def robot_paths():
    """(name, urdf path, package dirs) for the models compared with Pinocchio."""
    out = [("hrp2c", os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), [os.path.join(ROOT, "robots")])]
    erd = erd_robots_dir()
    if erd is not None:
        out.append(("talos", os.path.join(erd, "talos_data", "robots", "talos_reduced.urdf"), [erd]))
        out.append(("romeo", os.path.join(erd, "romeo_description", "urdf", "romeo.urdf"), [erd]))
    return out


@pytest.fixture(scope="session")
def erd_dir():
    d = erd_robots_dir()
    if d is None:
        pytest.fail("example-robot-data is not installed in this environment (scripts/test installs it)")
    return d


def hrp2c_standing(model):
    """hrp2c with the knees bent (legs -0.3, 0.6, -0.3) and the soles on z = 0."""
    import osid
    q = osid.neutral(model)
    for side in "RL":
        for j, val in (("JOINT2", -0.3), ("JOINT3", 0.6), ("JOINT4", -0.3)):
            q[model.idx_q[model.joint_id(f"{side}LEG_{j}")]] = val
    data = model.create_data()
    osid.forward_kinematics(model, data, q)
    q[2] -= osid.frame_placement(model, data, "r_sole")[2, 3]
    return q


@pytest.fixture(scope="module")
def hrp2c():
    import osid
    return osid.Model.from_urdf(os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), package_dirs=[os.path.join(ROOT, "robots")])

