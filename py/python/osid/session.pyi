"""Type stubs of osid.session (closed-loop runs of scenario files)."""
from typing import Any, Callable, Dict, Mapping, Optional

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

class Session:
    """A closed-loop run of a scenario (a path to a TOML file or the TOML text)."""
    def __init__(self, scenario: str, *, out: Optional[str] = None, force: bool = False,
                 backend: Optional[str] = None, mode: Optional[str] = None,
                 duration: Optional[float] = None, formulation: Optional[str] = None,
                 keep_history: bool = True, base_dir: Optional[str] = None) -> None: ...
    @property
    def ticks(self) -> int: ...
    @property
    def time(self) -> float: ...
    @property
    def q(self) -> Array: ...
    @property
    def v(self) -> Array: ...
    def step(self) -> bool: ...
    def advance(self, n: Optional[int] = None,
                progress: Optional[Callable[[int, int, float], None]] = None) -> int: ...
    def push_state(self, t: float, q: Array, v: Array) -> None:
        """backend="external": the measured state at time t, before each step()."""
    def push_contacts(self, contacts: list[Dict[str, Any]]) -> None:
        """backend="external": sensed contacts (body or joint, point, normal, force)."""
    @property
    def command(self) -> tuple[Array, Array]:
        """backend="external": the last tick's (tau, qdd)."""
    def sensed_contacts(self) -> Optional[list[Dict[str, Any]]]:
        """The plant's contacts on the last step: body, point, normal, force (world)."""
    @property
    def external_forces(self) -> list[Dict[str, Any]]:
        """backend="external": the forces the scenario's [[pushes]] hold on the plant during the
        last tick's step, dicts with joint, body (link name), point (body frame, m) and force
        (world, N); apply them with command (osid.mujoco does, as xfrc_applied)."""
    def plant_spec(self) -> Dict[str, Any]: ...
    def finish(self) -> Dict[str, Any]: ...
    def history(self) -> Dict[str, Any]: ...

def run_scenario(scenario: str, *, out: Optional[str] = None, force: bool = False,
                 progress: bool | Callable[[int, int, float], None] = True, **options: Any) -> Dict[str, Any]: ...
def scenario_toml(spec: Mapping[str, Any]) -> str: ...
