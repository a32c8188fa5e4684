"""Type stubs of osid.plot (figures of a run log as SVG, rendered by the extension)."""
from typing import Any, Dict, Optional, Sequence, Tuple

FIGURES: Tuple[str, ...]

def render(log: Any, out_dir: str, only: Optional[Sequence[str]] = None, dpi: Optional[int] = None) -> Dict[str, str]:
    """Write <name>.svg for each figure with data (log: a path or an osid.capture.Log); returns name -> path."""
def main(argv: Optional[Sequence[str]] = None) -> int:
    """run.mcap [--out DIR] [--only joints,forces,com,timing]; 0 if a figure was written."""
