"""Task classes of the inverse-dynamics controller (osid-tasks).

Create a task, then push it on an ``osid.Controller``: ``ctrl.push(SE3(...), level=2)``.
A task object is a description; pushing moves the task into the controller, and the same
object cannot be pushed twice. Errors raise ``osid.OsidError``.
"""
from ._osid import tasks as _tasks

Task = _tasks.Task
SE3 = _tasks.SE3
Com = _tasks.Com
Posture = _tasks.Posture
Gaze = _tasks.Gaze
JointPositionLimits = _tasks.JointPositionLimits
JointVelocityLimits = _tasks.JointVelocityLimits
TorqueLimits = _tasks.TorqueLimits
Interpolation = _tasks.Interpolation
CapturePoint = _tasks.CapturePoint
ForceRegularization = _tasks.ForceRegularization
ForceRate = _tasks.ForceRate
Cop = _tasks.Cop
NormalForce = _tasks.NormalForce
TorqueRegularization = _tasks.TorqueRegularization

__all__ = [
    "Task",
    "SE3",
    "Com",
    "Posture",
    "Gaze",
    "JointPositionLimits",
    "JointVelocityLimits",
    "TorqueLimits",
    "Interpolation",
    "CapturePoint",
    "ForceRegularization",
    "ForceRate",
    "Cop",
    "NormalForce",
    "TorqueRegularization",
]
