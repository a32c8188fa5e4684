"""One task vocabulary: every task type built from Python keywords is the task of the same TOML
table (a scenario file's [[tasks]] entry), solves to the same result, and rejects the same
mistakes with the same message. (The Rust test crates/tasks/tests/task_spec.rs shows that the
TOML table builds the hierarchy rows of the Rust builders, bit for bit.)"""

import numpy as np
import pytest

import osid
from conftest import hrp2c_standing
from osid import tasks


# Per type: the fields, as Python keywords and as the TOML body of the same table.
CASES = {
    "se3": ({"frame": "r_gripper", "position": [0.3, -0.2, 0.9], "rpy": [0.1, 0.2, 0.3], "mask": ["x", "y", "z", "rz"], "kp": 30.0, "duration": 1.5},
            'frame = "r_gripper"\nposition = [0.3, -0.2, 0.9]\nrpy = [0.1, 0.2, 0.3]\nmask = ["x", "y", "z", "rz"]\nkp = 30.0\nduration = 1.5'),
    "com": ({"offset": np.array([0.01, 0.0, -0.02]), "mask": ["x", "z"], "kp": 25.0, "kv": 7.0},
            "offset = [0.01, 0.0, -0.02]\nmask = [\"x\", \"z\"]\nkp = 25.0\nkv = 7.0"),
    "angular_momentum": ({"target": [0.0, 0.1, 0.0], "mask": ["x", "y"], "kp": 5.0},
                         'target = [0.0, 0.1, 0.0]\nmask = ["x", "y"]\nkp = 5.0'),
    "posture": ({"joints": ["LARM_*"], "target": {"LARM_JOINT1": 0.4}, "kp": 12.0},
                'joints = ["LARM_*"]\ntarget = { LARM_JOINT1 = 0.4 }\nkp = 12.0'),
    "gaze": ({"frame": "head_camera", "point": (0.8, 0.3, 0.7), "kp": 10.0, "duration": 2.0},
             'frame = "head_camera"\npoint = [0.8, 0.3, 0.7]\nkp = 10.0\nduration = 2.0'),
    "interpolation": ({"frame": "l_gripper", "offset": [0.05, 0.0, 0.02], "duration": 0.5, "threshold": 0.01},
                      'frame = "l_gripper"\noffset = [0.05, 0.0, 0.02]\nduration = 0.5\nthreshold = 0.01'),
    "capture_point": ({"lo": [-0.1, -0.15], "hi": [0.12, 0.15], "preview": 0.02},
                      "lo = [-0.1, -0.15]\nhi = [0.12, 0.15]\npreview = 0.02"),
    "joint_position_limits": ({"margin": 0.01, "preview": 0.05, "damping_ratio": 0.8},
                              "margin = 0.01\npreview = 0.05\ndamping_ratio = 0.8"),
    "joint_velocity_limits": ({"scale": 0.9}, "scale = 0.9"),
    "torque_limits": ({"scale": 0.8}, "scale = 0.8"),
    "torque_regularization": ({"reference": np.full(30, 0.5)}, "reference = [" + ", ".join(["0.5"] * 30) + "]"),
    "force_regularization": ({"contacts": ["left_foot"]}, 'contacts = ["left_foot"]'),
    "force_rate": ({"max_rate": 4000.0, "contacts": ["right_foot"]}, 'max_rate = 4000.0\ncontacts = ["right_foot"]'),
    "cop": ({"contact": "right_foot", "target": [0.01, -0.1, 0.0]}, 'contact = "right_foot"\ntarget = [0.01, -0.1, 0.0]'),
    "normal_force": ({"contact": "left_foot", "target": 250}, 'contact = "left_foot"\ntarget = 250.0'),
    "self_collision": ({"min_distance": 0.005, "influence": 0.3, "kp": 200.0, "damping_ratio": 1.5, "hops": 2, "max_rows": 12,
                        "exclude": [["LLEG_*", "RLEG_*"]]},
                       'min_distance = 0.005\ninfluence = 0.3\nkp = 200.0\ndamping_ratio = 1.5\nhops = 2\nmax_rows = 12\nexclude = [["LLEG_*", "RLEG_*"]]'),
}


def class_of(type_name):
    return getattr(tasks, "".join(p.capitalize() for p in type_name.split("_")))


@pytest.fixture(scope="module")
def model(hrp2c):
    return hrp2c


standing = hrp2c_standing


