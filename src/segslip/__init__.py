"""segslip: periodic running gaits of spring-legged robots and what they cost.

The public API is what this module re-exports, listed below, plus the subpackages
``segslip.model``, ``segslip.stride_map``, ``segslip.gaits``, ``segslip.cost``,
``segslip.sweep``, ``segslip.studies`` and ``segslip.plots``; every underscored module
is private. The model is described in ``docs/model.md``; the paper is Chatzakos &
Papadopoulos, *The effect of leg segmental proportions on the energetic cost of robotic
locomotion*.

Names load on first use (SPEC 1 lazy loading), so ``import segslip`` is cheap and the
compiled core (numba) loads only when a computation needs it.

Examples
--------
>>> import segslip
>>> leg = segslip.StraightLeg(stiffness=20.0, damping_ratio=0.1)
>>> gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
>>> gait.ok
True
"""

import lazy_loader as _lazy

from ._version import __version__

__getattr__, __dir__, _names = _lazy.attach(
    __name__,
    submodules=["cost", "gaits", "model", "plots", "stride_map", "studies", "sweep"],
    submod_attrs={
        "cost": ["ActuatedGait", "CostRecord", "PerformanceIndex", "actuated_gait", "cost_of", "knee_angle_load_table", "mobility_of", "peak_loads",
                 "performance_index"],
        "gaits": ["FixedPoint", "GaitSearch", "GaitTable", "StabilityWindows", "eigenvalue_map", "family",
                  "fixed_point", "fixed_point_batch", "fixed_point_grid", "fixed_points", "robustness",
                  "Robustness", "search_fixed_points", "stability_windows", "viability"],
        "model": ["Ground", "LinearKneeLeg", "RotationalKneeLeg", "Robot", "Status", "StraightLeg", "build_ground",
                  "build_leg"],
        "stride_map": ["ApexMap", "StrideResult", "Tolerances", "si_stride", "stride", "strides"],
    },
)
__all__ = ["__version__", *_names]
