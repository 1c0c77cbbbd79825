"""Many gaits at once as one labelled dataset: ``fixed_point_grid(leg, speed=..., height=...)``
(docs/model.md "Return map and fixed points", paper eqs. 11-12).

The same modes as ``fixed_point``; the given arrays broadcast against each other. Every
point is solved by the route of ``fixed_point``: the compiled first-gait search
(``segslip._core.firstgait.solve_first_on_demand``, rows on all cores) and, where it converges on
none, ``fixed_point`` itself (the thorough search, with the reason). So each point equals
the single call at that point, field by field.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .._core import firstgait as fg
from .._core import fixedpoint as fpc
from .._core import stance as st
from ..model import Status, options, physical_codes
from ..stride_map import (
    DEFAULT_TOLERANCES,
    STRIDE_FIELDS,
    Tolerances,
    broadcast_inputs,
    check_ground,
    check_leg,
    check_values,
    packed_for,
    status_attributes,
    stride_fields,
)
from ._fixed_point import FIRST_BOUNDARY_STEPS, FIRST_SCAN_POINTS, fixed_point
from ._request import _EDGE, HEIGHT_SPAN, MODE_NAMES, SPEED_MAX

#: FixedPoint's own fields in a grid dataset (beside the stride's, ``STRIDE_FIELDS``)
GAIT_FIELDS = ("touchdown_angle_deg", "apex_height", "apex_speed", "energy", "eigenvalue", "stable", "residual",
               "speed_mismatch", "iterations", "n_solutions")


def _angle_requests(flat: dict) -> tuple:
    """(mode, a, b, lower, upper) arrays of the touchdown-angle mode (``resolve_request``)."""
    others = [k for k in ("speed", "height", "energy") if k in flat]
    if len(others) != 2:
        raise ValueError("without touchdown_angle give exactly two of speed, height, energy "
                         f"(the touchdown angle is solved); got {', '.join(others) or 'none'}")
    speed = check_values("speed", flat["speed"], 0.0, math.inf, low_open=False) if "speed" in flat else None
    height = check_values("height", flat["height"], 0.0, math.inf, low_open=True) if "height" in flat else None
    energy = check_values("energy", flat["energy"], 0.0, math.inf, low_open=True) if "energy" in flat else None
    if energy is not None and speed is not None:
        height = energy - 0.5 * speed * speed
        if np.any(height <= 0.0):
            i = int(np.argmax(height <= 0.0))
            raise ValueError(f"energy[{i}] must exceed speed^2/2 = {0.5 * speed[i] ** 2:g} so that the apex "
                             f"height is > 0, got energy={energy[i]!r}")
    elif energy is not None:
        if np.any(energy < height):
            i = int(np.argmax(energy < height))
            raise ValueError(f"energy[{i}] must be >= height = {height[i]:g} (speed^2 >= 0), got {energy[i]!r}")
        speed = np.sqrt(2.0 * (energy - height))
    # fpc.angle_range, element by element with the same libm acos
    lower = np.array([math.acos(h) + 1e-9 if h < 1.0 else 1e-7 for h in height.tolist()])
    upper = np.full(height.shape, 0.5 * math.pi - 1e-7)
    return np.full(height.shape, fpc.MODE_ANGLE), height, speed, lower, upper, np.zeros(height.shape, dtype=bool)


def _apex_requests(flat: dict) -> tuple:
    """(mode, a, b, lower, upper, infeasible) arrays with the touchdown angle given."""
    angle_deg = check_values("touchdown_angle", flat["touchdown_angle"], 0.0, 90.0, low_open=False)
    others = [k for k in ("speed", "height", "energy") if k in flat]
    if len(others) != 1:
        raise ValueError("with touchdown_angle give exactly one of speed, height, energy "
                         f"(the other apex coordinate is solved); got {', '.join(others) or 'none'}")
    angle = np.radians(angle_deg)
    touchdown_height = np.cos(angle)
    n = angle.shape
    if "energy" in flat:
        energy = check_values("energy", flat["energy"], 0.0, math.inf, low_open=True)
        return (np.full(n, fpc.MODE_HEIGHT_AT_ENERGY), angle, energy, touchdown_height + _EDGE, energy - _EDGE,
                energy <= touchdown_height)
    if "speed" in flat:
        speed = check_values("speed", flat["speed"], 0.0, math.inf, low_open=False)
        return (np.full(n, fpc.MODE_HEIGHT_AT_SPEED), angle, speed, touchdown_height + _EDGE,
                touchdown_height + HEIGHT_SPAN, np.zeros(n, dtype=bool))
    height = check_values("height", flat["height"], 0.0, math.inf, low_open=True)
    return (np.full(n, fpc.MODE_SPEED), angle, height, np.full(n, 1e-6), np.full(n, SPEED_MAX),
            ~(height > touchdown_height))


def _gait_state(mode: int, x: np.ndarray, a: np.ndarray, b: np.ndarray):
    """``fpc.gait_state`` on arrays (the same floating-point operations)."""
    if mode == fpc.MODE_ANGLE:
        return a, b, x
    if mode == fpc.MODE_HEIGHT_AT_ENERGY:
        return x, np.sqrt(np.maximum(2.0 * (b - x), 0.0)), a
    if mode == fpc.MODE_HEIGHT_AT_SPEED:
        return x, b, a
    return b, x, a


def _solve_rows(p, modes, a, b, lower, upper, parallel: bool, count: bool) -> dict:
    n = a.size
    result = {"status": np.empty(n, dtype=np.int64), "x": np.empty(n), "residual": np.empty(n),
              "mismatch": np.empty(n), "eigenvalue": np.empty(n), "strides": np.empty(n, dtype=np.int64),
              "n_brackets": np.empty(n, dtype=np.int64), "evaluations": np.empty(n, dtype=np.int64),
              "out": np.empty((n, st.N_OUT))}
    kernel = fg.first_rows_parallel if parallel else fg.first_rows_serial
    kernel(p[None, :], modes.astype(np.int64), a, b, lower, upper, FIRST_SCAN_POINTS, FIRST_BOUNDARY_STEPS,
           count, result["status"], result["x"], result["residual"], result["mismatch"],
           result["eigenvalue"], result["strides"], result["n_brackets"], result["evaluations"], result["out"])
    return result


def _fields_from_rows(mode: int, a, b, rows: dict, leg, ground) -> dict:
    """FixedPoint's fields on the rows the first-gait search converged on (``_fixed_point_from_out``)."""
    height, speed, angle = _gait_state(mode, rows["x"], a, b)
    eigenvalue = np.where(np.isfinite(rows["eigenvalue"]), rows["eigenvalue"], np.nan)
    fields = stride_fields(rows["out"], ground.storage == "lost", leg.segment_lengths is not None)
    fields.update({
        "touchdown_angle_deg": np.degrees(angle), "apex_height": np.array(height, dtype=float),
        "apex_speed": np.array(speed, dtype=float), "energy": 0.5 * speed * speed + height,
        "eigenvalue": eigenvalue, "stable": np.abs(np.nan_to_num(eigenvalue, nan=2.0)) < 1.0,
        "residual": np.where(np.isfinite(rows["residual"]), rows["residual"], np.nan),
        "speed_mismatch": np.where(np.isfinite(rows["mismatch"]), rows["mismatch"], np.nan),
        "iterations": rows["strides"].copy(), "n_solutions": rows["n_brackets"].copy(),
    })
    return fields


