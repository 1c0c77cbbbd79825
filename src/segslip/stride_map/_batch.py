"""Many strides at once as one labelled dataset (docs/model.md "Bodies and phases",
"Losses"): ``strides(leg, height=..., speed=..., touchdown_angle=...)``.

The inputs broadcast against each other (numpy rules, or xarray's by dimension name when
any input is an ``xarray.DataArray``); each point runs the same compiled stride as
``stride()`` and reports the same fields, so a point of the dataset equals the single
call at that point, failures included (their numbers are NaN, their status says why).
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any, Mapping

import numpy as np

from .._core import drivers
from .._core import stance as st
from ..model import Status, physical_codes
from ..model import validate as check
from ._checks import DEFAULT_TOLERANCES, TOUCHDOWN_ANGLE_RANGE, Tolerances, check_ground, check_leg, packed_for
from ._losses import cost_of_locomotion, ground_loss
from ._records import DEGREE_FIELDS, DERIVED_FIELDS, KNEE_FIELDS, OK_FIELDS, REACHED_FIELDS, StrideResult

#: the status codes a dataset's ``status`` variable holds, with their names
STATUS_TABLE = {member.code: member.value for member in Status}

_NUMBERS = {name for name, _ in OK_FIELDS + REACHED_FIELDS} | set(DERIVED_FIELDS) | {"steps"}
#: StrideResult's numeric fields (those of the core's table, eqs. 15 and 17, the step
#: count), in the record's order, which a dataset keeps
STRIDE_FIELDS = tuple(item.name for item in dataclasses.fields(StrideResult) if item.name in _NUMBERS)


def status_attributes() -> dict:
    """Attributes of a ``status`` variable: the code table, CF ``flag_values`` /
    ``flag_meanings`` style.

    Returns
    -------
    dict
        ``flag_values`` (codes), ``flag_meanings`` (names, space separated) and
        ``status_table`` (JSON object code -> name).

    Examples
    --------
    >>> status_attributes()["flag_meanings"].split()[0]
    'ok'
    """
    codes = sorted(STATUS_TABLE)
    return {"flag_values": np.array(codes, dtype=np.int16), "flag_meanings": " ".join(STATUS_TABLE[c] for c in codes),
            "status_table": json.dumps({str(c): STATUS_TABLE[c] for c in codes})}


def broadcast_inputs(named: Mapping[str, Any]):
    """Broadcast named inputs (scalars, sequences, numpy or xarray arrays) to one shape.

    xarray inputs broadcast by dimension name (``xarray.broadcast``); plain arrays by
    numpy's rules. Dimensions: those of the xarray inputs; else, when exactly one input
    is a 1-D array, a dimension named after it (its values are the coordinate); else
    ``dim_0, dim_1, ...``. Every input is recorded as a coordinate over the result.

    Parameters
    ----------
    named : mapping of str to array_like
        The inputs by keyword (None values are skipped).

    Returns
    -------
    tuple
        (flat float arrays by name, shape, dims, coords) for ``xarray.Dataset``.

    Examples
    --------
    >>> flat, shape, dims, coords = broadcast_inputs({"speed": [1.4, 1.6], "height": 1.05})
    >>> shape, dims, flat["height"].tolist()
    ((2,), ('speed',), [1.05, 1.05])
    """
    import xarray as xr

    given = {name: value for name, value in named.items() if value is not None}
    if any(isinstance(value, xr.DataArray) for value in given.values()):
        arrays = xr.broadcast(*[value if isinstance(value, xr.DataArray) else xr.DataArray(value)
                                for value in given.values()])
        dims = arrays[0].dims
        values = {name: np.asarray(array.transpose(*dims).values, dtype=float) for name, array in zip(given, arrays)}
        coords = {name: array.coords[name] for array in arrays for name in array.coords if name in dims}
        shape = values[next(iter(values))].shape
    else:
        raw = {name: check.floats(name, value) for name, value in given.items()}
        try:
            shape = np.broadcast_shapes(*[array.shape for array in raw.values()])
        except ValueError:
            raise ValueError("the inputs must broadcast against each other, got shapes "
                             + ", ".join(f"{name} {array.shape}" for name, array in raw.items())) from None
        values = {name: np.broadcast_to(array, shape) for name, array in raw.items()}
        varying = [name for name, array in raw.items() if array.ndim > 0]
        if len(varying) == 1 and raw[varying[0]].ndim == 1:
            dims = (varying[0],)
        else:
            dims = tuple(f"dim_{k}" for k in range(len(shape)))
        coords = {}
    for name, array in values.items():
        if name not in coords:
            coords[name] = (dims, np.array(array))
    flat = {name: np.ascontiguousarray(array, dtype=float).ravel() for name, array in values.items()}
    return flat, tuple(shape), tuple(dims), coords


def check_values(name: str, values: np.ndarray, low: float, high: float, *, low_open: bool,
                 high_open: bool = True) -> np.ndarray:
    """Every entry of ``values`` finite and in the interval, or a ValueError naming the
    parameter, the first bad entry's index and value, and the valid range.

    Parameters
    ----------
    name : str
        The parameter as the user typed it.
    values : numpy.ndarray
        Flat values.
    low, high : float
        Interval ends.
    low_open, high_open : bool
        Whether the ends are excluded.

    Returns
    -------
    numpy.ndarray
        ``values``.

    Examples
    --------
    >>> check_values("speed", np.array([1.0, -1.0]), 0.0, math.inf, low_open=False)
    Traceback (most recent call last):
        ...
    ValueError: speed[1] must be in [0, inf), got -1.0
    """
    above = values > low if low_open else values >= low
    below = values < high if high_open else values <= high
    bad = ~(np.isfinite(values) & above & below)
    if np.any(bad):
        i = int(np.argmax(bad))
        check.in_range(f"{name}[{i}]", float(values[i]) if np.isfinite(values[i]) else values[i].item(), low, high,
                       low_open=low_open, high_open=high_open)
        raise ValueError(f"{name}[{i}] must be finite, got {values[i]!r}")  # NaN passes comparisons above
    return values


def stride_fields(out: np.ndarray, storage_lost: bool, segmented: bool) -> dict[str, np.ndarray]:
    """StrideResult's numeric fields from many core output rows, the arithmetic of
    ``result_from_core`` on arrays (paper eqs. 15, 17): NaN where a stride failed or a
    number is undefined.

    Parameters
    ----------
    out : numpy.ndarray
        (N, N_OUT) core outputs.
    storage_lost : bool
        The ground's storage option is ``lost`` (eq. 15 counts the stored energy).
    segmented : bool
        A knee leg (straight legs have no mobility integral).

    Returns
    -------
    dict of str to numpy.ndarray
        One array per name of ``STRIDE_FIELDS``.

    Examples
    --------
    >>> out = np.full((1, 44), np.nan); out[0, 0] = 1; out[0, 25] = 0
    >>> stride_fields(out, True, False)["steps"].tolist()
    [0]
    """
    ok = out[:, st.O_STATUS] == st.OK
    fields = {}
    for name, slot in OK_FIELDS:
        fields[name] = np.where(ok, out[:, slot], np.nan)
    for name, slot in REACHED_FIELDS:  # defined for every status that got that far
        fields[name] = out[:, slot].copy()
    with np.errstate(invalid="ignore"):
        for name in DEGREE_FIELDS:
            fields[name] = np.degrees(fields[name])
    if not segmented:
        for name in KNEE_FIELDS:
            fields[name] = np.full(ok.shape, np.nan)
    fields["ground_loss"] = ground_loss(fields["ground_damping_loss"], fields["ground_stored"], storage_lost)
    fields["cost_of_locomotion"] = cost_of_locomotion(fields["leg_loss"], fields["ground_loss"],
                                                      fields["stride_length"])
    fields["steps"] = np.nan_to_num(out[:, st.O_STEPS], nan=0.0).astype(np.int64)  # NaN: no stride ran
    for name in STRIDE_FIELDS:
        array = fields[name]
        if array.dtype.kind == "f":
            array[~np.isfinite(array)] = np.nan
    return {name: fields[name] for name in STRIDE_FIELDS}


def strides(leg, *, height, speed, touchdown_angle, ground=None, tolerances: Tolerances | None = None,
            parallel: bool = True):
    """Many strides from apex states, as one labelled dataset (docs/model.md "Bodies and
    phases", "Losses").

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    height, speed, touchdown_angle : array_like
        Apex height [l0] (> 0), speed [sqrt(g l0)] (>= 0), touchdown angle [deg] in
        (-90, 90) (negative: the foot behind the hip); they broadcast against each other (``broadcast_inputs``).
    ground : Ground, optional
        The compliant ground (default ``Ground()``).
    tolerances : Tolerances, optional
        Error control of the compiled integrator.
    parallel : bool
        Rows on all cores (numba threads) or on one.

    Returns
    -------
    xarray.Dataset
        ``status`` (codes; attribute ``status_table``) and every numeric field of
        ``StrideResult`` (``STRIDE_FIELDS``), NaN where undefined; the inputs as
        coordinates; the options (leg, ground, tolerances, backend) as JSON attributes.
        Each point equals ``stride()`` at that point.

    Examples
    --------
    >>> import segslip
    >>> data = segslip.strides(segslip.StraightLeg(20.0), height=1.05, speed=[1.4, 1.6], touchdown_angle=27.0)
    >>> data.apex_height.dims, int(data.status[1])
    (('speed',), 0)
    """
    import xarray as xr

    check_leg(leg)
    ground = check_ground(ground)
    if tolerances is None:
        tolerances = DEFAULT_TOLERANCES
    elif not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances, got {tolerances!r}")
    for name, value in (("height", height), ("speed", speed), ("touchdown_angle", touchdown_angle)):
        if value is None:
            raise ValueError(f"{name} must be given (a number or an array of them), got None")
    flat, shape, dims, coords = broadcast_inputs({"height": height, "speed": speed,
                                                  "touchdown_angle": touchdown_angle})
    heights = check_values("height", flat["height"], 0.0, math.inf, low_open=True)
    speeds = check_values("speed", flat["speed"], 0.0, math.inf, low_open=False)
    angles = check_values("touchdown_angle", flat["touchdown_angle"], *TOUCHDOWN_ANGLE_RANGE, low_open=True)
    p = packed_for(leg, ground, tolerances)
    out = np.empty((heights.size, st.N_OUT))
    kernel = drivers.stride_rows_parallel if parallel else drivers.stride_rows_serial
    kernel(p[None, :], heights, speeds, np.radians(angles), out)
    fields = stride_fields(out, ground.storage == "lost", leg.segment_lengths is not None)
    # a completed stride that is not physical gets its status, as stride() gives it
    codes = physical_codes(out[:, st.O_STATUS].astype(np.int64), fields["leg_loss"], fields["ground_loss"],
                           0.5 * speeds ** 2 + heights, fields["cost_of_locomotion"], fields["apex_height"],
                           fields["apex_speed"])
    for name in STRIDE_FIELDS[:-1]:  # an overflowed stride reports no number (stride() gives None), steps aside
        fields[name][codes == Status.NON_FINITE.code] = np.nan
    variables = {"status": (dims, codes.astype(np.int16).reshape(shape), status_attributes())}
    for name, values in fields.items():
        variables[name] = (dims, values.reshape(shape))
    attrs = {"leg": json.dumps(leg.to_dict()), "ground": json.dumps(ground.to_dict()),
             "tolerances": json.dumps(tolerances.to_dict()), "backend": "compiled", "jacobian": 0}
    return xr.Dataset(variables, coords=coords, attrs=attrs)
