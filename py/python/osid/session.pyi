"""Type stubs of osid.session (closed-loop runs of scenario files)."""
from typing import Any, Callable, Dict, Mapping, Optional

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

from ._osid import Session as Session

def run_scenario(scenario: str, *, out: Optional[str] = None, force: bool = False,
                 progress: bool | Callable[[int, int, float], None] = True, **options: Any) -> Dict[str, Any]: ...
def scenario_toml(spec: Mapping[str, Any]) -> str: ...
