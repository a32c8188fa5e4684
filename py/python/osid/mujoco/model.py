"""A scenario's plant as a MuJoCo model: the robot's URDF and the scene's objects converted to an
``MjSpec`` (``build_spec``), compiled with the contact and solver options of ``MujocoOptions``.

Robot (``robot_spec``): MuJoCo's URDF importer (bodies, inertias, collision primitives and
meshes, joint ranges; links on fixed joints are fused into their parent) plus a free joint on the
root link, a torque actuator (``motor``, gear 1, unclamped) per revolute joint and, when the
scenario sets one, the rotor armature. Mesh file names (``package://`` or relative) are resolved
against the package directories and the URDF's directory before import.

Collision (``COLLIDE_*`` bits): robot geoms collide with the scene and with each other, scene
objects not with each other. MuJoCo already skips parent–child pairs; ``exclude_self_pairs`` also
excludes the links up to three joints apart (``MujocoOptions.self_collision_hops``: the links
on either side of hrp2c's three-axis hips and shoulders and two-axis neck, chest and wrists,
whose boxes do not model a joint housing's clearance) and the pairs whose geoms touch at the reference configurations, so that
self-collision is the collision of links that move into each other (a foot on the other leg, a
hand on the thigh).

Scene (``add_scene``): osid-sim's parsed objects (``Session.plant_spec()["scene"]``): planes
(any normal and offset), boxes, spheres, convex meshes and heightfields, each with its friction
(the scene geom has priority, so its friction is the contact's, as in osid-sim where the robot's
geoms carry none). A triangle mesh cannot be represented: MuJoCo collides with a mesh's convex
hull, which is another object for a non-convex mesh; it raises ``osid.OsidError`` naming it.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np

from .._osid import OsidError
from . import _mujoco

if TYPE_CHECKING:
    import mujoco

mujoco = _mujoco.module()

#: contype / conaffinity bits: (robot, robot) and (robot, scene) pairs collide, (scene, scene) not.
COLLIDE_ROBOT = 1
COLLIDE_SCENE = 2


@dataclass
class MujocoOptions:
    """The MuJoCo side of the plant. Contact softness: ``solref = (timeconst, dampratio)`` and
    ``solimp`` as MuJoCo's ``geom`` attributes (MuJoCo's defaults are (0.02, 1) and
    (0.9, 0.95, 0.001, 0.5, 2)); ``timestep`` defaults to the scenario's dt / substeps; the
    others are MuJoCo's ``option`` fields."""

    solref: Sequence[float] = (0.005, 1.0)
    solimp: Sequence[float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    #: Frictional over normal constraint impedance: 10 makes MuJoCo's soft friction creep less
    #: (feet and hands held by friction: the armchair's feet slid 3.7 mm with 1, 0.4 mm with 10;
    #: the ladder's climb got from step 29 to 47 of 58).
    impratio: float = 10.0
    iterations: int = 100
    tolerance: float = 1e-10
    noslip_iterations: int = 0
    timestep: float | None = None
    self_collision: bool = True
    #: Body pairs this many joints apart or closer do not collide (1: MuJoCo's parent–child rule).
    self_collision_hops: int = 3


def _resolve_mesh(uri: str, urdf_dir: str, package_dirs: Sequence[str]) -> str:
    """The file of a mesh URI, by osid-rbd's rule (crates/rbd/src/urdf.rs): ``package://pkg/rel``
    as ``root/pkg/rel`` or, for a root that is the package, ``root/rel``; ``file://`` and
    relative paths against the URDF's directory."""
    if uri.startswith("package://"):
        pkg, _, rel = uri[len("package://"):].partition("/")
        for root in package_dirs:
            for cand in (os.path.join(root, pkg, rel), os.path.join(root, rel) if os.path.basename(os.path.normpath(root)) == pkg else None):
                if cand and os.path.exists(cand):
                    return os.path.abspath(cand)
        raise OsidError(f"MuJoCo plant: mesh `{uri}` not found in the package directories {list(package_dirs)}")
    path = uri[len("file://"):] if uri.startswith("file://") else uri
    return path if os.path.isabs(path) else os.path.abspath(os.path.join(urdf_dir, path))


def _resolve_mesh_paths(text: str, urdf_dir: str, package_dirs: Sequence[str]) -> str:
    """The URDF text with every mesh ``filename`` an absolute path (``_resolve_mesh``)."""
    return re.sub(r'filename="([^"]*)"', lambda m: f'filename="{_resolve_mesh(m.group(1), urdf_dir, package_dirs)}"', text)


def robot_spec(urdf: str, package_dirs: Sequence[str] = (), armature: float = 0.0) -> "mujoco.MjSpec":
    """The robot of ``urdf`` as an MjSpec: free joint on the root link, a motor per hinge."""
    with open(urdf) as f:
        text = f.read()
    urdf_dir = os.path.dirname(os.path.abspath(urdf))
    dirs = list(package_dirs) or [os.path.dirname(urdf_dir)]
    spec = mujoco.MjSpec.from_string(_resolve_mesh_paths(text, urdf_dir, dirs))
    spec.strippath = False
    root = spec.worldbody.first_body()
    root.add_freejoint()
    for j in spec.joints:
        if j.type == mujoco.mjtJoint.mjJNT_FREE:
            continue
        if armature > 0.0:
            j.armature = armature
        a = spec.add_actuator()
        a.name = j.name
        a.target = j.name
        a.trntype = mujoco.mjtTrn.mjTRN_JOINT
        a.gainprm[0] = 1.0
        a.ctrllimited = 0
    for g in spec.geoms:
        g.contype = COLLIDE_ROBOT
        g.conaffinity = COLLIDE_ROBOT
    return spec


def _quat_wxyz(rotation: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(rotation, dtype=float).reshape(9))
    return q


def _z_to(normal: np.ndarray) -> np.ndarray:
    """A quaternion (w, x, y, z) turning +z onto ``normal``."""
    q = np.zeros(4)
    mujoco.mju_quatZ2Vec(q, np.asarray(normal, dtype=float))
    return q


def _scene_geom(spec, o: dict, opts: MujocoOptions):
    g = spec.worldbody.add_geom()
    g.name = f"scene/{o['name']}"
    g.contype = COLLIDE_SCENE
    g.conaffinity = COLLIDE_ROBOT
    g.priority = 1
    g.condim = 3
    g.friction = [o["friction"], 0.0, 0.0]
    g.solref = list(opts.solref)
    g.solimp = list(opts.solimp)
    g.pos = np.asarray(o["position"], dtype=float)
    g.quat = _quat_wxyz(o["rotation"])
    return g


def add_scene(spec: "mujoco.MjSpec", scene: dict, opts: MujocoOptions) -> None:
    """The scene's objects as world geoms (see the module doc); a triangle mesh raises."""
    for o in scene["objects"]:
        kind = o["type"]
        if kind == "trimesh":
            raise OsidError(
                f"MuJoCo plant: scene object `{o['name']}` (trimesh) cannot be represented: MuJoCo collides "
                "with a mesh's convex hull; use a convex mesh or boxes")
        if kind not in ("plane", "box", "sphere", "convex", "heightfield"):
            raise OsidError(f"MuJoCo plant: scene object `{o['name']}` of type `{kind}` cannot be represented")
        g = _scene_geom(spec, o, opts)
        if kind == "plane":
            n = np.asarray(o["normal"], dtype=float)
            g.type = mujoco.mjtGeom.mjGEOM_PLANE
            g.size = [0.0, 0.0, 1.0]
            g.pos = n * o["offset"]
            g.quat = _z_to(n)
        elif kind == "box":
            g.type = mujoco.mjtGeom.mjGEOM_BOX
            g.size = 0.5 * np.asarray(o["size"], dtype=float)
        elif kind == "sphere":
            g.type = mujoco.mjtGeom.mjGEOM_SPHERE
            g.size = [o["radius"], 0.0, 0.0]
        elif kind == "convex":
            m = spec.add_mesh()
            m.name = f"scene/{o['name']}"
            m.uservert = np.asarray(o["vertices"], dtype=float).reshape(-1).tolist()
            g.type = mujoco.mjtGeom.mjGEOM_MESH
            g.meshname = m.name
        else:
            _heightfield(spec, g, o)


def _heightfield(spec, g, o: dict) -> None:
    """A heightfield ``heights[iy][ix]`` (rows along +y) over ``size`` centred on the pose."""
    h = np.asarray(o["heights"], dtype=float)
    lo, hi = float(h.min()), float(h.max())
    span = max(hi - lo, 1e-9)
    f = spec.add_hfield()
    f.name = f"scene/{o['name']}"
    f.nrow, f.ncol = h.shape
    f.size = [0.5 * o["size"][0], 0.5 * o["size"][1], span, 1e-3]
    f.userdata = ((h - lo) / span).reshape(-1).tolist()
    g.type = mujoco.mjtGeom.mjGEOM_HFIELD
    g.hfieldname = f.name
    g.pos = np.asarray(o["position"], dtype=float) + np.array([0.0, 0.0, lo])


def set_options(spec: "mujoco.MjSpec", dt: float, opts: MujocoOptions) -> None:
    o = spec.option
    o.timestep = opts.timestep or dt
    o.integrator = {
        "euler": mujoco.mjtIntegrator.mjINT_EULER,
        "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
        "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        "rk4": mujoco.mjtIntegrator.mjINT_RK4,
    }[opts.integrator]
    o.cone = mujoco.mjtCone.mjCONE_ELLIPTIC if opts.cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
    o.impratio = opts.impratio
    o.iterations = opts.iterations
    o.tolerance = opts.tolerance
    o.noslip_iterations = opts.noslip_iterations
    o.gravity = [0.0, 0.0, -9.81]


def _near_in_tree(model, hops: int) -> set:
    """Body pairs (names, sorted) at most ``hops`` joints apart along the tree: a link and its
    ancestors up to ``hops`` levels."""
    pairs = set()
    for b in range(1, model.nbody):
        a = b
        for _ in range(hops):
            a = model.body_parentid[a]
            if a == 0:
                break
            pairs.add(tuple(sorted((model.body(a).name, model.body(b).name))))
    return pairs


def _touching(model, configurations: Sequence[np.ndarray], to_mujoco_qpos) -> set:
    """Robot body pairs (names, sorted) whose geoms touch at any of ``configurations``."""
    data = mujoco.MjData(model)
    pairs = set()
    for q in configurations:
        data.qpos[:] = to_mujoco_qpos(model, q)
        mujoco.mj_forward(model, data)
        for c in data.contact[: data.ncon]:
            b1, b2 = model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]
            if b1 and b2:
                pairs.add(tuple(sorted((model.body(b1).name, model.body(b2).name))))
    return pairs


