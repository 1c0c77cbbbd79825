"""Running gaits: fixed points of the apex return map, their stability, families and
stability windows (docs/model.md "Return map and fixed points", "Stability").

Modules: ``_request`` (what is solved from what), ``_result`` (``FixedPoint``,
``GaitSearch``), ``_fixed_point`` (the solvers), ``_grid`` (``fixed_point_grid``, many
gaits as one labelled dataset), ``_table`` (``GaitTable``), ``_family`` (continuation),
``_stability`` (stability windows, eigenvalue maps), ``_windows`` (window widths of many
designs at once, for sweeps), ``_viability`` (viability kernels, docs/model.md "Viability"), ``_robustness`` (step
tolerance, measure and recovery of one gait, docs/model.md "Robustness of one gait").
"""

from ._family import FAMILY_COLUMNS, GAIT_PARAMETERS, LEG_PARAMETERS, VARY, family
from ._fixed_point import LIMITS, fixed_point, fixed_point_batch, fixed_points, search_fixed_points
from ._grid import GAIT_FIELDS, fixed_point_grid
from ._request import MODE_NAMES, GaitRequest, resolve_request
from ._result import FixedPoint, GaitSearch
from ._robustness import Robustness, gait_steps, robustness, viability_at
from ._stability import STABILITY_COLUMNS, StabilityWindows, eigenvalue_map, stability_windows
from ._table import GaitTable
from ._viability import viability, viability_kernel
from ._windows import stable_window_widths

__all__ = ["LIMITS", "GAIT_FIELDS", "fixed_point_grid", "FAMILY_COLUMNS", "GAIT_PARAMETERS", "LEG_PARAMETERS", "MODE_NAMES", "STABILITY_COLUMNS", "VARY",
           "FixedPoint", "GaitRequest", "Robustness", "robustness", "GaitSearch", "GaitTable", "StabilityWindows", "eigenvalue_map",
           "family", "fixed_point", "fixed_point_batch", "fixed_points", "resolve_request",
           "search_fixed_points", "stability_windows", "stable_window_widths", "viability", "viability_kernel",
           "gait_steps", "viability_at"]
