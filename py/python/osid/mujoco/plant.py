"""A scenario's plant stepped by MuJoCo, in osid's conventions.

State (``state``, ``set_state``): osid's ``q = [p, quat(x, y, z, w), joints]`` and ``v = [v, ω]``
of the base in the base frame (Pinocchio's), against MuJoCo's free joint ``qpos = [p, quat(w, x,
y, z)]`` and ``qvel = [ṗ, ω]`` with ṗ in the world frame and ω in the body frame: the linear part
turns by the base rotation R (``ṗ = R v``), the angular part is the same vector. Revolute joints
are matched by name (the two tools order them differently in general).

Contacts (``contacts``): each MuJoCo contact as the session's sensed contacts, one per robot body
it acts on: the body's osid joint, the world point, the normal from the environment to the robot
and the force on the robot (world, N), from ``mj_contactForce`` in the contact frame (whose
normal points from geom1 to geom2; the force is geom1's push on geom2), and the gap (MuJoCo's
signed distance ``dist``, negative in penetration). A self-collision gives two, opposite.

Pushes (``set_external_forces``): each force of ``Session.external_forces`` (world force at a point
fixed in an osid joint's body frame, which is the URDF link's frame, as MuJoCo's body frame) goes
into ``data.xfrc_applied`` of the MuJoCo body of that joint as the force and its moment
``(p − c) × F`` about the body's centre of mass ``c`` (``xipos``, where MuJoCo applies it),
recomputed before every MuJoCo step from the current pose.

Model errors: ``plant["mass_scale"]`` and ``plant["inertia_scale"]`` (``[sim]`` of the scenario)
scale each compiled body's mass and principal inertia (about its centre of mass), as osid-sim
scales its plant's links.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .._osid import Model, OsidError, neutral
from . import _mujoco
from .model import MujocoOptions, build_spec, exclude_self_pairs

mujoco = _mujoco.module()


def _rotation_xyzw(quat: np.ndarray) -> np.ndarray:
    """The rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quat / np.linalg.norm(quat)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


