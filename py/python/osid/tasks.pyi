"""Type stubs of osid.tasks (the task classes of osid.Controller).

The fields are those of a scenario file's [[tasks]] table (see osid_tasks::TaskSpec); None means
the default. A target left out, an offset or a duration is relative to the start state: push the
task with q= (and t=).
"""
from typing import Any, Mapping, Optional, Sequence, Union

import numpy.typing as npt

ArrayLike = npt.ArrayLike
Gain = Union[float, ArrayLike]

TASK_TYPES: tuple[str, ...]

class Task:
    """A task description: Task(type, name, **fields)."""
    def __init__(self, type: str, name: str, **fields: Any) -> None: ...
    @staticmethod
    def from_toml(text: str) -> "Task": ...
    def to_toml(self) -> str: ...
    def fields(self) -> dict[str, Any]: ...
    def with_fields(self, **fields: Any) -> "Task": ...
    @property
    def name(self) -> str: ...
    @property
    def type(self) -> str: ...
    @property
    def pushed(self) -> bool: ...

class Se3(Task):
    """SE(3) placement of `frame`; mask: any of x y z rx ry rz; kv defaults to 2*sqrt(kp)."""
    def __init__(self, name: str, *, frame: str, position: Optional[ArrayLike] = None, offset: Optional[ArrayLike] = None,
                 rpy: Optional[ArrayLike] = None, rotation: Optional[ArrayLike] = None, mask: Optional[Sequence[str]] = None,
                 local: bool = False, kp: float = 10.0, kv: Optional[float] = None, duration: Optional[float] = None) -> None: ...

class Com(Task):
    """Centre of mass; mask: any of x y z."""
    def __init__(self, name: str, *, position: Optional[ArrayLike] = None, offset: Optional[ArrayLike] = None,
                 mask: Optional[Sequence[str]] = None, kp: float = 20.0, kv: Optional[float] = None) -> None: ...

class AngularMomentum(Task):
    """Centroidal angular momentum towards target (world, kg m^2/s): dL* = -kp (L - target)."""
    def __init__(self, name: str, *, target: ArrayLike = ..., mask: Optional[Sequence[str]] = None, kp: float = 10.0) -> None: ...

class Posture(Task):
    """Actuated joints (names or PREFIX_*; None = all) towards target (a vector, or {joint: angle})."""
    def __init__(self, name: str, *, joints: Optional[Sequence[str]] = None, target: Union[ArrayLike, Mapping[str, float], None] = None,
                 kp: Gain = 10.0, kv: Optional[Gain] = None) -> None: ...

class Gaze(Task):
    """Camera `frame` looks at `point` (or keeps `follow` at the image centre)."""
    def __init__(self, name: str, *, frame: str, point: Optional[ArrayLike] = None, follow: Optional[str] = None,
                 image_target: Optional[ArrayLike] = None, kp: float = 10.0, kv: Optional[float] = None,
                 duration: Optional[float] = None) -> None: ...

class Interpolation(Task):
    """Frame origin reaches position (or start + offset) `duration` s after the start (thesis (3.65))."""
    def __init__(self, name: str, *, frame: str, duration: float, position: Optional[ArrayLike] = None,
                 offset: Optional[ArrayLike] = None, target_velocity: Optional[ArrayLike] = None, threshold: float = 0.02) -> None: ...

class CapturePoint(Task):
    """Capture point (thesis (3.66)-(3.68)) in the box [lo, hi] or the convex polygon `vertices`
    (counter-clockwise); point="com" bounds the CoM's ground projection instead."""
    def __init__(self, name: str, *, lo: Optional[ArrayLike] = None, hi: Optional[ArrayLike] = None,
                 vertices: Optional[ArrayLike] = None, preview: Optional[float] = None, gravity: float = 9.81,
                 point: str = "capture_point") -> None: ...

class JointPositionLimits(Task):
    def __init__(self, name: str, *, margin: float = 0.0, preview: Optional[float] = None, damping_ratio: float = 1.0) -> None: ...

class JointVelocityLimits(Task):
    def __init__(self, name: str, *, horizon: Optional[float] = None, scale: float = 1.0) -> None: ...

class TorqueLimits(Task):
    def __init__(self, name: str, *, scale: float = 1.0) -> None: ...

class TorqueRegularization(Task):
    def __init__(self, name: str, *, reference: Optional[ArrayLike] = None) -> None: ...

class ForceRegularization(Task):
    def __init__(self, name: str, *, contacts: Sequence[str] = ...) -> None: ...

class ForceRate(Task):
    def __init__(self, name: str, *, max_rate: float, contacts: Sequence[str] = ...) -> None: ...

class Cop(Task):
    def __init__(self, name: str, *, contact: str, target: ArrayLike) -> None: ...

class NormalForce(Task):
    def __init__(self, name: str, *, contact: str, target: float) -> None: ...

class SelfCollision(Task):
    """The robot's collision shapes kept ``min_distance`` apart (pairs more than ``hops`` joints
    apart, not touching at the start; at most ``max_rows`` closest points bounded per tick)."""
    def __init__(self, name: str, *, min_distance: float = 0.01, influence: float = 0.1, kp: float = 400.0,
                 damping_ratio: float = 1.0, hops: int = 3, max_rows: int = 48) -> None: ...

__all__: list[str]
