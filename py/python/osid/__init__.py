"""osid: whole-body motion generation by hierarchical operational-space inverse dynamics."""
from . import _osid  # noqa: F401
from . import hqp  # noqa: F401
