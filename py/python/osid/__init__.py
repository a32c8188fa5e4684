"""osid: whole-body motion generation by hierarchical operational-space inverse dynamics.

Rigid-body dynamics (Pinocchio's conventions: q = [p, quat(x,y,z,w), joints], v = [v, ω] in the
base frame, spatial vectors linear first), the hierarchical QP solver (`osid.hqp`) and the
inverse-dynamics controller (`Controller`, `PlanarContact`, `PointContact`; tasks in `osid.tasks`),
closed-loop runs of scenario files (`Session`, `run_scenario`, `scenario_toml`; in MuJoCo with
`backend="mujoco"`, `osid.mujoco`, the extra `osid[mujoco]`) and the MCAP run-log reader and
figures (`osid.capture`, `osid.plot`). `python -m osid run SCENARIO [--backend mujoco]` and
`python -m osid engine-table` from the command line.
"""
from ._osid import (  # noqa: F401
    Contact,
    ControlResult,
    Controller,
    Data,
    Model,
    OsidError,
    PlanarContact,
    PointContact,
    Simulator,
    Walker,
    aba,
    apply_b,
    center_of_mass,
    center_of_mass_drift,
    centroidal_map,
    centroidal_momentum,
    compute_joint_jacobians,
    crba,
    difference,
    forward_kinematics,
    frame_classical_acceleration,
    frame_drift,
    frame_jacobian,
    frame_placement,
    frame_velocity,
    gravity,
    integrate,
    jacobian_center_of_mass,
    kinetic_energy,
    load_robot_data,
    mass_matrix_factor,
    neutral,
    nonlinear_effects,
    compute_all_terms,
    potential_energy,
    random_configuration,
    rnea,
    robot_data_entry,
    robot_data_names,
)
from . import hqp  # noqa: F401
from .session import Session, run_scenario, scenario_toml  # noqa: F401
from . import tasks  # noqa: F401

# Submodules with optional dependencies load on first use, so `import osid` then
# `osid.capture.Log(...)` works as the README writes it.
_LAZY = ("capture", "plot", "stability", "sweep", "mujoco", "engine_table")


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'osid' has no attribute {name!r}")


__all__ = [n for n in dir() if not n.startswith("_")]
