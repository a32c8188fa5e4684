"""Type stubs of osid.plot (figures of a run log; matplotlib, Agg)."""
from typing import Callable, Dict, Optional, Sequence, Tuple

from matplotlib.figure import Figure

from .capture import Log

G: float
BUDGET_US: float
FIGSIZE: Tuple[float, float]
MAX_PROMINENT: int
FIGURES: Tuple[str, ...]
PLOTTERS: Dict[str, Callable[[Log], Optional[Figure]]]

def plot_joints(log: Log) -> Optional[Figure]: ...
def plot_forces(log: Log) -> Optional[Figure]: ...
def plot_com(log: Log) -> Optional[Figure]: ...
def plot_timing(log: Log) -> Optional[Figure]: ...
def plot_walking(log: Log) -> Optional[Figure]: ...
def plot_swing(log: Log) -> Optional[Figure]: ...
def plot_stepping(log: Log) -> Optional[Figure]: ...
def render(log: Log, out_dir: str, only: Optional[Sequence[str]] = None, dpi: int = 100) -> Dict[str, str]:
    """Write <name>.png for each figure with data; returns name -> path."""
def main(argv: Optional[Sequence[str]] = None) -> int:
    """plot.py run.mcap --out DIR [--only joints,forces,com,timing] [--dpi N]; 0 if a figure was written."""
