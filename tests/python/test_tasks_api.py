"""Tests of the osid controller binding (osid.Controller, contacts, osid.tasks).

Every solve is checked with osid's own rigid-body functions: the dynamics residual
M q̈ + b − Sᵀτ − Σ J_kᵀ f_k, the normal forces, and the vertical force balance m (g + c̈_z).
"""

import numpy as np
import pytest

import osid
from conftest import hrp2c_standing
from osid import tasks

LX, LY = 0.24, 0.136
CORNERS = np.array([[LX / 2, LY / 2, 0.0], [-LX / 2, LY / 2, 0.0], [-LX / 2, -LY / 2, 0.0], [LX / 2, -LY / 2, 0.0]])
FORMULATIONS = ["full", "reduced", "reduced_explicit_force"]
G = 9.81


@pytest.fixture(scope="module")
def model(hrp2c):
    return hrp2c


standing = hrp2c_standing


def placement(model, q, frame):
    data = model.create_data()
    osid.forward_kinematics(model, data, q)
    return osid.frame_placement(model, data, frame)


def com_of(model, q):
    return osid.center_of_mass(model, model.create_data(), q)


def se3(name, frame, T, **fields):
    """An Se3 task towards the 4x4 placement T."""
    return tasks.Se3(name, frame=frame, position=T[:3, 3], rotation=T[:3, :3], **fields)


def make_controller(model, q, formulation, hand_kp=30.0, friction=None):
    ctrl = osid.Controller(model, formulation=formulation, dt=1e-3)
    ctrl.add_contact(osid.PlanarContact("right_foot", "r_sole", CORNERS, mu=friction))
    ctrl.add_contact(osid.PlanarContact("left_foot", "l_sole", CORNERS, mu=friction))
    ctrl.push(tasks.Com("com", position=com_of(model, q) + [0.01, 0.0, -0.01], kp=50.0), level=1)
    target = placement(model, q, "r_wrist").copy()
    target[0, 3] += 0.05
    ctrl.push(se3("hand", "r_wrist", target, kp=hand_kp), level=2)
    ctrl.push(tasks.Posture("posture", target=q[7:], kp=10.0), level=3)
    ctrl.push(tasks.ForceRegularization("forces"), level=4)
    return ctrl


def point_jacobians(model, q, contact_frames):
    """World-axes Jacobians (3×nv) of every contact point, in force-stacking order."""
    data = model.create_data()
    osid.forward_kinematics(model, data, q)
    out = []
    for _, frame, corners in contact_frames:
        oMf = osid.frame_placement(model, data, frame)
        J = osid.frame_jacobian(model, data, frame, "local_world_aligned")
        for c in corners:
            p = oMf[:3, :3] @ c  # offset of the point from the frame origin, world axes
            px = np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])
            out.append(J[:3] - px @ J[3:])
    return out


def check_solution(model, q, v, res, contact_frames):
    nv = model.nv
    data = model.create_data()
    M = osid.crba(model, data, q)
    b = osid.nonlinear_effects(model, data, q, v)
    tau_full = np.concatenate([np.zeros(6), res.tau])
    jacs = point_jacobians(model, q, contact_frames)
    f = res.f.reshape(-1, 3)
    assert f.shape[0] == len(jacs)
    jtf = sum(J.T @ fk for J, fk in zip(jacs, f))
    mq = M @ res.qdd
    r = mq + b - tau_full - jtf
    scale = max(np.abs(mq).max(), np.abs(b).max(), np.abs(tau_full).max(), np.abs(jtf).max())
    assert np.abs(r).max() <= 1e-8 * (1.0 + scale), f"dynamics residual {np.abs(r).max():.3e} (scale {scale:.1f})"
    # Contact points do not accelerate (planar, non-sliding contacts): J a + J̇ v = 0 is checked via
    # the classical acceleration of the sole frames.
    for _, frame, _ in contact_frames:
        osid.forward_kinematics(model, data, q, v, res.qdd)
        acc = osid.frame_classical_acceleration(model, data, frame, "local_world_aligned")
        assert np.abs(acc).max() <= 1e-7, f"{frame} accelerates: {acc}"
    # Forces: normal components ≥ 0, the dicts agree with the stacked vector.
    for name, fn in res.normal_forces.items():
        assert fn.shape == (4,) and res.forces[name].shape == (4, 3)
        assert fn.min() >= -1e-9, f"{name}: normal force {fn.min():.3e}"
    assert list(res.forces) == [n for n, _, _ in contact_frames]
    stacked = np.concatenate([res.forces[n] for n, _, _ in contact_frames])
    np.testing.assert_allclose(stacked, f, rtol=0, atol=1e-12)
    # Vertical balance: Σ f_z = m (g + c̈_z).
    osid.center_of_mass(model, data, q, v, res.qdd)
    mass = model.mass
    expected = mass * (G + data.acom[2])
    assert abs(f[:, 2].sum() - expected) <= 1e-6 * expected, f"Σf_z = {f[:, 2].sum():.9f}, m(g + c̈_z) = {expected:.9f}"
    assert res.qdd.shape == (nv,) and res.tau.shape == (nv - 6,)
    assert res.qdd.dtype == np.float64 and res.f.dtype == np.float64