def exclude_self_pairs(spec: "mujoco.MjSpec", configurations: Sequence[np.ndarray], to_mujoco_qpos: Callable[[np.ndarray], np.ndarray], hops: int) -> list:
    """Excludes from self-collision the body pairs at most ``hops`` joints apart (the links on
    either side of a multi-axis hip, shoulder, neck or wrist: hrp2c's boxes there are 5 to 25 mm
    apart at q = 0 and touch as the joint turns, e.g. the pelvis's seat block and a thigh in a
    reach) and the pairs whose geoms touch at any of the
    ``configurations`` (osid q, converted by ``to_mujoco_qpos``); returns the pairs' names."""
    model = spec.compile()
    pairs = _near_in_tree(model, hops) | _touching(model, configurations, to_mujoco_qpos)
    for a, b in sorted(pairs):
        e = spec.add_exclude()
        e.bodyname1, e.bodyname2 = a, b
    return sorted(pairs)


def build_spec(plant: dict, opts: MujocoOptions) -> "mujoco.MjSpec":
    """The MjSpec of a scenario's plant (``Session.plant_spec()``), before the self-collision
    exclusions (``exclude_overlaps``) and compilation."""
    if not plant["free_flyer"]:
        raise OsidError("MuJoCo plant: the robot needs a free flyer ([robot] free_flyer = true)")
    spec = robot_spec(plant["urdf"], plant["package_dirs"], plant["armature"])
    if not opts.self_collision:
        for g in spec.geoms:
            g.conaffinity = 0
    for g in spec.geoms:
        g.solref = list(opts.solref)
        g.solimp = list(opts.solimp)
    add_scene(spec, plant["scene"], opts)
    set_options(spec, plant["dt"] / plant["substeps"], opts)
    return spec
