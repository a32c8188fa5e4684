"""Motion imitation (thesis §4.2), from osid-imitation: the geometric retargeting (4.1)–(4.2)
of a recording onto hrp2c, with the calibration (4.4) scaled by the legs.

A recording is a BVH file (read in the CMU convention) or a C3D file (by its ``.c3d``
extension): its markers become nodes, ``nodes`` a dict node → list of markers (the node is
their mean, e.g. ``{"LeftLeg": ["LKNE", "LKNM"]}``), ``None`` for one node per marker named
after it; ``up`` the file's vertical axis (``"z"`` or ``"y"``); a marker's gap of at most
``max_gap`` seconds is filled (linearly, held at the ends), a longer one raises. The calibration
links need the CMU node names (``Hips``, ``LeftUpLeg``, ``LeftLeg``, ``LeftFoot``,
``LeftToeBase``, ``LeftForeArm``, ``LeftHand``, ``LeftArm``, ``Spine``, ``Spine1``, ``Neck`` and
the ``Right`` ones).

* ``retarget(model, path, first=1, end=None, stride=4, sole="r_sole", calibration_frame=1,
  nodes=None, up="z", max_gap=0.25)``:
  recording frames ``first..end`` every ``stride`` (a relative ``path`` is looked up in
  ``mocap_dir()``), each solved from the previous one within the joint bounds. Returns
  ``{"frames", "times", "q", "bodies", "steps", "scale"}``: ``q`` one configuration per frame
  (``[p, quat(x, y, z, w), joints]``), ``bodies`` per link ``{"node", "frame",
  "position_rms", "position_max", "angle_rms", "angle_max"}`` in m and rad (``None`` where the
  link has no such target).
* ``nodes(path, nodes=None, up="z", max_gap=0.25)``: every node's world positions (z up, m):
  ``{"names", "times", "positions"}`` (``positions`` frames × nodes × 3).
* ``steps(path, nodes=None, up="z", max_gap=0.25)``: the step detection (4.6) of a recording (the synthetic first frame of the
  CMU files skipped; each foot its ankle and toe): ``{"left": [...], "right": [...]}``, each
  phase ``{"stepping", "start", "end", "position"}`` (s; ``position`` the ankle's mean over the
  phase, world axes z up, m: a footprint for a ground phase).
* ``mocap_dir()``: ``$OSID_MOCAP_DIR``, else ``../shared/data/mocap`` beside the repository.
* ``scalogram(signal, fs, scales)``: the wavelet scalogram (Fig. 4.16, the 4th derivative of a
  Gaussian) of a signal sampled at ``fs`` Hz, scales in samples: ``{"coefficients",
  "amplitude", "frequency", "cone"}`` (``coefficients`` and ``amplitude`` scales × samples).
* ``lost_oscillations(demo, robot, fs, f_lo=0.5, f_hi=10.0, count=60, significance=0.25,
  kept_below=0.7, min_duration=0.2)``: the time windows where the robot's trajectory keeps
  less than ``kept_below`` of an oscillation of the demonstration's, each ``{"start", "end",
  "frequency", "scale", "demo_amplitude", "kept"}``: where an operational task would restore it.

Missing or malformed files, empty windows and unknown nodes or frames raise ``osid.OsidError``.
The dynamic retargeting (the stack tracking ``q*(t)`` in the simulator) is a scenario's
``[imitation]`` section, run by ``osid.Session`` like any other.
"""
from __future__ import annotations

from ._osid import (  # noqa: F401
    _mocap_dir as mocap_dir,
    _retarget as retarget,
    _steps as steps,
    _nodes as nodes,
    _scalogram as scalogram,
    _lost_oscillations as lost_oscillations,
)
