"""The flagship demo (scenarios/reach.toml): hrp2c stands, reaches with its right hand while its
gaze follows it, under joint limits, closed loop in the native simulator under torque control.

The run goes through the Python session API; its MCAP log is read back with the *independent*
readers — the `mcap` library, protobuf messages decoded with the standard `protobuf` library from
the descriptors stored in the file (and cross-checked with `foxglove-schemas-protobuf`), JSON
messages validated against the schemas stored in the file — and the hand position is checked
with Pinocchio's forward kinematics of the logged final configuration.
"""
import json
import os

import numpy as np
import pinocchio as pin
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader

import osid
from conftest import ROOT

SCENARIO = os.path.join(ROOT, "scenarios", "reach.toml")
TARGET = np.array([0.40, -0.25, 1.05])  # the hand target of scenarios/reach.toml


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("demo") / "run.mcap")
    res = osid.run_scenario(SCENARIO, out=out, progress=False)
    return res, out


def messages(path):
    with open(path, "rb") as f:
        r = make_reader(f)
        for schema, channel, message in r.iter_messages(log_time_order=True):
            yield schema, channel, message


def test_summary_passes(run):
    res, _ = run
    assert res["passed"], res["report"]
    assert res["failure"] is None
    assert all(c["passed"] for c in res["checks"]), res["report"]
    assert res["final_task_error"]["hand"] < 0.01


