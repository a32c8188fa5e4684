"""Type stubs of osid.capture (reader of osid run logs, MCAP; pure Python)."""
import os
from typing import Any, Dict, Iterator, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[Any]

MAGIC: bytes
MISSING: object
"""Returned by lookup() when a path is absent or null."""

def recover(src: Union[str, os.PathLike[str]], dst: Union[str, os.PathLike[str]]) -> Dict[str, Any]:
    """Re-indexes a log cut by a crash into a complete file (messages, channels, last_t, stop_reason)."""

def parse_path(path: str) -> List[Union[str, int]]: ...
def lookup(obj: Any, keys: List[Union[str, int]]) -> Any: ...

class Log:
    """One run log; queries reopen the file (no handle is held). JSON topics are cached."""
    path: str
    truncated: bool
    """True when the file has no valid footer/summary (writer killed): read up to the first broken record."""
    def __init__(self, path: Union[str, "os.PathLike[str]"]) -> None: ...
    def topics(self) -> List[Tuple[str, str, str, int]]:
        """[(topic, schema name, message encoding, message count)], sorted by topic."""
    def messages(self, topic: str) -> Iterator[Tuple[float, Any]]:
        """(t [s], dict for JSON / protobuf message) in time order."""
    def json(self, topic: str) -> List[Tuple[float, Any]]: ...
    def series(self, topic: str, path: str, fill: bool = False) -> Tuple[npt.NDArray[np.float64], Array]:
        """(t (N,), values (N,) or (N, k)); ticks without the path skipped, or NaN with fill=True."""
    def model(self) -> Dict[str, Any]: ...
    def events(self) -> List[Dict[str, Any]]: ...
    def frame_transforms(self, topic: str = "/tf") -> Tuple[npt.NDArray[np.float64], Dict[str, npt.NDArray[np.float64]]]:
        """(t (N,), {link: (N, 7) [x, y, z, qx, qy, qz, qw]})."""
    def validate(self, topic: Optional[str] = None, limit: int = 10) -> List[str]: ...
