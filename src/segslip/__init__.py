"""segslip: periodic running gaits of spring-legged robots and what they cost.

The public surface is what this module exports (and the modules ``segslip.cost``,
``segslip.gaits``, ``segslip.plots``, ``segslip.sweep``); everything in an underscored
module is private. The model is ``MODEL.md``; the paper is Chatzakos & Papadopoulos.
"""

from ._version import __version__
from .cost import CostRecord, PerformanceIndex, cost_of, mobility_of, performance_index
from .gaits import (
    FixedPoint,
    GaitTable,
    StabilityWindows,
    eigenvalue_map,
    family,
    fixed_point,
    fixed_point_batch,
    fixed_points,
    stability_windows,
)
from .legs import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg, make_leg
from .status import Status
from .stride import StrideResult, Tolerances, stride
from .units import Robot

__all__ = [
    "__version__",
    "CostRecord",
    "FixedPoint",
    "GaitTable",
    "Ground",
    "LinearKneeLeg",
    "PerformanceIndex",
    "RotationalKneeLeg",
    "Robot",
    "StabilityWindows",
    "Status",
    "StraightLeg",
    "StrideResult",
    "Tolerances",
    "cost_of",
    "eigenvalue_map",
    "family",
    "fixed_point",
    "fixed_point_batch",
    "fixed_points",
    "make_leg",
    "mobility_of",
    "performance_index",
    "stability_windows",
    "stride",
]