def test_every_tick_every_link_schemas(run):
    res, path = run
    ticks = res["ticks"]
    by_topic = {}
    schemas = {}
    model = None
    tf_children = []
    tf_times = []
    js_times = []
    for schema, channel, message in messages(path):
        by_topic[channel.topic] = by_topic.get(channel.topic, 0) + 1
        if schema is not None:
            schemas[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
        if channel.topic == "/model":
            model = json.loads(message.data)
        elif channel.topic == "/joint_states":
            js_times.append(message.log_time)
    assert model is not None
    # Every tick present on every plot topic, at log time = sim time (1 ms steps); the 3D topics
    # at 100 Hz (the default `viz_interval`), every 10th tick.
    for topic in ["/joint_states", "/state", "/controller", "/contacts"]:
        assert by_topic.get(topic) == ticks, (topic, by_topic.get(topic), ticks)
    for topic in ["/tf", "/scene/markers"]:
        assert by_topic.get(topic) == (ticks + 9) // 10, (topic, by_topic.get(topic), ticks)
    assert js_times == [k * 1_000_000 for k in range(ticks)]
    # Foxglove schema names and encodings.
    assert schemas["/tf"] == ("foxglove.FrameTransforms", "protobuf", "protobuf")
    for topic in ["/scene/robot", "/scene/environment", "/scene/markers"]:
        assert schemas[topic] == ("foxglove.SceneUpdate", "protobuf", "protobuf")
    assert schemas["/log"] == ("foxglove.Log", "protobuf", "protobuf")
    for topic in ["/model", "/joint_states", "/state", "/controller", "/contacts", "/events"]:
        assert schemas[topic][1:] == ("jsonschema", "json") and schemas[topic][0].startswith("osid.")
    # Every link's FrameTransform every 10 ms: decode /tf with the standard protobuf library
    # from the FileDescriptorSet stored in the file.
    links = model["links"]
    assert len(links) >= 30
    with open(path, "rb") as f:
        r = make_reader(f)
        cls = None
        for schema, channel, message in r.iter_messages(topics=["/tf"]):
            if cls is None:
                fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
                pool = descriptor_pool.DescriptorPool()
                for fd in fds.file:
                    pool.Add(fd)
                cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
            m = cls.FromString(message.data)
            children = [t.child_frame_id for t in m.transforms]
            assert children == links
            assert all(t.parent_frame_id == "world" for t in m.transforms)
            assert m.transforms[0].timestamp.seconds * 10**9 + m.transforms[0].timestamp.nanos == message.log_time
            tf_times.append(message.log_time)
    assert tf_times == [k * 10_000_000 for k in range((ticks + 9) // 10)]


def test_foxglove_classes_decode_the_same(run):
    """The official Foxglove protobuf classes parse the same bytes."""
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    _, path = run
    n = 0
    for schema, channel, message in messages(path):
        if channel.topic == "/tf" and n < 5:
            m = FrameTransforms.FromString(message.data)
            q = m.transforms[0].rotation
            # 6 significant digits per component (the default log precision).
            assert abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1.0) < 5e-6
            n += 1
        if channel.topic == "/scene/robot":
            su = SceneUpdate.FromString(message.data)
            assert len(su.entities) > 10
            assert all(e.frame_locked for e in su.entities)
            assert sum(len(e.cubes) + len(e.cylinders) + len(e.spheres) + len(e.models) for e in su.entities) > 10
    assert n == 5


def test_json_messages_validate_against_their_schemas(run):
    import jsonschema

    _, path = run
    checked = {}
    validators = {}
    for schema, channel, message in messages(path):
        if schema is None or schema.encoding != "jsonschema":
            continue
        if channel.topic not in validators:
            validators[channel.topic] = jsonschema.Draft202012Validator(json.loads(schema.data))
        if checked.get(channel.topic, 0) < 200:
            validators[channel.topic].validate(json.loads(message.data))
            checked[channel.topic] = checked.get(channel.topic, 0) + 1
    assert {"/model", "/joint_states", "/state", "/controller", "/contacts", "/events"} <= set(checked)


def test_hand_reaches_the_target_within_1cm_pinocchio(run):
    """Independent check: Pinocchio's FK of the last logged configuration."""
    _, path = run
    last = None
    for schema, channel, message in messages(path):
        if channel.topic == "/state":
            last = json.loads(message.data)
    q = np.array(last["q"])
    m = pin.buildModelFromUrdf(os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf"), pin.JointModelFreeFlyer())
    d = m.createData()
    pin.framesForwardKinematics(m, d, q)
    p = d.oMf[m.getFrameId("r_gripper")].translation
    assert np.linalg.norm(p - TARGET) < 0.01, p


def test_did_not_fall_and_both_soles_always_touch(run):
    res, path = run
    heights, ticks_with_both = [], 0
    n = 0
    for schema, channel, message in messages(path):
        if channel.topic == "/state":
            heights.append(json.loads(message.data)["base_height"])
        if channel.topic == "/contacts":
            sim = json.loads(message.data)["sim"]
            n += 1
            if sim.get("RLEG_JOINT5", {}).get("fz", 0) > 1.0 and sim.get("LLEG_JOINT5", {}).get("fz", 0) > 1.0:
                ticks_with_both += 1
    assert min(heights) > 0.6
    # The simulator's contacts of the first tick are those after its first step.
    assert ticks_with_both == n == res["ticks"]


def test_history_arrays(run):
    res, _ = run
    h = res["history"]
    n = res["ticks"]
    assert h["t"].shape == (n,) and h["q"].shape[0] == n and h["tau"].shape == (n, 30)
    assert np.isnan(h["task_error"]["hand"][:299]).all()  # added at t = 0.3 s
    assert h["task_error"]["hand"][-1] < 0.01


def test_plots_render(run, tmp_path):
    from osid import plot

    _, path = run
    assert plot.main([path, "--out", str(tmp_path)]) == 0
    for name in ["joints", "forces", "com", "timing"]:
        f = tmp_path / f"{name}.svg"
        assert f.exists() and f.stat().st_size > 10_000, name
        assert "<polyline" in f.read_text(encoding="utf-8"), name


def test_bad_scenarios_raise_with_line(tmp_path):
    bad = open(SCENARIO).read().replace('type = "posture"', 'type = "postur"')
    with pytest.raises(osid.OsidError, match=r"<scenario>:\d+(:\d+)?: unknown task type `postur`"):
        osid.Session(bad, base_dir=os.path.join(ROOT, "scenarios"))
    out = tmp_path / "exists.mcap"
    out.write_bytes(b"x")
    with pytest.raises(osid.OsidError, match="exists"):
        osid.Session(SCENARIO, out=str(out))
    assert out.read_bytes() == b"x"


def test_scenario_in_code_kinematic():
    spec = {
        "duration": 0.2,
        "robot": {"urdf": os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf")},
        "sim": {"mode": "kinematic"},
        "contacts": [
            {"name": "right_foot", "frame": "r_sole", "size": [0.24, 0.136]},
            {"name": "left_foot", "frame": "l_sole", "size": [0.24, 0.136]},
        ],
        "tasks": [
            {"name": "com", "type": "com", "level": 0, "offset": [0.0, 0.02, 0.0], "kp": 50.0},
            {"name": "posture", "type": "posture", "level": 1},
        ],
    }
    res = osid.run_scenario(osid.scenario_toml(spec), progress=False)
    assert res["ticks"] == 200 and res["passed"], res["report"]
    com = res["history"]["com"]
    # Critically damped kp = 50: after 0.2 s the 2 cm step is mostly done (e^{-√50·0.2}(1+√50·0.2) ≈ 0.59).
    moved = com[-1, 1] - com[0, 1]
    assert 0.006 < moved < 0.02, moved
