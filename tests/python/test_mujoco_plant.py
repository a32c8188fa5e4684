"""The MuJoCo plant (osid.mujoco, mujoco==4.0.0 from requirements-test.txt).

Oracle: the converted MjModel's mass matrix, generalized gravity, total mass and CoM at random
configurations equal osid-rbd's once MuJoCo's coordinates are mapped to osid's (qvel = T v, T
turning the base's linear velocity from the base frame to the world and permuting the joints):
M_osid = Tᵀ M_mj T to 1e-9 relative. That checks the frames, the inertias, the joint axes and
order, and the quaternion order and velocity conventions of the conversion. Then closed loops:
reach and the armchair pass every check in MuJoCo; bad input raises errors naming it."""
import os
import re
import subprocess
import sys
import sysconfig

import numpy as np
import pytest

import osid

import mujoco  # noqa: E402  (requirements-test.txt pins it: no skip)
from osid.mujoco import MujocoPlant, build_spec  # noqa: E402
from osid.mujoco.plant import JointMap  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SC = os.path.join(ROOT, "scenarios")
HRP2C = os.path.join(ROOT, "robots", "hrp2c", "hrp2c.urdf")
SHARE = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share")
TALOS = os.path.join(SHARE, "example-robot-data", "robots", "talos_data", "robots", "talos_reduced.urdf")


def plant_dict(urdf, package_dirs, scene=None):
    return {"urdf": urdf, "package_dirs": package_dirs, "free_flyer": True, "armature": 0.0, "dt": 1e-3,
            "substeps": 1, "duration": 1.0, "scene": scene or {"name": "empty", "objects": []}}


def random_q(model, rng):
    q = osid.neutral(model)
    q[:3] = rng.uniform(-1, 1, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    lo, hi = model.lower_position_limit[7:], model.upper_position_limit[7:]
    q[7:] = lo + (hi - lo) * rng.uniform(size=len(lo))
    return q


def velocity_map(jm, q):
    """T with qvel = T v at q (the map is linear in v)."""
    return np.column_stack([jm.qvel(q, e) for e in np.eye(jm.nv)])


@pytest.mark.parametrize("name", ["hrp2c", "talos"])
def test_mass_matrix_gravity_and_com_agree_with_rbd(name):
    urdf, osid_dirs, mj_dirs = (HRP2C, [os.path.join(ROOT, "robots")], [os.path.join(ROOT, "robots")]) if name == "hrp2c" \
        else (TALOS, [os.path.join(SHARE, "example-robot-data", "robots")], [SHARE])
    model = osid.Model.from_urdf(urdf, free_flyer=True, package_dirs=osid_dirs)
    data = model.create_data()
    m = build_spec(plant_dict(urdf, mj_dirs), osid.mujoco.MujocoOptions()).compile()
    d = mujoco.MjData(m)
    jm = JointMap(model, m)
    rng = np.random.default_rng(7)
    M_mj = np.zeros((m.nv, m.nv))
    assert m.body_subtreemass[0] == pytest.approx(model.mass, rel=1e-12)
    for _ in range(5):
        q = random_q(model, rng)
        d.qpos[:] = jm.qpos(q)
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, M_mj)
        T = velocity_map(jm, q)
        M = osid.crba(model, data, q)
        assert np.abs(T.T @ M_mj @ T - M).max() <= 1e-9 * np.abs(M).max()
        g = osid.gravity(model, data, q)
        assert np.abs(T.T @ d.qfrc_bias - g).max() <= 1e-9 * np.abs(g).max()
        assert np.abs(d.subtree_com[0] - osid.center_of_mass(model, data, q)).max() <= 1e-12


def test_state_round_trips_through_mujoco(hrp2c):
    s = osid.Session(os.path.join(SC, "reach.toml"), backend="external", duration=0.01)
    p = MujocoPlant(s.plant_spec(), s.q)
    rng = np.random.default_rng(3)
    q, v = random_q(hrp2c, rng), rng.normal(size=hrp2c.nv)
    p.set_state(q, v)
    q2, v2 = p.state()
    sign = 1.0 if q2[6] * q[6] > 0 else -1.0
    assert np.abs(q2[:3] - q[:3]).max() < 1e-12 and np.abs(sign * q2[3:7] - q[3:7]).max() < 1e-12
    assert np.abs(q2[7:] - q[7:]).max() < 1e-12 and np.abs(v2 - v).max() < 1e-12


def test_standing_contacts_carry_the_weight_upwards(hrp2c):
    s = osid.Session(os.path.join(SC, "reach.toml"), backend="external", duration=0.3)
    p = MujocoPlant(s.plant_spec(), s.q)
    osid.mujoco.advance(s, p)
    cs = p.contacts()
    assert len(cs) == 8 and all(c["normal"][2] > 0.999 and c["force"][2] > 0 for c in cs)
    total = sum(c["force"] for c in cs)
    assert total[2] == pytest.approx(hrp2c.mass * 9.81, rel=1e-3) and np.abs(total[:2]).max() < 1e-2