class JointMap:
    """Where each osid coordinate lives in MuJoCo's qpos / qvel / ctrl (by joint name)."""

    def __init__(self, osid_model: Model, m) -> None:
        names, idx_q, idx_v = osid_model.names, osid_model.idx_q, osid_model.idx_v
        self.nq, self.nv = osid_model.nq, osid_model.nv
        self.nq_mj, self.nv_mj = m.nq, m.nv
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
        if len(free) != 1 or m.jnt_qposadr[free[0]] != 0:
            raise OsidError("MuJoCo plant: expected one free joint, the root's")
        qo, vo, qm, vm = [], [], [], []
        for j in range(2, osid_model.njoints):
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, names[j])
            if jid < 0:
                raise OsidError(f"MuJoCo plant: joint `{names[j]}` missing from the MuJoCo model")
            qo.append(idx_q[j]), vo.append(idx_v[j]), qm.append(m.jnt_qposadr[jid]), vm.append(m.jnt_dofadr[jid])
        self.q_osid, self.v_osid = np.array(qo), np.array(vo)
        self.q_mj, self.v_mj = np.array(qm), np.array(vm)
        # ctrl[k] drives the joint its actuator targets: tau index = idx_v - 6.
        v_of_dof = dict(zip(vm, vo))
        self.ctrl_tau = np.array([v_of_dof[m.jnt_dofadr[m.actuator_trnid[k, 0]]] - 6 for k in range(m.nu)])

    def qpos(self, q: np.ndarray) -> np.ndarray:
        out = np.zeros(self.nq_mj)
        out[:3] = q[:3]
        out[3], out[4:7] = q[6], q[3:6]
        out[self.q_mj] = q[self.q_osid]
        return out

    def q(self, qpos: np.ndarray) -> np.ndarray:
        q = np.zeros(self.nq)
        q[:3] = qpos[:3]
        q[3:6], q[6] = qpos[4:7], qpos[3]
        q[self.q_osid] = qpos[self.q_mj]
        return q

    def qvel(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        out = np.zeros(self.nv_mj)
        out[:3] = _rotation_xyzw(q[3:7]) @ v[:3]
        out[3:6] = v[3:6]
        out[self.v_mj] = v[self.v_osid]
        return out

    def v(self, q: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        v = np.zeros(self.nv)
        v[:3] = _rotation_xyzw(q[3:7]).T @ qvel[:3]
        v[3:6] = qvel[3:6]
        v[self.v_osid] = qvel[self.v_mj]
        return v


def _scale_inertias(m, mass_scale: float, inertia_scale: float) -> None:
    """The plant's model errors on a compiled model: every robot body's mass and principal
    inertia (the world body has none)."""
    if mass_scale != 1.0 or inertia_scale != 1.0:
        m.body_mass[1:] *= mass_scale
        m.body_inertia[1:] *= inertia_scale
        mujoco.mj_setConst(m, mujoco.MjData(m))  # subtree masses, the solver's inverse weights


class MujocoPlant:
    """MuJoCo stepping a scenario's plant (``Session.plant_spec()``) from ``q0`` at rest.

    ``step(tau)`` holds the actuated torques (osid order) for one control period (``substeps``
    MuJoCo steps); ``state()`` and ``contacts()`` read back in osid's conventions."""

    def __init__(self, plant: dict, q0: np.ndarray, options: MujocoOptions | None = None,
                 reference: Sequence[np.ndarray] = ()) -> None:
        self.options = options or MujocoOptions()
        self.osid_model = Model.from_urdf(plant["urdf"], free_flyer=True, package_dirs=plant["package_dirs"] or None)
        spec = build_spec(plant, self.options)
        self.map = JointMap(self.osid_model, spec.compile())
        self.excluded: list = []
        if self.options.self_collision:
            refs = [np.asarray(q0, dtype=float), neutral(self.osid_model), *reference]
            self.excluded = exclude_self_pairs(spec, refs, lambda m, q: self.map.qpos(q), self.options.self_collision_hops)
        self.model = spec.compile()
        _scale_inertias(self.model, plant.get("mass_scale", 1.0), plant.get("inertia_scale", 1.0))
        self.data = mujoco.MjData(self.model)
        self.substeps = max(1, round(plant["dt"] / self.model.opt.timestep))
        self._body_joint = self._body_joints()
        self._forces: list[tuple[int, np.ndarray, np.ndarray]] = []
        self.set_state(q0, np.zeros(self.osid_model.nv))

    def _body_joints(self) -> np.ndarray:
        """osid joint index of each MuJoCo body (−1 for the world)."""
        frames = self.osid_model.frame_names
        out = np.full(self.model.nbody, -1)
        for b in range(1, self.model.nbody):
            name = self.model.body(b).name
            if name not in frames:
                raise OsidError(f"MuJoCo plant: body `{name}` is no frame of the osid model")
            out[b] = self.osid_model.frame_parent(name)
        return out

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        self.data.qpos[:] = self.map.qpos(np.asarray(q, dtype=float))
        self.data.qvel[:] = self.map.qvel(np.asarray(q, dtype=float), np.asarray(v, dtype=float))
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        q = self.map.q(self.data.qpos)
        return q, self.map.v(q, self.data.qvel)

    def set_external_forces(self, forces: Sequence[dict]) -> None:
        """Holds ``forces`` (``Session.external_forces``: ``joint``, ``point`` in the body frame,
        ``force`` in the world) from the next ``step`` on, replacing the previous ones."""
        held = []
        for f in forces:
            bodies = np.flatnonzero(self._body_joint == int(f["joint"]))
            if len(bodies) == 0:
                raise OsidError(f"MuJoCo plant: no MuJoCo body for osid joint {f['joint']}")
            point, force = np.asarray(f["point"], dtype=float), np.asarray(f["force"], dtype=float)
            if point.shape != (3,) or force.shape != (3,) or not np.all(np.isfinite(np.r_[point, force])):
                raise OsidError("MuJoCo plant: an external force needs finite 3-vectors `point` and `force`")
            held.append((int(bodies[0]), point, force))
        self._forces = held
        if not held:
            self.data.xfrc_applied[:] = 0.0

    def _apply_forces(self) -> None:
        """``xfrc_applied`` of the held forces at the current pose (see the module doc)."""
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        d.xfrc_applied[:] = 0.0
        for b, point, force in self._forces:
            p = d.xpos[b] + d.xmat[b].reshape(3, 3) @ point
            d.xfrc_applied[b, :3] += force
            d.xfrc_applied[b, 3:] += np.cross(p - d.xipos[b], force)

    def step(self, tau: np.ndarray) -> None:
        self.data.ctrl[:] = np.asarray(tau)[self.map.ctrl_tau]
        for _ in range(self.substeps):
            if self._forces:
                self._apply_forces()
            mujoco.mj_step(self.model, self.data)
        if not np.all(np.isfinite(self.data.qpos)):
            raise OsidError(f"MuJoCo plant: the state diverged at t = {self.time:.3f} s")

    def contacts(self) -> list[dict]:
        """The sensed contacts (see the module doc), as dicts for ``Session.push_contacts``."""
        m, d = self.model, self.data
        out = []
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            if c.efc_address < 0:
                continue
            mujoco.mj_contactForce(m, d, i, f6)
            frame = c.frame.reshape(3, 3)
            force = frame.T @ f6[:3]
            n = frame[0]
            point = c.pos.copy()
            for geom, sign in ((c.geom2, 1.0), (c.geom1, -1.0)):
                j = self._body_joint[m.geom_bodyid[geom]]
                if j >= 0:
                    out.append({"joint": int(j), "point": point, "normal": sign * n, "force": sign * force, "gap": float(c.dist)})
        return out

    def self_contacts(self) -> list[dict]:
        """The robot's contacts with itself now (both geoms on robot bodies): ``bodies`` (the
        two MuJoCo body names), ``normal_force`` (N, ≥ 0) and ``depth`` (m, > 0 when the geoms
        overlap). Empty when ``MujocoOptions.self_collision`` is off."""
        m, d = self.model, self.data
        out = []
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            if b1 == 0 or b2 == 0:
                continue
            force = 0.0
            if c.efc_address >= 0:
                mujoco.mj_contactForce(m, d, i, f6)
                force = float(f6[0])
            out.append({"bodies": (m.body(b1).name, m.body(b2).name), "normal_force": force, "depth": float(-c.dist)})
        return out
