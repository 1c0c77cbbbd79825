"""segslip: periodic running gaits of spring-legged robots and what they cost.

The public surface is what this module exports; everything in an underscored module is
private. See ``MODEL.md`` (shipped in the repository's ``shared`` folder) for the model.
"""

from ._version import __version__
from .legs import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg, make_leg
from .status import Status
from .stride import StrideResult, Tolerances, stride
from .units import Robot

__all__ = [
    "__version__",
    "Ground",
    "LinearKneeLeg",
    "RotationalKneeLeg",
    "Robot",
    "Status",
    "StraightLeg",
    "StrideResult",
    "Tolerances",
    "make_leg",
    "stride",
]
