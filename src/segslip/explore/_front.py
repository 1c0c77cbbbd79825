"""The page's trade-off front: the plane's designs that no other beats in cost,
mobility and peak knee torque at once (``segslip.sweep.non_dominated``, the filter
``segslip front`` uses), drawn beside the map as e* against mobility, coloured by the
knee torque; a click on a front point solves that design as a click on its cell does.
"""

from __future__ import annotations

import numpy as np

from ..sweep import non_dominated
from ._plane import Plane

#: the plane's map quantities the front trades, and which way is better
FRONT_QUANTITIES = (("e*", "lower"), ("mobility", "higher"), ("peak knee torque", "lower"))


def front_columns(plane: Plane | None) -> dict[str, list]:
    """The front of a plane as the columns of the page's front plot: ``cost``,
    ``mobility``, ``torque``, each cell's ``segment_ratio``, ``knee_angle``, ``row`` and
    ``column``; empty lists without a plane or a design with all three numbers.

    Examples
    --------
    >>> front_columns(None)["cost"]
    []
    """
    names = ("cost", "mobility", "torque", "segment_ratio", "knee_angle", "row", "column")
    if plane is None or any(key not in plane.values for key, _ in FRONT_QUANTITIES):
        return {name: [] for name in names}
    stack = np.stack([np.asarray(plane.values[key], dtype=float).ravel() for key, _ in FRONT_QUANTITIES], axis=1)
    signs = np.array([1.0 if better == "lower" else -1.0 for _, better in FRONT_QUANTITIES])
    cells = np.flatnonzero(np.all(np.isfinite(stack), axis=1))
    chosen = cells[non_dominated(stack[cells] * signs)]
    chosen = chosen[np.argsort(stack[chosen, 0], kind="stable")]  # along the cost, for the eye
    rows, columns = np.unravel_index(chosen, plane.values["e*"].shape)
    return {"cost": stack[chosen, 0].tolist(), "mobility": stack[chosen, 1].tolist(),
            "torque": stack[chosen, 2].tolist(),
            "segment_ratio": [float(plane.segment_ratios[c]) for c in columns],
            "knee_angle": [float(plane.knee_angles[r]) for r in rows],
            "row": [int(r) for r in rows], "column": [int(c) for c in columns]}