def checks_failed(res):
    return [f"{c['name']}: {c['detail']}" for c in res["checks"] if not c["passed"]]


def test_reach_passes_every_check_in_mujoco():
    res = osid.run_scenario(os.path.join(SC, "reach.toml"), backend="mujoco", progress=False)
    assert res["passed"], res["report"]
    assert res["min_sensed_normal_force"] is not None and res["max_slip"]["r_sole"] < 1e-3


def test_hrp2c_and_talos_walk_in_mujoco():
    """The walking scenarios pass every check in MuJoCo: hrp2c's 22 steps with the 103° turn and
    the stop, TALOS's 13 steps and stop (the contacts the stack lands on are MuJoCo's)."""
    for name, steps in (("walk.toml", 20), ("walk_talos.toml", 10)):
        res = osid.run_scenario(os.path.join(SC, name), backend="mujoco", progress=False)
        assert res["passed"], res["report"]
        wk = res["walking"]
        assert wk["steps"] >= steps and wk["stopped_at"] is not None, res["report"]
        assert wk["max_stance_slip"] < 0.002 and wk["zmp_inside_fraction"] >= 0.99, res["report"]


def test_armchair_passes_every_check_in_mujoco(tmp_path):
    out = tmp_path / "armchair.mcap"
    res = osid.run_scenario(os.path.join(SC, "armchair.toml"), backend="mujoco", out=str(out), progress=False)
    assert res["passed"], res["report"]
    assert res["log"]["ticks"] == res["ticks"] and out.stat().st_size > 0


def write_scene(tmp_path, objects):
    scene = tmp_path / "scene.toml"
    scene.write_text('name = "odd"\n' + "".join(f"\n[[object]]\n{o}\n" for o in objects))
    text = open(os.path.join(SC, "reach.toml")).read().replace("../crates/sim/scenes/flat.toml", str(scene))
    return text.replace("../robots/", os.path.join(ROOT, "robots") + "/")


def test_a_scene_object_mujoco_cannot_represent_is_named(tmp_path):
    tri = 'name = "ramp"\ntype = "trimesh"\nvertices = [[0,0,0],[1,0,0],[0,1,0.2]]\ntriangles = [[0,1,2]]'
    text = write_scene(tmp_path, ['name = "ground"\ntype = "plane"', tri])
    with pytest.raises(osid.OsidError, match="scene object `ramp` \\(trimesh\\) cannot be represented"):
        osid.run_scenario(text, backend="mujoco", progress=False)


def test_mode_kinematic_is_refused():
    with pytest.raises(osid.OsidError, match="mode `kinematic`"):
        osid.run_scenario(os.path.join(SC, "reach.toml"), backend="mujoco", mode="kinematic", progress=False)


