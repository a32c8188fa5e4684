"""Lexicographic hierarchical QP (osid-hqp).

``h = Hierarchy(n)``; ``h.add_level(A, lo, hi, name=...)``; ``h.set_bounds(lo, hi)``;
``h.set_regularization(x_ref=None, weights=None)``;
``sol = h.solve(method="active_set" | "cascade", warm_start=None)``.
Errors raise ``HqpError`` (a ``ValueError`` subclass).
"""
from ._osid import hqp as _hqp

Hierarchy = _hqp.Hierarchy
Solution = _hqp.Solution
HqpError = _hqp.HqpError

__all__ = ["Hierarchy", "Solution", "HqpError"]
