"""The non-dominated filter of the trade-off front, and a design's quantities as a row
(model units, SI beside them under a robot): shared by the grid's front (``_front``) and
its refinement (``_refine_front``)."""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from ._constraints import QUANTITIES


def _finite_or_none(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def non_dominated(values: np.ndarray) -> np.ndarray:
    """Which rows of ``values`` (designs x objectives, every objective minimised, all
    finite) no other row dominates: no other row is <= in every objective and < in one.

    Rows are taken in lexicographic order, so a row can be dominated only by one before
    it; each is compared with the non-dominated rows found so far (the front, usually a
    small share of the grid). Equal rows do not dominate each other: both are kept.

    Parameters
    ----------
    values : numpy.ndarray
        Shape (n, k).

    Returns
    -------
    numpy.ndarray of bool
        Shape (n,).

    Examples
    --------
    >>> non_dominated(np.array([[1.0, 2.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]])).tolist()
    [True, True, False, True]
    """
    values = np.asarray(values, dtype=float)
    n = len(values)
    keep = np.zeros(n, dtype=bool)
    if n == 0:
        return keep
    order = np.lexsort(values.T[::-1])
    front: list[int] = []
    for i in order:
        row = values[i]
        if front:
            kept = values[front]
            if np.any(np.all(kept <= row, axis=1) & np.any(kept < row, axis=1)):
                continue
        front.append(int(i))
        keep[i] = True
    return keep


def quantity_row(spec, quantities: Sequence[str], values: Mapping[str, float]) -> dict:
    """A design's quantities in model units, with their SI values under a robot."""
    out: dict = {}
    for name in quantities:
        value = _finite_or_none(values[name]) if values.get(name) is not None else None
        out[name] = value
        si = QUANTITIES[name].si
        if spec.robot is not None and si is not None:
            out[f"{name}_si"] = None if value is None else float(spec.robot.to_si(value, si))
    return out