def test_a_missing_mujoco_package_is_named():
    code = ("import sys; sys.modules['mujoco'] = None\n"
            "import osid\n"
            "try:\n    osid.run_scenario('scenarios/reach.toml', backend='mujoco', progress=False)\n"
            "except ImportError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert "needs the `mujoco` package" in out and "osid[mujoco]" in out


def test_the_command_line_runs_mujoco(tmp_path):
    out = tmp_path / "run.mcap"
    r = subprocess.run([sys.executable, "-m", "osid", "run", os.path.join(SC, "reach.toml"), "--backend", "mujoco",
                        "--duration", "0.5", "--out", str(out), "--quiet"], cwd=ROOT, capture_output=True, text=True)
    assert "reach: 500 ticks" in r.stdout, r.stdout + r.stderr
    assert out.exists()


def test_a_heightfield_keeps_its_heights_and_orientation():
    """heights[iy][ix] (rows along +y, first row at −y) as osid-sim reads them: the MuJoCo
    surface at the grid's corners is the corner heights."""
    from osid.mujoco.model import MujocoOptions, add_scene

    spec = mujoco.MjSpec()
    h = np.array([[0.1 * ix + 0.01 * iy for ix in range(4)] for iy in range(3)])
    add_scene(spec, {"objects": [{"name": "hf", "type": "heightfield", "friction": 0.8, "position": np.zeros(3),
                                  "rotation": np.eye(3), "heights": h, "size": [3.0, 2.0]}]}, MujocoOptions())
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    geom = np.zeros(1, dtype=np.int32)
    for (x, y), z in {(-1.5, -1.0): h[0, 0], (1.5, -1.0): h[0, 3], (-1.5, 1.0): h[2, 0], (1.5, 1.0): h[2, 3]}.items():
        top = 5.0 - mujoco.mj_ray(m, d, np.array([0.999 * x, 0.999 * y, 5.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom)
        assert abs(top - z) < 2e-3, (x, y, top, z)


def run_in_mujoco_pressing(scenario):
    """Runs ``scenario`` in MuJoCo; its summary, the plant's end time and the largest normal
    force per pair of robot bodies touching each other."""
    from osid.mujoco.run import advance, session_with_mujoco

    s, plant = session_with_mujoco(scenario)
    pressed = {}

    def note(p):
        for c in p.self_contacts():
            pressed[c["bodies"]] = max(pressed.get(c["bodies"], 0.0), c["normal_force"])

    advance(s, plant, on_tick=note)
    return s.finish(), plant.time, pressed


def without_tasks(scenario, tasks, tmp_path):
    """A copy of ``scenario`` in ``tmp_path`` without the ``[[tasks]]`` entries named in
    ``tasks``, nor their ``[imitation] follow`` entries."""
    text = open(scenario).read().replace('"../', f'"{ROOT}/')
    blocks = text.split("[[tasks]]\n")
    kept = [b for b in blocks if not any(b.startswith(f'name = "{t}"') for t in tasks)]
    assert len(kept) == len(blocks) - len(tasks)
    text = "[[tasks]]\n".join(kept)
    for t in tasks:
        text = re.sub(r'\{ task = "%s", [^}]*\}(, )?' % t, "", text)
    out = tmp_path / os.path.basename(scenario)
    out.write_text(text)
    return str(out)


def test_the_02_05_retargeting_holds_in_mujoco_without_touching_itself(tmp_path):
    """The dynamic retargeting of 02_05 (scenarios/imitate_02_05.toml) in MuJoCo, MuJoCo's
    self-collision on: the 5 s run passes every check (no fall, both soles loaded on every
    tick, slip under 5 mm, joint limits, the CoM in the support), and no two links of the robot
    press on each other with more than 1 N. Without its self_collision task the arms press on
    the chest and on each other (7 pairs, up to 317 N, measured on 2026-12-24) and push a joint
    past its limit."""
    scenario = os.path.join(SC, "imitate_02_05.toml")
    res, end, pressed = run_in_mujoco_pressing(scenario)
    assert res["passed"] and end > 4.99, res["report"]
    assert not {k: f for k, f in pressed.items() if f > 1.0}, pressed

    res, end, pressed = run_in_mujoco_pressing(without_tasks(scenario, ["self_collision"], tmp_path))
    hard = {k: f for k, f in pressed.items() if f > 50.0}
    assert len(hard) >= 4 and max(hard.values()) > 200.0, pressed
    assert not {c["name"]: c for c in res["checks"]}["joint limits respected"]["passed"], res["report"]


def test_the_05_02_stance_holds_in_mujoco_with_the_arms_on_the_posture(tmp_path):
    """The right-foot stance of 05_02 (scenarios/imitate_05_02_stance.toml) in MuJoCo with the
    arms following q*(t) through the posture only (the two hand tasks removed): every check
    passes, and from 1.6 s to the end (2.9 s) the left foot carries nothing in MuJoCo. With the
    hand tasks following q*'s wrists the run diverges in MuJoCo (0.64 s, measured on
    2026-12-24; crates/imitation/README.md), not in the native simulator."""
    from osid.mujoco.run import advance, session_with_mujoco

    s, plant = session_with_mujoco(without_tasks(os.path.join(SC, "imitate_05_02_stance.toml"), ["right_hand", "left_hand"], tmp_path))
    left = plant.osid_model.frame_parent("l_sole")
    single = [0.0, 0.0]  # seconds from 1.6 s, the largest force on the left foot

    def note(p):
        if p.time >= 1.6:
            single[0] += 1e-3
            single[1] = max(single[1], sum(c["force"][2] for c in p.contacts() if c["joint"] == left))

    advance(s, plant, on_tick=note)
    res = s.finish()
    assert res["passed"], res["report"]
    assert single[0] > 2.8 and single[1] < 1.0, single


def test_self_contacts_are_the_robot_touching_itself():
    """``MujocoPlant.self_contacts``: none standing; a configuration with the arms folded into
    each other (found by a seeded search) has robot-robot contacts, overlapping."""
    s = osid.Session(os.path.join(SC, "reach.toml"), backend="external")
    plant = MujocoPlant(s.plant_spec(), s.q)
    assert plant.self_contacts() == []
    model = plant.osid_model
    rng = np.random.default_rng(3)
    lo, hi = np.array(model.lower_position_limit), np.array(model.upper_position_limit)
    found = None
    for _ in range(200):
        q = np.array(s.q)
        q[7:] = rng.uniform(lo[7:], hi[7:])
        plant.set_state(q, np.zeros(model.nv))
        found = plant.self_contacts()
        if found:
            break
    assert found, "no self-contact in 200 random configurations"
    names = {plant.model.body(b).name for b in range(1, plant.model.nbody)}
    for c in found:
        assert set(c["bodies"]) <= names and c["depth"] > -1e-9 and c["normal_force"] >= 0.0


def test_the_05_12_dance_holds_in_mujoco():
    """05_12's dance (scenarios/imitate_05_12.toml, 9.0–11.0 s of the clip, both feet down) in
    MuJoCo: every check passes and no two links press on each other with more than 1 N."""
    res, end, pressed = run_in_mujoco_pressing(os.path.join(SC, "imitate_05_12.toml"))
    assert res["passed"] and end > 2.99, res["report"]
    assert not {k: f for k, f in pressed.items() if f > 1.0}, pressed


def test_the_05_12_foot_slide_holds_in_mujoco():
    """The foot-sliding edit (scenarios/imitate_05_12_slide.toml, thesis (4.5)) in MuJoCo: every
    check passes (no fall, the right sole loaded on every tick and slipping under 5 mm, joint
    limits, the legs 5 mm apart or more), the left sole travels back more than 0.2 m, flat and
    within 6 mm of the floor, and MuJoCo puts no more than 5 N on it while it slides."""
    from osid.mujoco.run import advance, session_with_mujoco

    s, plant = session_with_mujoco(os.path.join(SC, "imitate_05_12_slide.toml"))
    m = plant.osid_model
    d = m.create_data()
    left = m.frame_parent("l_sole")
    path, force = [], [0.0]

    def note(p):
        if p.time >= 1.6:
            q, _ = p.state()
            osid.forward_kinematics(m, d, np.asarray(q))
            path.append(np.array(osid.frame_placement(m, d, "l_sole")))
            force[0] = max(force[0], sum(c["force"][2] for c in p.contacts() if c["joint"] == left))

    advance(s, plant, on_tick=note)
    res = s.finish()
    assert res["passed"] and plant.time > 3.99, res["report"]
    travel = np.linalg.norm(path[-1][:2, 3] - path[0][:2, 3])
    z = np.array([h[2, 3] for h in path])
    tilt = max(np.arccos(min(1.0, h[2, 2])) for h in path)
    assert travel > 0.2 and z.min() > -1e-3 and z.max() < 6e-3 and tilt < 0.01 and force[0] < 5.0, (travel, z.min(), z.max(), tilt, force)


def test_the_walking_clips_walk_in_mujoco():
    """06_03 and 08_07 through the pattern generator (scenarios/imitate_06_03_walk.toml,
    imitate_08_07_walk.toml: q*(t)'s base velocity per step as the walking commands, the upper
    body's posture on q*(t)) in MuJoCo: every check passes (no fall, at least 10 steps, stance
    slip, the ZMP in the support, the legs apart, a stop in double support), and no two links
    press on each other with more than 1 N (the self_collision task keeps the arms off the trunk
    and thighs; without it they touched with up to 113 N, measured 2026-12-25)."""
    for name, duration in (("imitate_06_03_walk.toml", 20.0), ("imitate_08_07_walk.toml", 16.0)):
        res, end, pressed = run_in_mujoco_pressing(os.path.join(SC, name))
        assert res["passed"] and end > duration - 0.01, res["report"]
        wk = res["walking"]
        assert wk["steps"] >= 10 and wk["stopped_at"] is not None, res["report"]
        assert not {k: f for k, f in pressed.items() if f > 1.0}, (name, pressed)


def test_the_05_04_stance_holds_in_mujoco_without_touching_itself():
    """05_04's right-foot stance after its turn (scenarios/imitate_05_04_stance.toml) in MuJoCo:
    every check passes, from 1.6 s to the end (2.4 s) the left foot carries nothing, and no two
    links press on each other with more than 1 N (the self_collision task keeps the folding arms
    apart; without it they met each other and the chest with up to 397 N, measured 2026-12-25)."""
    from osid.mujoco.run import advance, session_with_mujoco

    s, plant = session_with_mujoco(os.path.join(SC, "imitate_05_04_stance.toml"))
    left = plant.osid_model.frame_parent("l_sole")
    single, pressed = [0.0, 0.0], {}

    def note(p):
        for c in p.self_contacts():
            pressed[c["bodies"]] = max(pressed.get(c["bodies"], 0.0), c["normal_force"])
        if p.time >= 1.6:
            single[0] += 1e-3
            single[1] = max(single[1], sum(c["force"][2] for c in p.contacts() if c["joint"] == left))

    advance(s, plant, on_tick=note)
    res = s.finish()
    assert res["passed"] and plant.time > 3.99, res["report"]
    assert single[0] > 2.3 and single[1] < 1.0, single
    assert not {k: f for k, f in pressed.items() if f > 1.0}, pressed
