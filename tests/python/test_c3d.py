"""osid's C3D reader against two independent implementations of the format: files written by
ezc3d (float data) and by the ``c3d`` package (integer data, and metres), read back by
``osid.imitation.nodes``; and a recording's joint centres written to a C3D file (y up, turned
and moved in the laboratory, a marker gap) that retargets as the recording itself does."""
import math
import os

import c3d as pyc3d
import ezc3d
import numpy as np
import pytest

import osid
from osid import imitation

RATE = 120.0
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture(scope="module")
def robot():
    return osid.Model.from_urdf(os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), free_flyer=True,
                                package_dirs=[os.path.join(ROOT, "robots")])


def motion(frames, markers):
    """Marker m at frame f (mm): each moves along a straight line of its own."""
    f = np.arange(frames)[:, None, None]
    m = np.arange(markers)[None, :, None]
    return np.concatenate([100.0 * m + 2.0 * f, -50.0 * m + f, 1000.0 + 10.0 * m - 0.5 * f], axis=2)


def write_ezc3d(path, labels, xyz_mm, rate=RATE):
    """xyz_mm: frames × markers × 3, NaN where a marker is not seen."""
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    pts = np.ones((4, len(labels), xyz_mm.shape[0]))
    pts[:3] = np.transpose(xyz_mm, (2, 1, 0))
    c["data"]["points"] = pts
    c.write(str(path))


def test_an_ezc3d_file_reads_back_in_metres_and_its_gap_is_filled_on_the_line(tmp_path):
    xyz = motion(60, 3)
    xyz[20:24, 1] = np.nan
    path = tmp_path / "ezc3d.c3d"
    write_ezc3d(path, ["LANK", "LTOE", "LKNE"], xyz)
    assert np.isnan(ezc3d.c3d(str(path))["data"]["points"][0, 1, 20])
    r = imitation.nodes(path, max_gap=0.05)
    assert r["names"] == ["LANK", "LTOE", "LKNE"]
    assert r["times"][1] == pytest.approx(1.0 / RATE, abs=1e-12)
    # Every frame, the filled ones included (the motion is linear): float32 mm, within 1e-7 m.
    np.testing.assert_allclose(r["positions"], motion(60, 3) * 1e-3, rtol=0, atol=1e-7)
    with pytest.raises(osid.OsidError, match=r"node \"LTOE\".*frame 20 to 23"):
        imitation.nodes(path, max_gap=0.02)


@pytest.mark.filterwarnings("ignore:No analog data")
def test_integer_and_metre_files_of_the_c3d_package_read_back(tmp_path):
    xyz = motion(40, 2)
    for scale, units, tol in [(0.1, "mm", 0.05e-3 + 1e-9), (-1.0, "m", 1e-6)]:
        w = pyc3d.Writer(point_rate=RATE, point_scale=scale, point_units=f"{units:<4}")
        w.set_point_labels(["A", "B"])
        k = 1e-3 if units == "m" else 1.0
        for f in range(40):
            pts = np.zeros((2, 5), dtype=np.float32)
            pts[:, :3] = xyz[f] * k
            w.add_frames([(pts, np.zeros((0, 0)))])
        path = tmp_path / f"pyc3d-{units}.c3d"
        with open(path, "wb") as h:
            w.write(h)
        r = imitation.nodes(path)
        np.testing.assert_allclose(r["positions"], xyz * 1e-3, rtol=0, atol=tol)


# The nodes the hrp2c calibration links read, CMU names.
LINK_NODES = ["Hips", "Spine", "Spine1", "Neck", "LeftArm", "RightArm"] + [
    f"{s}{n}" for s in ["Left", "Right"] for n in ["UpLeg", "Leg", "Foot", "ToeBase", "ForeArm", "Hand"]]


