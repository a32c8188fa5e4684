"""Bad input reaches Python as osid.OsidError (a ValueError) naming the problem; nothing crashes."""
import os

import numpy as np
import pytest

import osid
from conftest import ROOT

HRP2C = os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf")
LINK = '<link name="{n}"><inertial><mass value="{m}"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
JOINT = ('<joint name="{n}" type="{t}"><parent link="{p}"/><child link="{c}"/><axis xyz="{axis}"/>'
         '<limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>')


def urdf(links, joints):
    return "<robot name='t'>" + "".join(links) + "".join(joints) + "</robot>"


def two_links(**kw):
    j = dict(n="j", t="revolute", p="a", c="b", axis="0 0 1", lo=-1, hi=1)
    j.update(kw.pop("joint", {}))
    mb = kw.pop("mb", 1)
    return urdf([LINK.format(n="a", m=1), LINK.format(n="b", m=mb)], [JOINT.format(**j)])


@pytest.fixture(scope="module")
def model():
    return osid.Model.from_urdf(HRP2C, package_dirs=[os.path.join(ROOT, "robots")])


@pytest.mark.parametrize("text,needle", [
    ("<robot name='x'><link name='a'", "malformed"),
    (two_links(joint=dict(p="nope")), "nope"),
    (two_links(joint=dict(c="ghost")), "ghost"),
    (urdf([LINK.format(n="a", m=1), LINK.format(n="b", m=1)],
          [JOINT.format(n="j1", t="revolute", p="a", c="b", axis="0 0 1", lo=-1, hi=1),
           JOINT.format(n="j2", t="revolute", p="b", c="a", axis="0 0 1", lo=-1, hi=1)]), "cycle"),
    (two_links(mb=0), "zero mass"),
    (two_links(mb=-1), "negative mass"),
    (two_links(joint=dict(axis="0 0 0")), "axis"),
    (two_links(joint=dict(lo=1, hi=-1)), "lower"),
    (two_links(joint=dict(t="planar")), "planar"),
])
def test_bad_urdf(text, needle):
    with pytest.raises(osid.OsidError, match=f"(?i){needle}"):
        osid.Model.from_urdf_string(text)


def test_missing_file():
    with pytest.raises(osid.OsidError, match="cannot read"):
        osid.Model.from_urdf("/nonexistent/robot.urdf")


def test_error_is_value_error():
    assert issubclass(osid.OsidError, ValueError)


def test_unknown_frame(model):
    d = model.create_data()
    osid.forward_kinematics(model, d, osid.neutral(model))
    with pytest.raises(osid.OsidError, match="unknown frame 'no_such_frame'"):
        osid.frame_jacobian(model, d, "no_such_frame", "local")
    with pytest.raises(osid.OsidError, match="unknown frame"):
        model.frame_id("no_such_frame")
    with pytest.raises(osid.OsidError, match="reference frame"):
        osid.frame_jacobian(model, d, "r_sole", "sideways")


def test_wrong_lengths_and_nan(model):
    d = model.create_data()
    q, v = osid.neutral(model), np.zeros(model.nv)
    with pytest.raises(osid.OsidError, match="q has length 36, expected 37"):
        osid.rnea(model, d, q[:-1], v, v)
    with pytest.raises(osid.OsidError, match="v has length"):
        osid.rnea(model, d, q, v[:3], v)
    with pytest.raises(osid.OsidError, match="tau has length"):
        osid.aba(model, d, q, v, v[:5])
    bad = q.copy()
    bad[10] = np.nan
    with pytest.raises(osid.OsidError, match="non-finite value at index 10"):
        osid.crba(model, d, bad)
    bad = q.copy()
    bad[6] = 3.0
    with pytest.raises(osid.OsidError, match="quaternion"):
        osid.forward_kinematics(model, d, bad)
    with pytest.raises(osid.OsidError, match="f_ext has shape"):
        osid.rnea(model, d, q, v, v, np.zeros((3, 6)))
    with pytest.raises(TypeError):
        osid.rnea(model, d, q.astype(np.float32), v, v)


def test_data_from_other_model(model):
    other = osid.Model.from_urdf_string(two_links())
    with pytest.raises(osid.OsidError, match="another model"):
        osid.crba(model, other.create_data(), osid.neutral(model))


def test_non_contiguous_inputs_work(model):
    d = model.create_data()
    q = np.repeat(osid.neutral(model), 2)[::2]  # strided view
    assert not q.flags["C_CONTIGUOUS"]
    np.testing.assert_allclose(osid.gravity(model, d, q), osid.gravity(model, d, np.ascontiguousarray(q)))


def test_errors_have_their_python_names_and_pickle():
    """A sweep's worker process sends errors back pickled (issue 23: `HqpError_`, `_osid.OsidError`)."""
    import pickle

    import osid.hqp

    assert (osid.OsidError.__module__, osid.OsidError.__name__) == ("osid", "OsidError")
    assert (osid.hqp.HqpError.__module__, osid.hqp.HqpError.__name__) == ("osid.hqp", "HqpError")
    for cls in (osid.OsidError, osid.hqp.HqpError):
        e = pickle.loads(pickle.dumps(cls("a message")))
        assert type(e) is cls and str(e) == "a message"