def _fill_from_point(fields: dict, i: int, point) -> None:
    """Row ``i`` from a FixedPoint (None -> NaN; an undefined ``stable`` -> False)."""
    for name in GAIT_FIELDS:
        value = getattr(point, name)
        if name == "n_solutions" and value is None:
            continue  # not counted (the dataset leaves the variable out)
        fields[name][i] = (False if value is None else value) if name == "stable" else \
            (np.nan if value is None else value)
    for name in STRIDE_FIELDS:
        if name in ("apex_height", "apex_speed"):
            continue  # the gait's own apex (FixedPoint.to_dict order)
        value = None if point.stride is None else getattr(point.stride, name)
        fields[name][i] = (0 if value is None else value) if name == "steps" else (np.nan if value is None else value)


def fixed_point_grid(leg, *, speed=None, height=None, touchdown_angle=None, energy=None, ground=None,
                     tolerances: Tolerances | None = None, parallel: bool = True, count_solutions: bool = False):
    """Gaits over arrays of requests, as one labelled dataset (docs/model.md "Return map
    and fixed points", paper eqs. 11-12).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    speed, height, touchdown_angle, energy : array_like, optional
        The same combinations as ``fixed_point`` (two of them); arrays broadcast against
        each other (``segslip.stride_map.broadcast_inputs``).
    ground : Ground, optional
        The compliant ground (default ``Ground()``).
    tolerances : Tolerances, optional
        Error control of the compiled strides.
    parallel : bool
        Rows on all cores (numba threads) or on one.
    count_solutions : bool
        Count every gait of each point (the ``n_solutions`` variable, as ``fixed_point``
        counts them); default False: each point's search stops at its first gait and the
        dataset has no ``n_solutions``.

    Returns
    -------
    xarray.Dataset
        ``status`` (codes; attribute ``status_table``), ``reason`` (str), FixedPoint's
        fields (``GAIT_FIELDS``, ``n_solutions`` only with ``count_solutions``) and its
        stride's (``STRIDE_FIELDS``), NaN where undefined;
        the inputs as coordinates (named by keyword; a given energy as
        ``given_energy``, since ``energy`` is the gait's field); the options as
        attributes. Each point equals ``fixed_point`` at that point.

    Examples
    --------
    >>> import segslip
    >>> data = segslip.fixed_point_grid(segslip.StraightLeg(20.0), speed=[1.4, 1.6], height=1.05)
    >>> data.touchdown_angle_deg.dims, [round(v, 3) for v in data.touchdown_angle_deg.values.tolist()]
    (('speed',), [24.819, 27.08])
    """
    import xarray as xr

    check_leg(leg)
    ground = check_ground(ground)
    count = options.check("count_solutions", count_solutions)
    if tolerances is None:
        tolerances = DEFAULT_TOLERANCES
    elif not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances, got {tolerances!r}")
    # the given energy is labelled given_energy: ``energy`` is the gait's field
    given = {"speed": speed, "height": height, "touchdown_angle": touchdown_angle, "given_energy": energy}
    flat, shape, dims, coords = broadcast_inputs(given)
    if "given_energy" in flat:
        flat["energy"] = flat.pop("given_energy")
    modes, a, b, lower, upper, infeasible = (_apex_requests(flat) if "touchdown_angle" in flat
                                             else _angle_requests(flat))
    mode = int(modes[0]) if modes.size else fpc.MODE_ANGLE
    p = packed_for(leg, ground, tolerances, sensitivity=True)
    rows = _solve_rows(p, modes, np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float),
                       np.ascontiguousarray(lower), np.ascontiguousarray(upper), parallel, count)
    fields = _fields_from_rows(mode, a, b, rows, leg, ground)
    # a converged row whose stride is not physical (segslip.model.physical_codes), as fixed_point reports it
    status = physical_codes(rows["status"], fields["leg_loss"], fields["ground_loss"], fields["energy"],
                            fields["cost_of_locomotion"], fields["apex_height"], fields["apex_speed"]).astype(np.int16)
    solved = f"fixed point of the apex map, {MODE_NAMES[mode]} solved"
    reason = (np.array([f"{solved} (one of {n})" for n in rows["n_brackets"].tolist()], dtype=object) if count
              else np.full(status.shape, solved, dtype=object))
    for i in np.flatnonzero((status != st.OK) & (rows["status"] == st.OK)).tolist():
        energy = float(fields["energy"][i])
        message = Status.from_code(int(status[i])).message
        reason[i] = (f"fixed point of the apex map, {MODE_NAMES[mode]} solved, but {message} (leg loss "
                     f"{fields['leg_loss'][i]:.6g} + ground loss {fields['ground_loss'][i]:.6g} > E = {energy:.6g})"
                     if status[i] == Status.LOSSES_EXCEED_ENERGY.code else
                     f"fixed point of the apex map, {MODE_NAMES[mode]} solved, but {message}")
    # where the first-gait search converged on none, fixed_point's own answer (the
    # thorough search: a gait the coarse scan missed, or why there is none)
    for i in np.flatnonzero(infeasible | (rows["status"] != st.OK)).tolist():
        point = fixed_point(leg, ground=ground, tolerances=tolerances, count_solutions=count,
                            **{name: float(values[i]) for name, values in flat.items()})
        status[i] = Status.from_name(point.status).code
        reason[i] = point.reason
        _fill_from_point(fields, i, point)
    variables = {"status": (dims, status.reshape(shape), status_attributes()),
                 "reason": (dims, reason.astype(str).reshape(shape))}
    for name in GAIT_FIELDS + tuple(k for k in STRIDE_FIELDS if k not in GAIT_FIELDS):
        if name == "n_solutions" and not count:
            continue  # not counted: absent, not a guess
        variables[name] = (dims, fields[name].reshape(shape))
    attrs = {"leg": json.dumps(leg.to_dict()), "ground": json.dumps(ground.to_dict()),
             "tolerances": json.dumps(tolerances.to_dict()), "backend": "compiled",
             "given": json.dumps(sorted(flat)), "solved_for": MODE_NAMES[mode], "search": "first",
             "scan_points": FIRST_SCAN_POINTS, "boundary_steps": FIRST_BOUNDARY_STEPS,
             "count_solutions": json.dumps(count)}
    return xr.Dataset(variables, coords=coords, attrs=attrs)
