"""Type stubs of osid.hqp (the lexicographic hierarchical QP of osid-hqp, compiled)."""
from typing import Any, List, Literal, Optional, Tuple

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
Side = Literal["lower", "upper", "equal"]

class HqpError(ValueError):
    """Bad dimensions, non-finite input, an unknown method, …"""

class Solution:
    """Result of `Hierarchy.solve`."""
    iterations: int
    status: str
    slack_norms: List[float]
    @property
    def x(self) -> Array:
        """Primal solution."""
    @property
    def slacks(self) -> List[Array]:
        """Slack vector of each level, `clip(A x, lo, hi) - A x`."""
    @property
    def active(self) -> List[List[Tuple[int, Side]]]:
        """Active rows per level: `(row, side)`."""
    @property
    def active_bounds(self) -> List[Tuple[int, Side]]:
        """Active hard bounds: `(variable, side)`."""

class Hierarchy:
    """A strict hierarchy of levels `lo ≤ A x ≤ hi` over `n` variables."""
    def __init__(self, n: int) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def num_levels(self) -> int: ...
    def add_level(self, a: Array, lo: Array, hi: Array, name: str = "level") -> int: ...
    def set_bounds(self, lo: Array, hi: Array) -> None: ...
    def set_regularization(self, x_ref: Optional[Array] = None, weights: Optional[Array] = None) -> None: ...
    def set_damping(self, k: int, d: float) -> None: ...
    def solve(self, method: Literal["active_set", "cascade"] = "active_set", warm_start: Optional[Any] = None) -> Solution: ...
    def compare(self, x_a: Array, x_b: Array, tol: float = 1e-6) -> int: ...