SOLES = [("right_foot", "r_sole", CORNERS), ("left_foot", "l_sole", CORNERS)]


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_solve_is_exact_for_every_formulation(model, formulation):
    q = standing(model)
    rng = np.random.default_rng(3)
    for k, v in enumerate([np.zeros(model.nv), 0.3 * rng.uniform(-1, 1, model.nv)]):
        ctrl = make_controller(model, q, formulation)
        assert ctrl.formulation == formulation
        res = ctrl.solve(q, v, 0.0)
        assert res.status in ("optimal", "infeasible")
        assert res.status == "optimal" or all(lvl is not None and lvl >= 2 for lvl, _, _ in res.infeasible), res.infeasible
        check_solution(model, q, v, res, SOLES)
        # Results by name.
        assert set(res.forces) == {"right_foot", "left_foot"}
        assert set(res.normal_forces) == {"right_foot", "left_foot"}
        for d in (res.slacks, res.slack_norms, res.errors, res.levels):
            assert set(d) == {"com", "hand", "posture", "forces"}
        assert res.levels == {"com": 1, "hand": 2, "posture": 3, "forces": 4}
        assert res.errors["hand"].shape == (6,) and res.errors["com"].shape == (3,)
        assert res.errors["posture"].shape == (model.nv - 6,)
        assert res.slacks["hand"].shape == (6,)
        np.testing.assert_allclose(res.errors["hand"][:3], [-0.05, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(res.errors["com"], [-0.01, 0.0, 0.01], atol=1e-12)
        assert res.slack_norms["com"] <= 1e-8
        assert res.iterations >= 0 and res.n_variables > 0
        assert set(res.timings) == {"rbd_us", "formulation_us", "solve_us", "total_us"}
        assert res.timings["total_us"] > 0


def test_formulations_agree(model):
    q = standing(model)
    v = 0.2 * np.random.default_rng(5).uniform(-1, 1, model.nv)
    res = {f: make_controller(model, q, f).solve(q, v, 0.0) for f in FORMULATIONS}
    full = res["full"]
    for f in ("reduced", "reduced_explicit_force"):
        np.testing.assert_allclose(res[f].qdd, full.qdd, atol=1e-6)
        np.testing.assert_allclose(res[f].tau, full.tau, atol=1e-6 * (1 + np.abs(full.tau).max()))
        np.testing.assert_allclose(res[f].f, full.f, atol=1e-6 * (1 + np.abs(full.f).max()))
    assert res["full"].n_variables > res["reduced_explicit_force"].n_variables > res["reduced"].n_variables


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_closed_loop_hand_error_decreases(model, formulation):
    q = standing(model)
    v = np.zeros(model.nv)
    dt = 1e-3
    ctrl = make_controller(model, q, formulation, hand_kp=100.0, friction=0.8)
    norms = []
    for k in range(300):
        res = ctrl.solve(q, v, k * dt)
        if k % 50 == 0:
            check_solution(model, q, v, res, SOLES)
        norms.append(np.linalg.norm(res.errors["hand"]))
        v = v + res.qdd * dt
        q = osid.integrate(model, q, v * dt)
    assert norms[0] == pytest.approx(0.05, abs=1e-9)
    assert norms[-1] < 0.3 * norms[0], norms[::50]
    assert all(b < a for a, b in zip(norms[::50], norms[50::50])), norms[::50]
    # The feet stayed put.
    for frame in ("r_sole", "l_sole"):
        assert abs(placement(model, q, frame)[2, 3]) < 1e-5


def test_set_target_set_level_remove(model):
    q = standing(model)
    ctrl = make_controller(model, q, "reduced")
    oMh = placement(model, q, "r_wrist")
    ctrl.set_target("hand", position=oMh[:3, 3], rotation=oMh[:3, :3])  # the current placement: zero error
    res = ctrl.solve(q, np.zeros(model.nv))
    np.testing.assert_allclose(res.errors["hand"], 0.0, atol=1e-12)
    assert ctrl.level("hand") == 2 and res.levels["hand"] == 2
    c = com_of(model, q)
    ctrl.set_target("com", position=c + [0.0, 0.02, 0.0])
    np.testing.assert_allclose(ctrl.solve(q, np.zeros(model.nv)).errors["com"], [0.0, -0.02, 0.0], atol=1e-12)
    target = q[7:].copy()
    target[0] += 0.1
    ctrl.set_target("posture", target=target)
    assert ctrl.solve(q, np.zeros(model.nv)).errors["posture"][0] == pytest.approx(-0.1)
    # A bad target keeps the old task.
    with pytest.raises(osid.OsidError, match="has 29 values for 30 joints"):
        ctrl.set_target("posture", target=target[:-1])
    with pytest.raises(osid.OsidError, match="rotation"):
        ctrl.set_target("hand", rotation=np.eye(3) * 2)
    with pytest.raises(osid.OsidError, match="unknown field `target`"):
        ctrl.set_target("forces", target=1.0)
    with pytest.raises(osid.OsidError, match="unknown task"):
        ctrl.set_target("nope", position=c)
    assert ctrl.solve(q, np.zeros(model.nv)).errors["posture"][0] == pytest.approx(-0.1)
    assert ctrl.has_task("posture") and ctrl.level("posture") == 3
    ctrl.set_level("hand", 5)
    assert dict(ctrl.tasks)["hand"] == 5
    assert ctrl.solve(q, np.zeros(model.nv)).levels["hand"] == 5
    ctrl.remove("hand")
    assert not ctrl.has_task("hand")
    assert "hand" not in ctrl.solve(q, np.zeros(model.nv)).errors
    with pytest.raises(osid.OsidError, match="unknown task"):
        ctrl.remove("hand")
    with pytest.raises(osid.OsidError, match="unknown task"):
        ctrl.set_level("hand", 1)
    # The name is free again.
    ctrl.push(se3("hand", "r_wrist", oMh, kp=10.0, mask=["x", "y", "z"]), level=2)
    assert ctrl.solve(q, np.zeros(model.nv)).slacks["hand"].shape == (3,)


def test_gaze_set_target(model):
    q = standing(model)
    ctrl = make_controller(model, q, "reduced")
    cam = placement(model, q, "head_camera")
    point = cam[:3, :3] @ [0.0, 0.0, 2.0] + cam[:3, 3]  # on the optical axis, 2 m ahead
    ctrl.push(tasks.Gaze("gaze", frame="head_camera", point=point, kp=20.0), level=2)
    np.testing.assert_allclose(ctrl.solve(q, np.zeros(model.nv)).errors["gaze"], 0.0, atol=1e-12)
    ctrl.set_target("gaze", point=cam[:3, :3] @ [0.2, 0.0, 2.0] + cam[:3, 3])
    np.testing.assert_allclose(ctrl.solve(q, np.zeros(model.nv)).errors["gaze"], [0.1, 0.0], atol=1e-12)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_every_task_kind(model, formulation):
    q = standing(model)
    v = np.zeros(model.nv)
    ctrl = osid.Controller(model, formulation=formulation)
    ctrl.add_contact(osid.PlanarContact("right_foot", "r_sole", CORNERS, mu=0.7, generators=6))
    ctrl.add_contact(osid.PlanarContact.rectangle("left_foot", "l_sole", LX, LY, mu=0.7))
    rf, lf = placement(model, q, "r_sole"), placement(model, q, "l_sole")
    mid = 0.5 * (rf[:3, 3] + lf[:3, 3])
    c = com_of(model, q)
    wrist = placement(model, q, "l_wrist")
    for task, level in [
        (tasks.JointPositionLimits("qlim", preview=0.02), 0),
        (tasks.JointVelocityLimits("vlim"), 0),
        (tasks.TorqueLimits("tlim"), 0),
        (tasks.CapturePoint("cp", lo=mid[:2] - [0.1, 0.2], hi=mid[:2] + [0.1, 0.2]), 0),
        (tasks.Com("com", position=c, kp=30.0, mask=["x", "y"]), 1),
        (tasks.Interpolation("reach", frame="l_wrist", position=wrist[:3, 3] + [0.05, 0.0, 0.02], duration=0.5), 2),
        (se3("waist", "root_joint", placement(model, q, "root_joint"), kp=10.0, mask=["z", "rx", "ry"], local=True), 2),
        (tasks.Posture("arm", joints=["RARM_JOINT0", "RARM_JOINT1"], target=[0.1, -0.1], kp=[5.0, 6.0], kv=1.0), 3),
        (tasks.Cop("cop", contact="right_foot", target=rf[:3, 3]), 4),
        (tasks.NormalForce("share", contact="left_foot", target=0.5 * model.mass * G), 4),
        (tasks.ForceRegularization("forces", contacts=["right_foot"]), 5),
        (tasks.TorqueRegularization("treg"), 6),
        (tasks.Posture("posture", target=q[7:], kp=1.0), 7),
    ]:
        assert isinstance(task, tasks.Task) and not task.pushed
        ctrl.push(task, level=level, q=q)
        assert task.pushed
    res = ctrl.solve(q, v, 0.0)
    # Only the least-squares tasks (force and torque regularization, postures) may be infeasible.
    assert res.status in ("optimal", "infeasible")
    assert all(lvl is not None and lvl >= 3 for lvl, _, _ in res.infeasible), res.infeasible
    check_solution(model, q, v, res, SOLES)
    assert set(res.errors) == {n for n, _ in ctrl.tasks}
    assert res.errors["qlim"].shape == (0,)
    assert res.errors["cp"].shape == (2,) and res.errors["arm"].shape == (2,)
    np.testing.assert_allclose(res.normal_forces["left_foot"].sum(), 0.5 * model.mass * G, rtol=1e-8)
    # CoP of the right foot at its centre.
    fr = res.forces["right_foot"]
    cop = (res.points["right_foot"] * fr[:, 2:3]).sum(0) / fr[:, 2].sum()
    np.testing.assert_allclose(cop[:2], rf[:2, 3], atol=1e-8)
    w = res.wrenches["right_foot"]
    np.testing.assert_allclose(w[:3], fr.sum(0), atol=1e-9)
    # Polygon capture point on the support hull (counter-clockwise).
    hull = np.array([[mid[0] + 0.1, mid[1] - 0.2], [mid[0] + 0.1, mid[1] + 0.2], [mid[0] - 0.1, mid[1] + 0.2], [mid[0] - 0.1, mid[1] - 0.2]])
    ctrl.push(tasks.CapturePoint("cp2", vertices=hull), level=0)
    res = ctrl.solve(q, v, 0.0)
    assert all(lvl >= 3 for lvl, _, _ in res.infeasible), res.infeasible
    assert res.slack_norms["cp2"] == 0.0
    with pytest.raises(osid.OsidError, match="counter-clockwise"):
        tasks.CapturePoint("cw", vertices=hull[::-1])
    # Gain / mask / shape validation at construction, in the scenario files' words.
    with pytest.raises(osid.OsidError, match="invalid length 2"):
        tasks.Com("c", position=[0, 0], kp=1.0)
    with pytest.raises(osid.OsidError, match="field `kp`"):
        tasks.Se3("s", frame="r_wrist", kp=-1.0)
    with pytest.raises(osid.OsidError, match="field `mask`: unknown component `w`"):
        tasks.Se3("s", frame="r_wrist", kp=1.0, mask=["x", "w"])
    with pytest.raises(osid.OsidError, match="field `mask`"):
        tasks.Com("c", position=[0, 0, 0], kp=1.0, mask=[])
    with pytest.raises(osid.OsidError, match="unknown field `kpp`, expected one of"):
        tasks.Com("c", kpp=1.0)
    with pytest.raises(osid.OsidError, match="missing field `frame`"):
        tasks.Se3("s")
    with pytest.raises(osid.OsidError, match="non-finite"):
        tasks.Com("c", position=[0.0, np.nan, 0.0])
    with pytest.raises(TypeError):
        tasks.Com("c", [0.0, 0.0, 0.8])  # fields are keywords


def test_contact_ramps(model):
    q = standing(model)
    v = np.zeros(model.nv)
    ctrl = make_controller(model, q, "full")
    before = ctrl.solve(q, v, 0.0)
    ctrl.remove_contact("left_foot", ramp=0.1, t=0.0)
    res = ctrl.solve(q, v, 0.05)
    assert res.caps["right_foot"] is None
    cap = res.caps["left_foot"]
    assert cap == pytest.approx(0.5 * before.normal_forces["left_foot"].max()) and res.normal_forces["left_foot"].max() <= cap + 1e-9
    check_solution(model, q, v, res, SOLES)
    res = ctrl.solve(q, v, 0.1)  # the removal ramp is over: the contact is gone
    assert set(res.forces) == {"right_foot"} and ctrl.contact_names == ["right_foot"]
    check_solution(model, q, v, res, SOLES[:1])
    ctrl.add_contact(osid.PlanarContact("left_foot", "l_sole", CORNERS), ramp=0.2, t=0.1)
    caps = []
    for t in (0.1, 0.15, 0.2):
        res = ctrl.solve(q, v, t)
        caps.append(res.caps["left_foot"])
        assert res.normal_forces["left_foot"].max() <= caps[-1] + 1e-9
        check_solution(model, q, v, res, SOLES[:1] + SOLES[1:])
    # The cap grows linearly from 0 (its peak is the crate's choice) and is released at the end.
    assert caps[0] == 0.0 and caps[1] > 0.0 and caps[2] == pytest.approx(2.0 * caps[1])
    assert ctrl.solve(q, v, 0.3 + 1e-9).caps["left_foot"] is None
    assert ctrl.has_contact("left_foot")
    # A point contact on the hand (explicit-force formulation tolerates any contact set).
    ctrl2 = osid.Controller(model, formulation="reduced_explicit_force")
    ctrl2.add_contact(osid.PointContact("rf", "r_sole", mu=1.0, generators=8))
    ctrl2.push(tasks.Posture("posture", target=q[7:], kp=10.0), level=1)
    res = ctrl2.solve(q, v)
    assert res.forces["rf"].shape == (1, 3) and res.normal_forces["rf"][0] >= -1e-9
    check_solution_point = point_jacobians(model, q, [("rf", "r_sole", np.zeros((1, 3)))])
    data = model.create_data()
    r = osid.crba(model, data, q) @ res.qdd + osid.nonlinear_effects(model, data, q, v) \
        - np.concatenate([np.zeros(6), res.tau]) - check_solution_point[0].T @ res.f
    assert np.abs(r).max() <= 1e-8 * (1 + model.mass * G)


def test_bad_input_raises_osid_error(model):
    q = standing(model)
    v = np.zeros(model.nv)
    ctrl = make_controller(model, q, "reduced")
    # Unknown frame in an SE3 task: raised at push, the handle stays unpushed.
    bad = se3("bad", "no_such_frame", np.eye(4), kp=1.0)
    with pytest.raises(osid.OsidError, match="unknown frame 'no_such_frame'"):
        ctrl.push(bad, level=2)
    assert not bad.pushed and not ctrl.has_task("bad")
    # NaN in the state.
    qn = q.copy()
    qn[10] = np.nan
    with pytest.raises(osid.OsidError, match="q"):
        ctrl.solve(qn, v, 0.0)
    with pytest.raises(osid.OsidError):
        ctrl.solve(q, np.full(model.nv, np.nan), 0.0)
    with pytest.raises(osid.OsidError):
        ctrl.solve(q[:-1], v, 0.0)
    with pytest.raises(osid.OsidError):
        ctrl.solve(q, v, np.inf)
    # Wrong posture target length (all actuated joints).
    with pytest.raises(osid.OsidError, match="field `target`: has 29 values for 30 joints"):
        ctrl.push(tasks.Posture("p2", target=q[8:], kp=1.0), level=3)
    with pytest.raises(osid.OsidError, match="field `kp`: has 2 values for 30 joints"):
        ctrl.push(tasks.Posture("p3", target=q[7:], kp=[1.0, 2.0]), level=3)
    with pytest.raises(osid.OsidError, match="`NOPE` matches no actuated joint"):
        ctrl.push(tasks.Posture("p4", joints=["NOPE"], target=[0.0], kp=1.0), level=3)
    with pytest.raises(osid.OsidError, match="has 2 values for 1 joints"):
        ctrl.push(tasks.Posture("p5", joints=["RARM_JOINT0"], target=[0.0, 1.0], kp=1.0), level=3)
    # A target relative to the start state needs it.
    with pytest.raises(osid.OsidError, match="start state"):
        ctrl.push(tasks.Se3("rel", frame="l_wrist", offset=[0.0, 0.0, 0.1]), level=3)
    # Unknown contact name.
    with pytest.raises(osid.OsidError, match="unknown contact 'nope'"):
        ctrl.remove_contact("nope")
    with pytest.raises(osid.OsidError, match="already exists"):
        ctrl.add_contact(osid.PlanarContact("right_foot", "r_sole", CORNERS))
    with pytest.raises(osid.OsidError, match="unknown frame"):
        ctrl.add_contact(osid.PointContact("x", "no_such_frame"))
    # Unknown formulation.
    with pytest.raises(osid.OsidError, match="unknown formulation 'fancy'"):
        osid.Controller(model, formulation="fancy")
    with pytest.raises(osid.OsidError):
        osid.Controller(model, dt=0.0)
    # Pushing a handle twice, duplicate task names.
    t = tasks.TorqueRegularization("treg")
    ctrl.push(t, level=6)
    with pytest.raises(osid.OsidError, match="already pushed"):
        ctrl.push(t, level=6)
    with pytest.raises(osid.OsidError, match="already exists"):
        ctrl.push(tasks.TorqueRegularization("treg"), level=6)
    with pytest.raises(TypeError):
        ctrl.push("not a task", level=1)
    # Bad contact descriptions.
    with pytest.raises(osid.OsidError, match="shape"):
        osid.PlanarContact("c", "r_sole", np.zeros((4, 2)))
    with pytest.raises(osid.OsidError, match="generators"):
        osid.PlanarContact("c", "r_sole", CORNERS, mu=0.5, generators=2)
    with pytest.raises(osid.OsidError, match="normal"):
        osid.PointContact("c", "r_sole", normal=(0, 0, 0))
    with pytest.raises(osid.OsidError, match="ramp"):
        ctrl.remove_contact("right_foot", ramp=-1.0)
    # A force task on an absent contact fails at solve; the reduced formulation needs 3 points.
    ctrl.push(tasks.NormalForce("nf", contact="absent", target=10.0), level=5)
    with pytest.raises(osid.OsidError, match="unknown contact 'absent'"):
        ctrl.solve(q, v, 0.0)
    one = osid.Controller(model, formulation="reduced")
    one.add_contact(osid.PointContact("rf", "r_sole"))
    with pytest.raises(osid.OsidError, match="rank"):
        one.solve(q, v)
    # The controller is still usable after errors.
    ctrl.remove("nf")
    res = ctrl.solve(q, v, 0.0)
    assert res.status in ("optimal", "infeasible") and all(lvl >= 2 for lvl, _, _ in res.infeasible)
    assert issubclass(osid.OsidError, ValueError)


def test_exports():
    for name in ("Controller", "PlanarContact", "PointContact", "ControlResult", "Contact"):
        assert name in osid.__all__ and getattr(osid, name).__doc__
    for name in tasks.__all__:
        cls = getattr(tasks, name)
        if name != "TASK_TYPES":
            assert cls.__module__ == "osid.tasks" and cls.__doc__, name
    # One class per task type, named after it, making tasks of that type.
    assert len(tasks.TASK_TYPES) == len(tasks.__all__) - 2
    for t in tasks.TASK_TYPES:
        cls = getattr(tasks, "".join(p.capitalize() for p in t.split("_")))
        assert issubclass(cls, tasks.Task)
    assert osid.tasks is tasks


def test_level_damping_and_limit_damping_ratio(model):
    q = standing(model)
    v = np.zeros(model.nv)
    strict = make_controller(model, q, "reduced")
    a = strict.solve(q, v, 0.0)
    damped = make_controller(model, q, "reduced")
    damped.set_level_damping(2, 0.5)
    assert damped.level_damping(2) == 0.5 and damped.level_damping(1) == 0.0
    b = damped.solve(q, v, 0.0)
    # The hand level (2) is met exactly when strict, with a slack when damped; the CoM above is not touched.
    assert a.slack_norms["hand"] < 1e-8
    assert b.slack_norms["hand"] > 1e-4
    assert abs(a.slack_norms["com"] - b.slack_norms["com"]) < 1e-9
    for bad in (float("nan"), -1.0, float("inf")):
        with pytest.raises(osid.OsidError):
            damped.set_level_damping(2, bad)
    lim = tasks.JointPositionLimits("limits", preview=0.2, damping_ratio=2 ** -0.5)
    damped.push(lim, level=0)
    damped.solve(q, v, 0.0)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(osid.OsidError):
            tasks.JointPositionLimits("bad", damping_ratio=bad)


def reach_5cm(model, q, **options):
    """A controller on both soles with the right wrist 5 cm forward (level 1) over a posture at
    `q` (level 2); `options` go to `osid.Controller`."""
    ctrl = osid.Controller(model, **options)
    ctrl.add_contact(osid.PlanarContact("right_foot", "r_sole", CORNERS))
    ctrl.add_contact(osid.PlanarContact("left_foot", "l_sole", CORNERS))
    target = placement(model, q, "r_wrist").copy()
    target[0, 3] += 0.05
    ctrl.push(se3("hand", "r_wrist", target, kp=30.0), level=1)
    ctrl.push(tasks.Posture("posture", target=q[7:], kp=10.0), level=2)
    return ctrl


def test_damping_anchor(model):
    q = standing(model)
    v = np.zeros(model.nv)
    with pytest.raises(osid.OsidError, match="damping_anchor"):
        osid.Controller(model, damping_anchor="origin")
    results = {}
    for anchor in ("start", "reference"):
        ctrl = reach_5cm(model, q, formulation="reduced", dt=1e-3, damping_anchor=anchor)
        ctrl.set_level_damping(1, 0.5)
        first = ctrl.solve(q, v, 0.0)
        again = ctrl.solve(q, v, 0.0)  # warm-started from the first
        results[anchor] = (first.slack_norms["hand"], again.slack_norms["hand"])
        assert first.slack_norms["hand"] > 1e-4
    # Anchored at the stage's start it depends on where the solve starts (here 0.364 cold, 0.088
    # warm); anchored at the reference it has one solution: the warm re-solve agrees.
    a, b = results["start"]
    assert abs(a - b) > 1e-3
    a, b = results["reference"]
    assert abs(a - b) <= 1e-9 * max(1.0, a)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_map_warm_start_changes_no_solution(model, formulation):
    """The warm start mapped through (qdd, tau, f) and the raw one give the same solutions (1e-8)
    along a closed-loop reach; a non-bool option is a TypeError."""
    q = standing(model)
    v = np.zeros(model.nv)
    outs = []
    for mapped in (True, False):
        ctrl = reach_5cm(model, q, formulation=formulation, map_warm_start=mapped)
        qq, vv, run = q.copy(), v.copy(), []
        for k in range(50):
            out = ctrl.solve(qq, vv, k * 1e-3)
            run.append(np.concatenate([out.qdd, out.tau, out.f]))
            vv = vv + 1e-3 * out.qdd
            qq = osid.integrate(model, qq, vv * 1e-3)
        outs.append(np.array(run))
    assert np.abs(outs[0] - outs[1]).max() <= 1e-8 * (1.0 + np.abs(outs[1]).max())
    with pytest.raises(TypeError):
        osid.Controller(model, map_warm_start="yes")


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_force_rate_bounds_the_change_between_ticks(model, formulation):
    """A step of the CoM target moves weight between the feet at once; a ForceRate level above
    the CoM lets each sole's resultant move by at most max_rate * dt per axis per tick."""
    q = standing(model)
    v = np.zeros(model.nv)
    c = com_of(model, q)

    def jumps(rate):
        ctrl = make_controller(model, q, formulation)
        if rate is not None:
            ctrl.push(tasks.ForceRate("rate", max_rate=rate), level=0)
        ctrl.set_target("com", position=c)
        before = ctrl.solve(q, v, 0.0)
        fz0 = {n: f.sum() for n, f in before.normal_forces.items()}
        ctrl.set_target("com", position=c + [0.0, -0.03, 0.0])
        res = ctrl.solve(q, v, 1e-3)
        check_solution(model, q, v, res, SOLES)
        return max(abs(res.normal_forces[n].sum() - fz0[n]) for n in fz0), res

    free, _ = jumps(None)
    bounded, res = jumps(1000.0)  # 1 N per 1-ms tick
    assert free > 20.0, free
    assert bounded <= 1.0 + 1e-9, bounded
    assert res.levels["rate"] == 0
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="max_rate"):
            tasks.ForceRate("rate", max_rate=bad)
