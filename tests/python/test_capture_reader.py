"""osid.capture (run-log reader) and osid.plot on synthetic MCAP files written in the format of
crates/capture/LOG_FORMAT.md with the Python mcap Writer (JSON channels + Foxglove protobuf)."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

mcap_writer = pytest.importorskip("mcap.writer")
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms  # noqa: E402
from foxglove_schemas_protobuf.Log_pb2 import Log as PbLog  # noqa: E402
from mcap_protobuf.schema import build_file_descriptor_set  # noqa: E402

from osid import capture, plot  # noqa: E402

N = 400
DT = 0.01
MASS = 40.0
JOINTS = [  # name, lower, upper (None: continuous joint, no finite limits)
    ("l_hip_y", -0.8, 0.8), ("l_hip_r", -0.5, 0.5), ("l_hip_p", -1.5, 0.5), ("l_knee", 0.0, 2.4),
    ("l_ankle_p", -1.2, 0.7), ("l_ankle_r", -0.6, 0.6), ("r_hip_y", -0.8, 0.8), ("r_hip_r", -0.5, 0.5),
    ("r_hip_p", -1.5, 0.5), ("r_knee", 0.0, 2.4), ("r_ankle_p", -1.2, 0.7), ("r_ankle_r", -0.6, 0.6),
    ("chest", -0.7, 0.7), ("head_yaw", None, None), ("r_shoulder", -3.1, 1.0), ("r_elbow", -2.3, 0.0),
]
LINKS = ["base", "l_ankle", "r_ankle", "r_hand"]
T_HAND, T_LIFT, T_TOUCH = 0.5, 1.0, 2.0


def _schema(props, required=()):
    return json.dumps({"type": "object", "properties": props, "required": list(required)}).encode()


NUM = {"type": "number"}
VEC = {"type": "array", "items": NUM}
JSON_CHANNELS = {
    "/model": ("osid.Model", _schema({"robot": {"type": "string"}, "mass": NUM, "joints": {"type": "array"}},
                                     ["robot", "mass", "joints"])),
    "/joint_states": ("osid.JointState", _schema({"name": {"type": "array", "items": {"type": "string"}},
                                                  "position": VEC, "velocity": VEC, "effort": VEC},
                                                 ["name", "position"])),
    "/state": ("osid.State", _schema({"t": NUM, "com": VEC, "cp": VEC, "zmp": {"type": ["array", "null"]},
                                      "support_polygon": {"type": "array", "items": VEC}}, ["t", "com", "cp"])),
    "/controller": ("osid.Controller", _schema({"t": NUM, "status": {"type": "string"},
                                                "timings": {"type": "object"}, "tasks": {"type": "object"}},
                                               ["t", "timings", "tasks"])),
    "/contacts": ("osid.Contacts", _schema({"t": NUM, "controller": {"type": "object"}, "sim": {"type": "object"}},
                                           ["t", "controller", "sim"])),
    "/events": ("osid.Event", _schema({"t": NUM, "kind": {"type": "string"}, "name": {"type": "string"}},
                                      ["t", "kind"])),
}


def joint_position(k, t):
    """Synthetic joint trajectory: r_elbow comes within 0.01 rad of its upper limit (0) at t ≈ 2.3 s."""
    name, lo, hi = JOINTS[k]
    if name == "r_elbow":
        return -0.6 + 0.6 * math.sin(math.pi * t / 5.0) ** 2
    if lo is None:
        return math.atan2(math.sin(1.3 * t), math.cos(1.3 * t))
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    return mid + half * (0.15 + 0.04 * k) * math.sin(0.8 * t + k)


def total_us(i):
    """Deterministic per-tick compute time with spikes at the contact changes."""
    base = 350 + 80 * math.sin(0.05 * i) + 30 * ((i * 7919) % 13) / 13
    return base * (6.0 if i in (int(T_LIFT / DT), int(T_TOUCH / DT)) else 1.0)


def com_xy(t):
    if t < T_LIFT:
        return 0.0, 0.1 * t / T_LIFT
    if t < T_TOUCH:
        return 0.05 * (t - T_LIFT), 0.1
    s = min((t - T_TOUCH) / 1.0, 1.0)
    return 0.05 + 0.05 * s, 0.1 * (1 - s)


def polygon(t):
    left = [[-0.1, 0.05, 0.0], [0.15, 0.05, 0.0], [0.15, 0.15, 0.0], [-0.1, 0.15, 0.0]]
    if T_LIFT <= t < T_TOUCH:
        return left
    dx = 0.0 if t < T_LIFT else 0.2
    return [[-0.1, -0.15, 0.0], [0.15 + dx, -0.15, 0.0], [0.15 + dx, -0.05, 0.0], [0.15, 0.15, 0.0],
            [-0.1, 0.15, 0.0]]


def make_run(path, n=N, finish=True, chunk_size=8 * 1024):
    """Write a synthetic run log; with finish=False the writer is 'killed' (no footer)."""
    f = open(path, "wb")
    w = mcap_writer.Writer(f, chunk_size=chunk_size, compression=mcap_writer.CompressionType.ZSTD)
    w.start(profile="", library="osid-capture test")
    ch = {}
    for topic, (name, data) in JSON_CHANNELS.items():
        sid = w.register_schema(name=name, encoding="jsonschema", data=data)
        ch[topic] = w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
    for topic, cls in (("/tf", FrameTransforms), ("/log", PbLog)):
        sid = w.register_schema(name=cls.DESCRIPTOR.full_name, encoding="protobuf",
                                data=build_file_descriptor_set(cls).SerializeToString())
        ch[topic] = w.register_channel(topic=topic, message_encoding="protobuf", schema_id=sid)

    def put(topic, t, msg):
        ns = round(t * 1e9)
        data = json.dumps(msg).encode() if isinstance(msg, dict) else msg.SerializeToString()
        w.add_message(ch[topic], log_time=ns, publish_time=ns, data=data)

    def event(t, kind, name, detail=""):
        put("/events", t, {"t": t, "kind": kind, "name": name, "detail": detail})
        lg = PbLog(level=2, message=f"{kind} {name} {detail}".strip(), name="osid")
        lg.timestamp.FromNanoseconds(round(t * 1e9))
        put("/log", t, lg)

    put("/model", 0.0, {
        "robot": "testbot", "nq": 7 + len(JOINTS), "nv": 6 + len(JOINTS), "mass": MASS,
        "joints": [{"name": j, "lower": lo, "upper": hi, "velocity": 5.0, "effort": 100.0} for j, lo, hi in JOINTS],
        "links": LINKS, "contacts_frames": ["l_sole", "r_sole"], "scene": "step_and_reach", "dt": DT,
        "force_scale": 0.002})
    event(0.0, "phase", "start")
    limit_done = False
    for i in range(n):
        t = i * DT
        q = [joint_position(k, t) for k in range(len(JOINTS))]
        put("/joint_states", t, {"timestamp": t, "name": [j[0] for j in JOINTS], "position": q,
                                 "velocity": [0.0] * len(q), "effort": [1.0] * len(q)})
        cx, cy = com_xy(t)
        vx, vy = [(b - a) / DT for a, b in zip(com_xy(t), com_xy(t + DT))]
        put("/state", t, {"t": t, "q": [0.0] * 7 + q, "v": [0.0] * (6 + len(q)), "base_height": 0.6,
                          "com": [cx, cy, 0.55], "com_vel": [vx, vy, 0.0],
                          "cp": [cx + vx * 0.24, cy + vy * 0.24, 0.0], "zmp": None if i == 0 else [cx, cy, 0.0],
                          "support_polygon": polygon(t)})
        tasks = {"posture": {"priority": 3, "error": [0.0], "error_norm": 0.01, "slack_norm": 0.0, "active_rows": 16}}
        if t >= T_HAND:
            tasks["hand"] = {"priority": 2, "error": [0.1, 0.0, 0.0], "error_norm": 0.3 * math.exp(-(t - T_HAND)),
                             "slack_norm": 0.0, "active_rows": 3}
        tot = total_us(i)
        put("/controller", t, {"t": t, "status": "ok", "iterations": 3, "n_variables": 60,
                               "timings": {"rbd_us": 0.1 * tot, "formulation_us": 0.25 * tot,
                                           "solve_us": 0.6 * tot, "total_us": tot},
                               "tasks": tasks, "levels": [], "active_inequalities": 0, "contact_slack": 0.0})
        mg = MASS * 9.81
        single = T_LIFT <= t < T_TOUCH
        fl = mg if single else mg * (0.5 + 0.1 * math.sin(3 * t))
        ctrl = {"l_sole": {"force": [0.0, 0.0, fl], "moment": [0.0] * 3, "normal_forces": [fl / 4] * 4,
                           "fz": fl, "cap": 1.0}}
        sim = {"l_ankle": {"fz": fl * 1.02 + 5 * math.sin(40 * t), "force": [0, 0, fl], "n_points": 4,
                           "points": [[0, 0.1, 0]] * 4}}
        if not single:
            ctrl["r_sole"] = {"force": [0.0, 0.0, mg - fl], "moment": [0.0] * 3, "normal_forces": [(mg - fl) / 4] * 4,
                              "fz": mg - fl, "cap": 1.0}
            sim["r_ankle"] = {"fz": (mg - fl) * 0.98, "force": [0, 0, mg - fl], "n_points": 4,
                              "points": [[0, -0.1, 0]] * 4}
        put("/contacts", t, {"t": t, "controller": ctrl, "sim": sim})
        tf = FrameTransforms()
        for k, link in enumerate(LINKS):
            tr = tf.transforms.add()
            tr.timestamp.FromNanoseconds(round(t * 1e9))
            tr.parent_frame_id, tr.child_frame_id = "world", link
            tr.translation.x, tr.translation.y, tr.translation.z = t, 0.1 * k, 0.5
            tr.rotation.w = 1.0
        put("/tf", t, tf)
        if abs(t - T_HAND) < 1e-9:
            event(t, "task_added", "hand")
        if abs(t - T_LIFT) < 1e-9:
            event(t, "contact_removed", "r_sole")
        if abs(t - T_TOUCH) < 1e-9:
            event(t, "contact_added", "r_sole")
        if not limit_done and q[-1] >= -0.01:
            event(t, "limit", "r_elbow", "upper")
            limit_done = True
    event((n - 1) * DT, "end", "done")
    if finish:
        w.finish()
    else:  # killed: whatever reached the file stays, the open chunk and the summary are lost
        f.flush()
    f.close()
    return path


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return make_run(str(tmp_path_factory.mktemp("logs") / "run.mcap"))


@pytest.fixture(scope="module")
def cut(run, tmp_path_factory):
    data = open(run, "rb").read()
    path = str(tmp_path_factory.mktemp("logs") / "cut.mcap")
    with open(path, "wb") as f:
        f.write(data[: len(data) // 2])
    return path


def test_topics_and_counts(run):
    log = capture.Log(run)
    assert not log.truncated
    topics = {t[0]: t for t in log.topics()}
    assert topics["/joint_states"] == ("/joint_states", "osid.JointState", "json", N)
    assert topics["/tf"] == ("/tf", "foxglove.FrameTransforms", "protobuf", N)
    assert topics["/model"][3] == 1
    assert topics["/events"][3] == topics["/log"][3] == 6


def test_series_values(run):
    log = capture.Log(run)
    t, tot = log.series("/controller", "timings.total_us")
    assert t.shape == tot.shape == (N,)
    np.testing.assert_allclose(t, np.arange(N) * DT, atol=1e-12)
    np.testing.assert_allclose(tot, [total_us(i) for i in range(N)])
    t3, q3 = log.series("/joint_states", "position[3]")
    np.testing.assert_allclose(q3, [joint_position(3, tt) for tt in t3])
    t, q = log.series("/joint_states", "position")
    assert q.shape == (N, len(JOINTS))
    np.testing.assert_allclose(q[:, 3], q3)
    t, com = log.series("/state", "com")
    assert com.shape == (N, 3)
    np.testing.assert_allclose(com[N // 2, :2], com_xy(t[N // 2]))
    t, st = log.series("/controller", "status")
    assert list(st[:2]) == ["ok", "ok"]


def test_missing_paths_skipped_or_filled(run):
    log = capture.Log(run)
    t, e = log.series("/controller", "tasks.hand.error_norm")
    assert len(t) == N - int(round(T_HAND / DT)) and t[0] == pytest.approx(T_HAND)
    np.testing.assert_allclose(e, 0.3 * np.exp(-(t - T_HAND)))
    tf_, ef = log.series("/controller", "tasks.hand.error_norm", fill=True)
    assert len(tf_) == N and np.isnan(ef[: int(round(T_HAND / DT))]).all() and np.isfinite(ef[-1])
    t, fz = log.series("/contacts", "controller.r_sole.fz")
    swing = (np.arange(N) * DT >= T_LIFT - 1e-9) & (np.arange(N) * DT < T_TOUCH - 1e-9)
    assert len(t) == N - swing.sum()
    t, fz = log.series("/contacts", 'controller."r_sole".fz', fill=True)
    assert np.isnan(fz[swing]).all() and np.isfinite(fz[~swing]).all()
    t, z = log.series("/state", "zmp[0]")  # null at tick 0
    assert len(t) == N - 1
    t, v = log.series("/controller", "no.such.path")
    assert len(t) == 0 and len(v) == 0
    t, v = log.series("/joint_states", "position[99]", fill=True)
    assert len(t) == N and np.isnan(v).all()


def test_model_events_transforms(run):
    log = capture.Log(run)
    m = log.model()
    assert m["robot"] == "testbot" and m["mass"] == MASS and len(m["joints"]) == len(JOINTS)
    kinds = [e["kind"] for e in log.events()]
    assert kinds == ["phase", "task_added", "contact_removed", "contact_added", "limit", "end"]
    assert [e["t"] for e in log.events() if e["kind"] == "contact_removed"] == [pytest.approx(T_LIFT)]
    t, poses = log.frame_transforms()
    assert set(poses) == set(LINKS) and t.shape == (N,)
    assert poses["r_hand"].shape == (N, 7)
    np.testing.assert_allclose(poses["r_hand"][:, 0], t)
    np.testing.assert_allclose(poses["r_hand"][:, 1], 0.3)
    np.testing.assert_allclose(poses["r_hand"][:, 3:], [[0, 0, 0, 1]] * N)
    (t0, lg), = [x for x in log.messages("/log")][:1]
    assert type(lg).DESCRIPTOR.full_name == "foxglove.Log" and lg.message == "phase start"
    t, x = log.series("/tf", "transforms[2].translation.y")
    np.testing.assert_allclose(x, 0.2)


def test_json_schema_validation(run, tmp_path):
    assert capture.Log(run).validate() == []
    bad = str(tmp_path / "bad.mcap")
    with open(bad, "wb") as f:
        w = mcap_writer.Writer(f)
        w.start()
        name, data = JSON_CHANNELS["/state"]
        c = w.register_channel("/state", "json", w.register_schema(name, "jsonschema", data))
        w.add_message(c, log_time=0, publish_time=0, data=json.dumps({"t": 0.0, "com": "x"}).encode())
        w.finish()
    errors = capture.Log(bad).validate()
    assert len(errors) == 2 and all(e.startswith("/state") for e in errors)


def test_truncated_file_cut_in_the_middle(run, cut):
    full, log = capture.Log(run), capture.Log(cut)
    assert log.truncated and not full.truncated
    t, tot = log.series("/controller", "timings.total_us")
    assert 0 < len(t) < N
    np.testing.assert_allclose(tot, [total_us(i) for i in range(len(t))])
    np.testing.assert_allclose(t, np.arange(len(t)) * DT, atol=1e-12)
    counts = {tp: n for tp, _, _, n in log.topics()}
    assert counts["/model"] == 1 and 0 < counts["/tf"] < N
    assert log.model()["robot"] == "testbot"
    tt, poses = log.frame_transforms()
    assert 0 < len(tt) < N and poses["base"].shape == (len(tt), 7)


def test_writer_killed_without_finish(tmp_path):
    log = capture.Log(make_run(str(tmp_path / "killed.mcap"), finish=False))
    assert log.truncated
    t, q = log.series("/joint_states", "position")
    assert 0 < len(t) < N and q.shape == (len(t), len(JOINTS))
    # a cut of a few bytes only (inside the footer) is truncated too
    data = open(make_run(str(tmp_path / "ok.mcap")), "rb").read()
    with open(tmp_path / "tail.mcap", "wb") as f:
        f.write(data[:-3])
    assert capture.Log(str(tmp_path / "tail.mcap")).truncated
    with open(tmp_path / "empty.mcap", "wb") as f:
        f.write(data[:5])
    empty = capture.Log(str(tmp_path / "empty.mcap"))
    assert empty.truncated and empty.topics() == [] and empty.model() == {}
    with open(tmp_path / "junk.mcap", "wb") as f:
        f.write(b"not an mcap file")
    with pytest.raises(Exception):
        capture.Log(str(tmp_path / "junk.mcap"))


def test_parse_path():
    assert capture.parse_path("tasks.hand.error_norm") == ["tasks", "hand", "error_norm"]
    assert capture.parse_path("position[3]") == ["position", 3]
    assert capture.parse_path('controller."a.b".fz') == ["controller", "a.b", "fz"]
    assert capture.parse_path("points[1][2]") == ["points", 1, 2]
    with pytest.raises(ValueError):
        capture.parse_path("a[")


def _check_svgs(out, names=plot.FIGURES):
    """Each figure is an SVG file with its title and drawn lines."""
    for name in names:
        p = os.path.join(out, f"{name}.svg")
        assert os.path.isfile(p) and os.path.getsize(p) > 1_000, p
        with open(p, encoding="utf-8") as f:
            svg = f.read()
        assert svg.lstrip().startswith("<svg") and "<polyline" in svg, p
        assert " — " in svg, p  # the title "robot · scenario — what"


def test_plot_main_writes_four_svgs(run, cut, tmp_path):
    out = str(tmp_path / "fig")
    assert plot.main([run, "--out", out]) == 0
    _check_svgs(out, ["joints", "forces", "com", "timing"])
    with open(os.path.join(out, "forces.svg"), encoding="utf-8") as f:
        assert "vertical contact forces" in f.read()
    # a run that does not walk has no walking figures
    assert not any(os.path.exists(os.path.join(out, f"{n}.svg")) for n in ("walking", "swing"))
    out2 = str(tmp_path / "fig_cut")
    assert plot.main([cut, "--out", out2, "--only", "timing,com"]) == 0
    _check_svgs(out2, ["timing", "com"])
    with open(os.path.join(out2, "timing.svg"), encoding="utf-8") as f:
        assert "(truncated log)" in f.read()
    assert not os.path.exists(os.path.join(out2, "joints.svg"))
    with pytest.raises(SystemExit):
        plot.main([run, "--out", out2, "--only", "nope"])
    with pytest.raises(ValueError):
        plot.render(run, out2, only=["nope"])


def test_python_m_osid_plot(run, tmp_path):
    """``python -m osid plot`` writes the same files as ``osid.plot.render`` (one renderer)."""
    out = str(tmp_path / "fig")
    r = subprocess.run([sys.executable, "-m", "osid", "plot", run, "--out", out, "--only", "forces,joints"],
                       cwd=str(tmp_path), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    _check_svgs(out, ["forces", "joints"])
    assert set(plot.render(capture.Log(run), str(tmp_path / "again"), only=["forces"])) == {"forces"}
