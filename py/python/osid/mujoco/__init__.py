"""MuJoCo as a plant of osid's sessions (the optional extra ``osid[mujoco]``, ``mujoco==4.0.0``).

``osid.run_scenario(path, backend="mujoco")`` runs any scenario file in MuJoCo with its timeline,
checks and MCAP log; ``python -m osid run SCENARIO --backend mujoco`` does it from the command
line. The pieces: ``model`` (URDF + scene → ``MjSpec``), ``plant`` (stepping, state and contacts
in osid's conventions), ``run`` (the closed loop through the session's external plant).

Importing this package without ``mujoco`` installed raises ImportError naming it.
"""
from . import _mujoco

_mujoco.module()

from .model import MujocoOptions, build_spec  # noqa: E402
from .plant import JointMap, MujocoPlant  # noqa: E402
from .run import advance, run, run_to_end, session_with_mujoco  # noqa: E402

__all__ = ["MujocoOptions", "MujocoPlant", "JointMap", "build_spec", "run", "run_to_end", "advance", "session_with_mujoco"]
