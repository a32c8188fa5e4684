"""Type stubs of osid.tasks (the task classes of osid.Controller)."""
from typing import Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike

class Task:
    """Base class of the task handles; push one on a Controller (once)."""
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def pushed(self) -> bool: ...

class SE3(Task):
    """SE(3) placement of a frame toward a 4x4 homogeneous target (world); kv defaults to 2*sqrt(kp);
    mask selects [x, y, z, rx, ry, rz]; local=True expresses rows and mask in the frame's axes."""
    def __init__(self, name: str, frame: str, target: ArrayLike, kp: float, kv: Optional[float] = None,
                 mask: Optional[Sequence[bool]] = None, local: bool = False) -> None: ...

class Com(Task):
    """Centre of mass toward target (3,); mask selects x, y, z."""
    def __init__(self, name: str, target: ArrayLike, kp: float, kv: Optional[float] = None,
                 mask: Optional[Sequence[bool]] = None) -> None: ...

class Posture(Task):
    """Joint posture; joints=None means every actuated joint. target and kp are required;
    kp / kv are scalars or one value per joint."""
    def __init__(self, name: str, joints: Optional[Sequence[str]] = None, target: Optional[ArrayLike] = None,
                 kp: Union[float, ArrayLike, None] = None, kv: Union[float, ArrayLike, None] = None) -> None: ...

class Gaze(Task):
    """Bring a world point to image_target (normalized, default (0, 0)) of a pinhole camera frame."""
    def __init__(self, name: str, camera_frame: str, point: ArrayLike, kp: float, kv: Optional[float] = None,
                 image_target: Optional[ArrayLike] = None) -> None: ...

class JointPositionLimits(Task):
    """URDF position limits (inequality); preview horizon in s (None = 10 dt); the preview brakes
    towards the limits shrunk by margin (the one-period bound stays at the URDF limits);
    damping_ratio of the braking bound (1 = critically damped, 1/sqrt(2) = thesis (3.58))."""
    def __init__(self, name: str, preview: Optional[float] = None, margin: float = 0.0,
                 damping_ratio: float = 1.0) -> None: ...

class JointVelocityLimits(Task):
    """URDF velocity limits times scale (inequality), reached over horizon s (None = 5 dt)."""
    def __init__(self, name: str, horizon: Optional[float] = None, scale: float = 1.0) -> None: ...

class TorqueLimits(Task):
    """|tau| <= scale * URDF effort limit (inequality)."""
    def __init__(self, name: str, scale: float = 1.0) -> None: ...

class Interpolation(Task):
    """Reach target (3,) with target_vel (default 0) at time t_final (frame origin, world)."""
    def __init__(self, name: str, frame: str, target: ArrayLike, t_final: float,
                 target_vel: Optional[ArrayLike] = None, threshold: float = 0.02) -> None: ...

class CapturePoint(Task):
    """Capture point kept in the box [lo, hi] (world x-y); its reported error is the capture point."""
    def __init__(self, name: str, lo: ArrayLike, hi: ArrayLike, preview: Optional[float] = None,
                 gravity: float = 9.81) -> None: ...
    @staticmethod
    def polygon(name: str, vertices: ArrayLike, preview: Optional[float] = None,
                gravity: float = 9.81) -> "CapturePoint":
        """Convex polygon support region, counter-clockwise vertices (n, 2), n >= 3."""
        ...

class ForceRegularization(Task):
    """Contact forces f = 0 in least squares, on the named contacts (None = all)."""
    def __init__(self, name: str, contacts: Optional[Sequence[str]] = None) -> None: ...

class ForceRate(Task):
    """Each contact's resultant force within max_rate * dt (N/s) of the previous tick's, per axis
    of the contact frame (normal, tangents); a contact new in the set starts from 0. On the named
    contacts (None = all). Raises ValueError unless max_rate is finite and > 0."""
    def __init__(self, name: str, max_rate: float, contacts: Optional[Sequence[str]] = None) -> None: ...

class Cop(Task):
    """Centre of pressure of a planar contact at the world point target (3,)."""
    def __init__(self, name: str, contact: str, target: ArrayLike) -> None: ...

class NormalForce(Task):
    """Total normal force of a contact equal to target (N)."""
    def __init__(self, name: str, contact: str, target: float) -> None: ...

class TorqueRegularization(Task):
    """tau = reference in least squares (None = zero)."""
    def __init__(self, name: str, reference: Optional[ArrayLike] = None) -> None: ...

__all__: list[str]