def solve_with(model, q, v, task):
    ctrl = osid.Controller(model)
    for name, frame in (("right_foot", "r_sole"), ("left_foot", "l_sole")):
        ctrl.add_contact(osid.PlanarContact.rectangle(name, frame, 0.24, 0.136, mu=0.7))
    ctrl.push(task, level=1, q=q, t=0.3)
    ctrl.push(tasks.Posture("posture", target=q[7:], kp=1.0), level=2)
    ctrl.solve(q, v, 0.5)
    return ctrl.solve(q, v, 0.5)


def test_every_type_has_a_case_and_a_class():
    assert tuple(CASES) == tasks.TASK_TYPES
    for t in tasks.TASK_TYPES:
        assert class_of(t)("x", **CASES[t][0]).type == t


@pytest.mark.parametrize("type_name", list(CASES))
def test_python_keywords_make_the_task_of_the_toml_table(model, type_name):
    fields, body = CASES[type_name]
    py = class_of(type_name)("t", **fields)
    toml = tasks.Task.from_toml(f'name = "t"\ntype = "{type_name}"\n{body}')
    assert py == toml
    assert tasks.Task.from_toml(py.to_toml()) == py
    assert py.with_fields(**py.fields()) == py
    q = standing(model)
    v = 0.2 * np.random.default_rng(7).uniform(-1, 1, model.nv)
    a, b = solve_with(model, q, v, py), solve_with(model, q, v, toml)
    assert np.array_equal(a.qdd, b.qdd) and np.array_equal(a.tau, b.tau) and np.array_equal(a.f, b.f)
    assert a.iterations == b.iterations


def test_mistakes_give_the_scenario_files_messages():
    def python_error(**fields):
        with pytest.raises(osid.OsidError) as e:
            tasks.Com("c", **fields)
        return str(e.value)

    def toml_error(body):
        with pytest.raises(osid.OsidError) as e:
            tasks.Task.from_toml(f'name = "c"\ntype = "com"\n{body}')
        return str(e.value)

    assert "unknown field `kpp`, expected one of `name`, `position`, `offset`, `mask`, `kp`, `kv`" in python_error(kpp=1.0)
    assert "unknown field `kpp`" in toml_error("kpp = 1.0")
    assert "field `kp`: must be finite and ≥ 0" in python_error(kp=-1.0)
    assert "field `kp`: must be finite and ≥ 0" in toml_error("kp = -1.0")
    assert "unknown component `w`" in python_error(mask=["x", "w"])
    assert "unknown component `w`" in toml_error('mask = ["x", "w"]')
    with pytest.raises(osid.OsidError, match="unknown task type `comm`"):
        tasks.Task("comm", "c")
    with pytest.raises(osid.OsidError, match="unknown variant `comm`"):
        tasks.Task.from_toml('name = "c"\ntype = "comm"')


def test_angular_momentum_task_follows_its_reference(model):
    """The centroidal angular momentum's rate after the solve is -kp (L - L_ref) on the selected
    axes, checked by finite differences of osid.centroidal_momentum along (v, qdd)."""
    q = standing(model)
    v = 0.3 * np.random.default_rng(11).uniform(-1, 1, model.nv)
    kp, target = 4.0, np.array([0.0, 0.05, 0.0])
    ctrl = osid.Controller(model)
    for name, frame in (("right_foot", "r_sole"), ("left_foot", "l_sole")):
        ctrl.add_contact(osid.PlanarContact.rectangle(name, frame, 0.24, 0.136))
    ctrl.push(tasks.AngularMomentum("am", target=target, kp=kp), level=1)
    ctrl.push(tasks.Posture("posture", target=q[7:], kp=1.0), level=2)
    res = ctrl.solve(q, v)
    assert res.slack_norms["am"] < 1e-9

    def momentum(s):
        vs = v + s * res.qdd
        qs = osid.integrate(model, q, s * v + 0.5 * s * s * res.qdd)
        return np.asarray(osid.centroidal_momentum(model, model.create_data(), qs, vs)[0])[3:]

    h = 1e-5
    rate = (momentum(h) - momentum(-h)) / (2 * h)
    ang = momentum(0.0)
    np.testing.assert_allclose(res.errors["am"], ang - target, atol=1e-12)
    np.testing.assert_allclose(rate, -kp * (ang - target), atol=1e-5 * (1 + np.abs(rate).max()))
