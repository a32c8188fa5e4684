"""Task classes of the inverse-dynamics controller (osid-tasks).

One class per task type, each ``Class(name, **fields)`` with the fields of the scenario files'
``[[tasks]]`` tables (the same names, defaults and errors; ``None`` means the default)::

    ctrl.push(tasks.Com("com", position=[0.02, 0.0, 0.8], kp=25.0), level=1)
    ctrl.push(tasks.Se3("hand", frame="r_gripper", offset=[0.1, 0.0, 0.0], duration=2.0), level=2, q=q)

A target left out (or an ``offset``, a ``duration``) is relative to the state the task starts
from: push it with ``q=`` (and ``t=``). A task object is a description; pushing moves the task
into the controller, and the same object cannot be pushed twice. Errors raise
``osid.OsidError``. ``Task.from_toml(text)`` reads a scenario table; ``task.to_toml()`` writes one.
"""
from ._osid import tasks as _tasks

Task = _tasks.Task
TASK_TYPES = tuple(_tasks.TASK_TYPES)


def _class_name(type_name: str) -> str:
    return "".join(part.capitalize() for part in type_name.split("_"))


def _task_class(type_name: str) -> type:
    def __new__(cls, name, **fields):
        return Task.__new__(cls, type_name, name, **fields)

    doc = f"A ``{type_name}`` task: ``{_class_name(type_name)}(name, **fields)`` (see ``osid.tasks``)."
    return type(_class_name(type_name), (Task,), {"__new__": __new__, "__doc__": doc, "__module__": __name__})


for _t in TASK_TYPES:
    globals()[_class_name(_t)] = _task_class(_t)

__all__ = ["Task", "TASK_TYPES"] + [_class_name(t) for t in TASK_TYPES]
