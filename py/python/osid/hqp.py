"""Lexicographic hierarchical QP (osid-hqp)."""
from ._osid import hqp as _hqp  # noqa: F401
