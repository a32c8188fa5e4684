"""CHIMP's tools around the stack (thesis §4.6), from osid-stability.

* ``support_polygon(points)``, ``margin(points, p)``: the convex hull of ground points and the
  static margin ``C(p)`` of a CoM point (4.22): inside, the distance to the nearest edge;
  outside, minus the distance to the polygon.
* ``chebyshev_centre(points)``: the most stable point (4.23) exactly, the centre of the largest
  inscribed circle, as a strict hierarchy on osid-hqp; ``gradient_balance_point(points, ...)``:
  the thesis's barrier gradient method (4.24). Both return ``{"point", "margin", "iterations"}``.
* M-stop bounds (§4.6.3): ``critical_speed(x0, z0)`` (4.17), ``tip_angle(v, x0, z0)`` (4.16,
  ``None`` when it tips), ``rear_lift(v, x0, z0, x_tr)`` (4.19), ``acceleration_limit(x0, z0)``
  (4.21), ``speed_limit(points, com, z0, direction)``, ``turn_rate_limit(points, com, z0,
  centre)`` and ``critical_speed_momentum(x0, z0, mass, inertia_about_edge)``. ``(x0, z0)`` is
  the CoM relative to the edge it would tip about.
* ``grubler(links, freedoms, lam=6)`` (4.10) and ``posture_mobility(model, q, welds=[...],
  points=[...])``: the count beside ``nv − rank J_c`` for contacts that weld a frame to the
  ground or pin a point of it.
* ``solve_torso(attach, targets, lengths, torso_fixed, free_axis, x0)``: the torso pose
  ``(x_t, θx, θy, θz)`` that makes a limb posture feasible, by the descent (4.11)–(4.13).

Degenerate polygons (fewer than three points, collinear points), NaN or infinite inputs and
unknown frames raise ``osid.OsidError``.
"""
from __future__ import annotations

from ._osid import (  # noqa: F401
    _acceleration_limit as acceleration_limit,
    _chebyshev_centre as chebyshev_centre,
    _critical_speed as critical_speed,
    _critical_speed_momentum as critical_speed_momentum,
    _gradient_balance_point as gradient_balance_point,
    _grubler as grubler,
    _margin as margin,
    _posture_mobility as posture_mobility,
    _rear_lift as rear_lift,
    _solve_torso as solve_torso,
    _speed_limit as speed_limit,
    _support_polygon as support_polygon,
    _tip_angle as tip_angle,
    _turn_rate_limit as turn_rate_limit,
)

__all__ = ["acceleration_limit", "chebyshev_centre", "critical_speed", "critical_speed_momentum",
           "gradient_balance_point", "grubler", "margin", "posture_mobility", "rear_lift", "solve_torso",
           "speed_limit", "support_polygon", "tip_angle", "turn_rate_limit"]
