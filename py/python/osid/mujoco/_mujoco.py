"""The ``mujoco`` package, or an ImportError that names it and how to install it."""
from __future__ import annotations

#: The MuJoCo release the plant is written and tested against.
VERSION = "4.0.0"


def module():
    """``import mujoco``; a missing package raises ImportError naming ``mujoco`` and the extra."""
    try:
        import mujoco
    except ImportError as e:
        raise ImportError(
            f"the MuJoCo plant (osid.mujoco, backend=\"mujoco\") needs the `mujoco` package: "
            f"pip install 'osid[mujoco]' (or mujoco=={VERSION})") from e
    return mujoco