def test_a_recording_s_joint_centres_as_c3d_markers_retarget_as_the_recording_does(tmp_path, robot):
    bvh = imitation.nodes("05_12.bvh")
    idx = [bvh["names"].index(n) for n in LINK_NODES]
    world = bvh["positions"][:, idx, :]  # frames × nodes × 3, z up, m
    # The laboratory: y up (file x = world y, file y = world z, file z = world x), turned 35°
    # about the vertical and moved, in mm.
    a = math.radians(35.0)
    rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    lab = world @ rz.T + np.array([1.2, -0.4, 0.0])
    file_xyz = lab[:, :, [1, 2, 0]] * 1e3
    gap = slice(100, 106)  # 50 ms of the left wrist unseen
    file_xyz[gap, LINK_NODES.index("LeftHand")] = np.nan
    path = tmp_path / "05_12_joint_centres.c3d"
    write_ezc3d(path, LINK_NODES, file_xyz, rate=1.0 / (bvh["times"][1] - bvh["times"][0]))

    # Read back with y up: the laboratory's positions in metres; the filled wrist within 1 cm.
    nodes = imitation.nodes(path, up="y")["positions"]
    hand = LINK_NODES.index("LeftHand")
    seen = np.ones(len(lab), bool)
    seen[gap] = False
    np.testing.assert_allclose(nodes[seen], lab[seen], rtol=0, atol=1e-6)
    np.testing.assert_allclose(nodes[:, :hand], lab[:, :hand], rtol=0, atol=1e-6)
    assert np.abs(nodes[gap, hand] - lab[gap, hand]).max() < 0.01

    kw = dict(first=1, end=400, stride=4)
    ref = imitation.retarget(robot, "05_12.bvh", **kw)
    got = imitation.retarget(robot, path, up="y", **kw)
    assert got["frames"] == ref["frames"]
    assert got["scale"] == pytest.approx(ref["scale"], rel=1e-6)
    # The calibration takes out the laboratory's heading and origin: the same motion, up to the
    # float32 storage. Measured: below 1e-6 rad or m at most frames; at two frames where 10
    # Gauss-Newton steps leave an arm joint unconverged (05_12's frames 269 and 309), the
    # rounding moves it by up to 0.09 rad, with or without the gap.
    d = np.abs(np.array(got["q"]) - np.array(ref["q"])).max(axis=1)
    assert np.median(d) < 1e-5
    assert np.mean(d < 1e-3) > 0.9
    assert d.max() < 0.15
    for b, r in zip(got["bodies"], ref["bodies"]):
        assert b["node"] == r["node"]
        assert b["position_rms"] == pytest.approx(r["position_rms"], abs=1e-3)


def test_bad_c3d_input_raises(tmp_path, robot):
    path = tmp_path / "ok.c3d"
    write_ezc3d(path, ["A", "B"], motion(10, 2))
    with pytest.raises(osid.OsidError, match='unknown marker "C"'):
        imitation.nodes(path, nodes={"Knee": ["A", "C"]})
    with pytest.raises(ValueError, match="up"):
        imitation.nodes(path, up="x")
    data = path.read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[: len(data) - 400])  # into the 320 bytes of points (the last block padded)
    with pytest.raises(osid.OsidError, match="truncated"):
        imitation.nodes(cut)
    # Markers without the calibration's nodes: the missing node is named.
    with pytest.raises(osid.OsidError, match='unknown human node "LeftUpLeg"'):
        imitation.retarget(robot, path)


def joint_centres_c3d(path, clip):
    """``clip``'s calibration nodes written as C3D markers at the joint centres (z up, mm)."""
    bvh = imitation.nodes(clip)
    idx = [bvh["names"].index(n) for n in LINK_NODES]
    write_ezc3d(path, LINK_NODES, bvh["positions"][:, idx, :] * 1e3, rate=1.0 / (bvh["times"][1] - bvh["times"][0]))


def test_a_c3d_clip_drives_the_dynamic_retargeting_as_its_bvh_does(tmp_path):
    """scenarios/imitate_05_12.toml (the dance, both feet down) with its clip a C3D file of the
    recording's joint centres: the run passes every check on the native plant, and ends with
    the BVH clip's run's task errors."""
    c3d_path = tmp_path / "05_12.c3d"
    joint_centres_c3d(c3d_path, "05_12.bvh")
    text = open(os.path.join(ROOT, "scenarios", "imitate_05_12.toml")).read().replace('"../', f'"{ROOT}/')
    assert 'clip = "05_12.bvh"' in text
    runs = {}
    for name, clip in [("bvh", '"05_12.bvh"'), ("c3d", f'"{c3d_path}"\nup = "z"')]:
        scenario = tmp_path / f"imitate_{name}.toml"
        scenario.write_text(text.replace('clip = "05_12.bvh"', f"clip = {clip}"))
        s = osid.Session(str(scenario), keep_history=False)
        s.advance()
        runs[name] = s.finish()
        assert runs[name]["passed"], runs[name]["report"]
    # Measured on 2026-12-25: every task's final error the same to 8e-4 (the posture's 1.952
    # against 1.953), the lowest base height to 1e-8 m.
    b, c = runs["bvh"], runs["c3d"]
    for task, e in b["final_task_error"].items():
        assert c["final_task_error"][task] == pytest.approx(e, rel=2e-3, abs=1e-4), task
    assert c["min_base_height"] == pytest.approx(b["min_base_height"], abs=1e-4)
