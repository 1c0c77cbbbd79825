"""Running gaits: fixed points of the apex return map, their stability, families and
stability windows (docs/model.md "Return map and fixed points", "Stability")."""

from ._gaits import (
    FAMILY_COLUMNS,
    GAIT_PARAMETERS,
    LEG_PARAMETERS,
    MODE_NAMES,
    STABILITY_COLUMNS,
    VARY,
    FixedPoint,
    GaitRequest,
    GaitSearch,
    GaitTable,
    StabilityWindows,
    eigenvalue_map,
    family,
    fixed_point,
    fixed_point_batch,
    fixed_points,
    resolve_request,
    search_fixed_points,
    stability_windows,
)

__all__ = ["FAMILY_COLUMNS", "GAIT_PARAMETERS", "LEG_PARAMETERS", "MODE_NAMES", "STABILITY_COLUMNS", "VARY",
           "FixedPoint", "GaitRequest", "GaitSearch", "GaitTable", "StabilityWindows", "eigenvalue_map",
           "family", "fixed_point", "fixed_point_batch", "fixed_points", "resolve_request",
           "search_fixed_points", "stability_windows"]
