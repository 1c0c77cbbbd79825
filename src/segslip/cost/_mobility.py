"""Mobility (eq. 18) and the performance index (eq. 19): one implementation on arrays,
which the scalar calls use too (docs/model.md "Mobility and performance index")."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from .._core import stance as st
from ..model import validate as check
from ..stride_map import check_leg
from ._gait import _field, _gait_ok

OMEGA_AT = ("stance_min", "touchdown", "stance_mean")
OMEGA_UNITS = ("reach", "leg_length")
PI_FORMS = ("signed", "literal")


# ----------------------------------------------------------------------- mobility
def mobility_array(data: Mapping[str, Any], rest_knee_angle, omega_at: str = "stance_min",
                   omega_units: str = "reach") -> np.ndarray:
    """Mobility omega = sqrt(det(J J^T)) = l1 l2 |sin phi| (paper eq. 18) over many gaits.

    The one implementation of eq. 18: ``mobility_of`` (one gait) and the design sweeps
    call it. ``omega_at`` (docs/model.md "Mobility and performance index"): ``stance_min``
    the worst configuration the stance passes through (omega is unimodal in l, peaking at
    phi = 90 deg, so the minimum over l in [min leg length, 1] is at an end: the smaller
    of its values at the shortest leg length and at l = 1, where phi = phi0);
    ``touchdown`` phi = phi0 (no gait needed); ``stance_mean`` the stance integral of
    l1 l2 |sin phi| over the stance time. ``omega_units``: ``reach`` divides by
    ((l1 + l2)/2)^2 (1 is the best a two-link leg can do), ``leg_length`` does not.

    Parameters
    ----------
    data : mapping of str to array_like
        ``thigh_length`` and ``shank_length`` (NaN for straight legs), ``status``
        (stride status codes, 0 = ok), and as ``omega_at`` needs: ``min_leg_length``;
        ``stance_mobility_integral`` and ``stance_time``. A sweep's outputs or a dict.
    rest_knee_angle : array_like
        phi0 [rad], broadcast against the arrays of ``data``.
    omega_at : {"stance_min", "touchdown", "stance_mean"}
        Where along the stance omega is taken.
    omega_units : {"reach", "leg_length"}
        Normalisation.

    Returns
    -------
    numpy.ndarray
        omega per gait; NaN for straight legs and, except at touchdown, failed gaits.

    Examples
    --------
    >>> import numpy as np
    >>> from segslip.cost import mobility_array
    >>> data = {"thigh_length": np.array([0.5]), "shank_length": np.array([0.5]), "status": np.array([0])}
    >>> mobility_array(data, np.radians([90.0]), omega_at="touchdown")
    array([1.])
    """
    check.choice("omega_at", omega_at, OMEGA_AT)
    check.choice("omega_units", omega_units, OMEGA_UNITS)
    l1 = np.asarray(data["thigh_length"], dtype=float)
    l2 = np.asarray(data["shank_length"], dtype=float)
    phi0 = np.asarray(rest_knee_angle, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        at_rest = l1 * l2 * np.abs(np.sin(phi0))
        if omega_at == "touchdown":
            omega = at_rest
        else:
            ok = np.asarray(data["status"]) == st.OK
            if omega_at == "stance_min":
                shortest = np.asarray(data["min_leg_length"], dtype=float)
                cos_phi = np.clip((l1**2 + l2**2 - shortest**2) / (2.0 * l1 * l2), -1.0, 1.0)
                omega = np.where(ok, np.minimum(l1 * l2 * np.sqrt(1.0 - cos_phi**2), at_rest), np.nan)
            else:
                # a straight leg's core integral is 0, not NaN: its mobility is undefined
                omega = np.where(ok & np.isfinite(l1), np.asarray(data["stance_mobility_integral"], dtype=float)
                                 / np.asarray(data["stance_time"], dtype=float), np.nan)
        if omega_units == "reach":
            omega = omega / ((l1 + l2) ** 2 / 4.0)
    return omega


def mobility_of(leg, gait: Any = None, omega_at: str = "stance_min", omega_units: str = "reach") -> float | None:
    """Mobility omega = l1 l2 |sin phi| of one gait (paper eq. 18), by ``mobility_array``.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg (a straight leg has no mobility: None).
    gait : StrideResult or FixedPoint, optional
        The gait; not needed for ``omega_at="touchdown"``.
    omega_at : {"stance_min", "touchdown", "stance_mean"}
        Where along the stance (see ``mobility_array``; docs/model.md "Mobility and
        performance index").
    omega_units : {"reach", "leg_length"}
        ``reach`` divides by (l1 + l2)^2 / 4.

    Returns
    -------
    float or None
        omega; None for straight legs and, except at touchdown, failed gaits.

    Examples
    --------
    >>> import segslip
    >>> leg = segslip.LinearKneeLeg(20.0, 1.0, 90.0)
    >>> segslip.mobility_of(leg, None, omega_at="touchdown")
    1.0
    """
    check.choice("omega_at", omega_at, OMEGA_AT)
    check.choice("omega_units", omega_units, OMEGA_UNITS)
    check_leg(leg)
    if leg.segment_lengths is None:
        return None
    l1, l2 = leg.segment_lengths
    data = {"thigh_length": l1, "shank_length": l2, "status": st.OK}
    if omega_at != "touchdown":
        if gait is None:
            raise ValueError(f'omega_at={omega_at!r} needs a gait (a StrideResult or FixedPoint); got None')
        if not _gait_ok(gait):
            return None
        if omega_at == "stance_min":
            data["min_leg_length"] = float(_field(gait, "min_leg_length"))
        else:
            # the stance integral of l1 l2 |sin phi| rides along in the compiled stance
            data["stance_mobility_integral"] = float(_field(gait, "stance_mobility_integral"))
            data["stance_time"] = float(_field(gait, "stance_time"))
    return float(mobility_array(data, leg.rest_knee_angle, omega_at, omega_units))


# ------------------------------------------------------------ performance index
@dataclass(frozen=True)
class PerformanceIndex:
    """PI = w_omega omega/max(omega) + w_e e*/min(e*) over a set of designs (eq. 19);
    least is best. ``values`` has None where a design had no e* or omega.

    Attributes
    ----------
    values : list of float or None
        PI per design.
    best_index : int or None
        The least PI's design.
    best_value, min_cost, max_mobility : float or None
        Its PI and the normalisers min(e*), max(omega).
    options : dict
        Weights, form and the formula.

    Examples
    --------
    >>> import segslip
    >>> segslip.performance_index([1.0, 2.0], [1.0, 0.5]).best_value
    0.0
    """

    values: list
    best_index: int | None
    best_value: float | None
    min_cost: float | None
    max_mobility: float | None
    options: dict

    def to_dict(self) -> dict:
        """Returns
        -------
        dict
            Every field by name.
        """
        return {"values": self.values, "best_index": self.best_index, "best_value": self.best_value,
                "min_cost": self.min_cost, "max_mobility": self.max_mobility, "options": self.options}


def _as_values(name: str, values: Sequence) -> np.ndarray:
    try:
        array = np.array([np.nan if v is None else float(v) for v in np.ravel(np.asarray(values, dtype=object))])
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of numbers (None for a missing design), got {values!r}") from None
    return array


def _index_values(cost: np.ndarray, omega: np.ndarray, w_e: float, w_omega: float):
    """(PI per design, min e*, max omega) of eq. 19 over the designs having both numbers;
    (all NaN, None, None) when none has both. Reductions are exact (min/max), so the
    values do not depend on how a grid was chunked."""
    usable = np.isfinite(cost) & np.isfinite(omega)
    if not np.any(usable):
        return np.full(cost.shape, np.nan), None, None
    min_cost = float(np.min(cost[usable]))
    max_omega = float(np.max(omega[usable]))
    if max_omega <= 0.0 or min_cost <= 0.0:
        return np.full(cost.shape, np.nan), min_cost, max_omega
    with np.errstate(invalid="ignore", divide="ignore"):
        index = np.where(usable, w_omega * omega / max_omega + w_e * cost / min_cost, np.nan)
    return index, min_cost, max_omega


def performance_index_array(cost, omega, w_e: float, w_omega: float, form: str = "signed") -> np.ndarray:
    """PI = w_omega omega/max(omega) + w_e e*/min(e*) over arrays of designs (paper eq. 19).

    The array form of ``performance_index`` (the same arithmetic), for sweeps: weights
    as given (signed; ``form`` is recorded by the caller), no checks, NaN where a design
    misses e* or omega, and NaN everywhere when max(omega) or min(e*) is not positive.

    Parameters
    ----------
    cost, omega : array_like
        e* and omega per design (the same shape; NaN for a missing design).
    w_e, w_omega : float
        Weights of eq. 19.
    form : {"signed", "literal"}
        The form the weights were chosen in (docs/model.md "Mobility and performance
        index"); it does not change the arithmetic.

    Returns
    -------
    numpy.ndarray
        PI per design, least is best.

    Examples
    --------
    >>> from segslip.cost import performance_index_array
    >>> performance_index_array([1.0, 2.0], [1.0, 0.5], 1.0, -1.0)
    array([0. , 1.5])
    """
    check.choice("form", form, PI_FORMS)
    cost_values, omega_values = check.floats("cost", cost), check.floats("omega", omega)
    if cost_values.shape != omega_values.shape:
        raise ValueError(f"cost and omega must be arrays of one shape (one entry per design), got shapes "
                         f"{cost_values.shape} and {omega_values.shape}")
    shape = cost_values.shape  # one design (0-d) ranks like an array of one
    return _index_values(cost_values.reshape(-1), omega_values.reshape(-1), check.real("w_e", w_e),
                         check.real("w_omega", w_omega))[0].reshape(shape)


def performance_index(e_star_values: Sequence, omega_values: Sequence, w_e: float = 1.0,
                      w_omega: float | None = None, form: str = "signed") -> PerformanceIndex:
    """Performance index over a set of designs (paper eq. 19, docs/model.md "Mobility and
    performance index"), least is best.

    ``form="signed"`` (default): weights are signed; the default ``w_omega = -1``
    rewards mobility, as the paper's text intends. ``form="literal"``: the paper's
    printed ``+`` form, both weights must be > 0 (``w_omega`` defaults to +1; this
    rewards singular legs). max(omega) and min(e*) are taken over the designs that have
    both numbers; a design missing either (None or NaN) gets None. The arithmetic is
    ``performance_index_array``'s.

    Parameters
    ----------
    e_star_values, omega_values : sequence of float or None
        e* (> 0) and omega (>= 0) per design.
    w_e : float
        Weight of e*/min(e*).
    w_omega : float, optional
        Weight of omega/max(omega) (default -1 signed, +1 literal).
    form : {"signed", "literal"}
        Sign convention.

    Returns
    -------
    PerformanceIndex
        Values per design, the best design and the normalisers.

    Examples
    --------
    >>> import segslip
    >>> pi = segslip.performance_index([1.0, 2.0], [1.0, 0.5])
    >>> pi.best_index, pi.values
    (0, [0.0, 1.5])
    """
    check.choice("form", form, PI_FORMS)
    w_e = check.real("w_e", w_e)
    if w_omega is None:
        w_omega = -1.0 if form == "signed" else 1.0
    w_omega = check.real("w_omega", w_omega)
    if form == "literal":
        check.positive("w_e (literal form)", w_e)
        check.positive("w_omega (literal form)", w_omega)
    elif w_e == 0.0 and w_omega == 0.0:
        raise ValueError("w_e and w_omega are both 0: the performance index would rank nothing")
    cost = _as_values("e_star_values", e_star_values)
    omega = _as_values("omega_values", omega_values)
    if cost.size != omega.size:
        raise ValueError(f"e_star_values and omega_values must have the same length, got {cost.size} and {omega.size}")
    if np.any(cost[np.isfinite(cost)] <= 0.0):
        raise ValueError("e_star_values must be > 0 (a cost of locomotion), got a value <= 0")
    if np.any(omega[np.isfinite(omega)] < 0.0):
        raise ValueError("omega_values must be >= 0, got a negative value")
    options = {"w_e": w_e, "w_omega": w_omega, "form": form, "least_is_best": True,
               "formula": "PI = w_omega*omega/max(omega) + w_e*e*/min(e*)"}
    index, min_cost, max_omega = _index_values(cost, omega, w_e, w_omega)
    if min_cost is None:
        return PerformanceIndex([None] * cost.size, None, None, None, None, options)
    if max_omega <= 0.0:
        raise ValueError("max(omega) over the designs is 0: omega/max(omega) is undefined")
    best = int(np.nanargmin(index))
    values = [float(v) if math.isfinite(v) else None for v in index]
    return PerformanceIndex(values, best, values[best], min_cost, max_omega, options)
