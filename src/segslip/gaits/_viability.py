"""Viability of the passive runner at one energy (docs/model.md "Viability"; Heim &
Sproewitz 2019, "Beyond basins of attraction", IEEE T-RO, and their vibly).

``viability(leg, energy=...)`` runs the apex map on a grid of apex heights x touchdown
angles at one energy, and returns the map, its failure set and its viability kernel as
one labelled dataset. The passive map conserves the energy E = height + speed^2/2 (the
dampers and the ground measure losses and do not act on the motion), so the apex height
alone is the state and the next apex height the next state.

The strides are the apex map alone (``stride(..., losses=False)``: the same compiled
kernel and packed vector), rows in parallel (``segslip._core.drivers``), so every cell
equals that call bit for bit. The kernel is vibly's fixed-point iteration on the grid,
in numpy (``viability_kernel``).
"""

from __future__ import annotations

import json

import numba
import numpy as np

from .._core import drivers
from .._core import stance as st
from ..model import Status
from ..model import validate as check
from ..stride_map import (TOUCHDOWN_ANGLE_RANGE, check_ground, check_leg, check_tolerances, check_values,
                          packed_for, status_attributes)
from ._fixed_point import LIMITS

#: the default grid: apex heights over the feasible range at the energy, and touchdown
#: angles [deg] from -10 to 70, 0.5 deg apart (the range issue 24 takes from vibly;
#: negative angles put the foot behind the hip)
HEIGHT_POINTS = 180
ANGLE_POINTS = 161
ANGLE_SPAN_DEG = (-10.0, 70.0)
#: the rule for a next state between two grid heights (docs/model.md "Viability")
RULE = ("conservative: a next apex height between two grid heights is viable only if both are; "
        "a next height outside the grid is not viable")
#: strides of the map computed at once (the core's output rows: N_OUT floats each)
_CHUNK = 1 << 16


def _grid(name: str, value, span: tuple[float, float], points: int, valid: tuple[float, float],
          high_open: bool) -> np.ndarray:
    """A grid given as None (``points`` over ``span``), a count (that many points over
    ``span``) or the values themselves: 1-D, finite, in ``valid`` (low end open) and
    strictly increasing."""
    if value is None or (isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))):
        if value is not None:
            points = check.count(name, value, 1, LIMITS["viability_cells"], "a number of grid points")
        return np.linspace(span[0], span[1], points)
    values = check.floats(name, value)
    if values.ndim != 1 or values.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array or a number of points, got shape {values.shape}")
    check_values(name, values, valid[0], valid[1], low_open=True, high_open=high_open)
    if values.size > 1 and not np.all(np.diff(values) > 0.0):
        i = int(np.argmax(~(np.diff(values) > 0.0)))
        raise ValueError(f"{name} must be strictly increasing, got {name}[{i}] = {float(values[i])!r} "
                         f"then {name}[{i + 1}] = {float(values[i + 1])!r}")
    return values


def _energy(energy, speed, height) -> tuple[float, dict]:
    """E from ``energy``, or from an apex ``speed`` and ``height``; and the given values."""
    if energy is not None:
        if speed is not None or height is not None:
            raise ValueError("give energy, or speed with height (E = height + speed^2/2), not both")
        return check.positive("energy", energy), {"energy": float(energy)}
    if speed is None or height is None:
        raise ValueError("give energy, or an apex speed with its height (E = height + speed^2/2); got "
                         + ("speed alone" if speed is not None else "height alone" if height is not None
                            else "neither"))
    speed = check.non_negative("speed", speed)
    height = check.positive("height", height)
    return height + 0.5 * speed * speed, {"speed": speed, "height": height}


def apex_map(leg, energy: float, heights: np.ndarray, angles_deg: np.ndarray, ground, tolerances,
             parallel: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The apex map at one energy on a grid: (status codes, next height, next speed), each
    (heights, angles), NaN where the stride fails.

    Each cell is ``stride(leg, h, sqrt(2 (E - h)), angle, ground, tolerances=...,
    losses=False)``: the same packed vector and kernel, rows on all cores. A completed
    stride whose next apex is not finite has the status ``non_finite``.

    Parameters
    ----------
    leg, ground, tolerances
        Checked already (``viability``).
    energy : float
        E = height + speed^2/2.
    heights, angles_deg : numpy.ndarray
        The grid: apex heights in (0, E], touchdown angles [deg].
    parallel : bool
        Rows on all cores (numba threads) or on one.

    Returns
    -------
    tuple of numpy.ndarray
        int16 codes, float next heights, float next speeds.
    """
    p = packed_for(leg, ground, tolerances, losses=False)
    height, angle = np.meshgrid(heights, np.radians(angles_deg), indexing="ij")
    height = np.ascontiguousarray(height).ravel()
    angle = np.ascontiguousarray(angle).ravel()
    speed = np.sqrt(np.maximum(2.0 * (energy - height), 0.0))
    n = height.size
    codes = np.empty(n, dtype=np.int64)
    next_height = np.empty(n)
    next_speed = np.empty(n)
    kernel = drivers.stride_rows_parallel if parallel else drivers.stride_rows_serial
    threads = numba.get_num_threads() if parallel else 1
    out = np.empty((min(n, _CHUNK), st.N_OUT))
    for start in range(0, n, _CHUNK):
        # prange gives each thread one contiguous share of the rows; dealt out in turn
        # instead, every share spans the whole chunk, its cheap failures and its long
        # stances alike (a row's stride does not depend on its place: same numbers)
        index = np.arange(start, min(start + _CHUNK, n))
        if threads > 1:
            index = np.concatenate([index[k::threads] for k in range(threads)])
        rows = out[:index.size]
        kernel(p[None, :], height[index], speed[index], angle[index], rows)
        codes[index] = rows[:, st.O_STATUS]
        next_height[index] = rows[:, st.O_APEX_HEIGHT]
        next_speed[index] = rows[:, st.O_APEX_SPEED]
    ok = codes == st.OK
    codes[ok & ~(np.isfinite(next_height) & np.isfinite(next_speed))] = Status.NON_FINITE.code
    failed = codes != st.OK
    next_height[failed] = np.nan
    next_speed[failed] = np.nan
    shape = (heights.size, angles_deg.size)
    return codes.astype(np.int16).reshape(shape), next_height.reshape(shape), next_speed.reshape(shape)


def viability_kernel(heights: np.ndarray, next_height: np.ndarray, failed: np.ndarray) -> tuple[np.ndarray, int]:
    """The viable (state, action) pairs of a gridded 1-D map, by vibly's fixed-point
    iteration (docs/model.md "Viability").

    Start from every pair that does not fail and whose next state lies on the grid's
    span; then keep a pair only while its next state is viable, until nothing changes. A
    state is viable when any of its pairs is; a next state between two grid states is
    viable only when both are (the conservative rule), one on a grid state when that is.

    Parameters
    ----------
    heights : numpy.ndarray
        The grid's states, strictly increasing, (n,).
    next_height : numpy.ndarray
        The next state of each pair, (n, m); NaN where ``failed``.
    failed : numpy.ndarray
        bool, (n, m).

    Returns
    -------
    tuple
        (viable pairs, bool (n, m); the sweeps the iteration took, the last one changing nothing).

    Examples
    --------
    State 1 has no pair inside the grid, so state 0's pair (to 0.5, between states 0
    and 1) and state 2's second pair (to 1.5) are not viable; state 2 holding still is.

    >>> heights = np.array([0.0, 1.0, 2.0])
    >>> nxt = np.array([[0.5, np.nan], [2.5, np.nan], [2.0, 1.5]])
    >>> viable, sweeps = viability_kernel(heights, nxt, np.isnan(nxt))
    >>> viable.astype(int).tolist(), sweeps
    ([[0, 0], [0, 0], [1, 0]], 2)
    """
    n = heights.size
    with np.errstate(invalid="ignore"):
        inside = ~failed & (next_height >= heights[0]) & (next_height <= heights[-1])
    target = np.where(inside, next_height, heights[0])
    lower = np.clip(np.searchsorted(heights, target, side="right") - 1, 0, n - 1)
    upper = np.clip(np.searchsorted(heights, target, side="left"), 0, n - 1)
    viable = inside
    sweeps = 0
    while True:
        sweeps += 1
        state = viable.any(axis=1)
        kept = inside & state[lower] & state[upper]
        if np.array_equal(kept, viable):
            return viable, sweeps
        viable = kept


def kernel_on_grid(leg, energy: float, heights, touchdown_angles, ground, tolerances, parallel: bool = True):
    """The grid, the apex map on it and its viability kernel: ``viability``'s numbers
    without the dataset (the robustness of a gait and the sweeps' robustness outputs use
    this one route).

    Parameters
    ----------
    leg, ground, tolerances
        Checked already.
    energy : float
        E = height + speed^2/2 (checked positive).
    heights, touchdown_angles
        As ``viability`` takes them (None, a count or the values).
    parallel : bool
        Rows on all cores (numba threads) or on one; the same numbers either way.

    Returns
    -------
    tuple
        (heights, angles [deg], status codes, next height, next speed, viable pairs, sweeps).

    Raises
    ------
    ValueError
        As ``viability``: an energy at or below every touchdown height, a bad or too large grid.

    Examples
    --------
    >>> import segslip
    >>> from segslip.stride_map import check_ground, check_tolerances
    >>> grid = kernel_on_grid(segslip.StraightLeg(20.0), 2.33, 20, 17, check_ground(None), check_tolerances(None))
    >>> grid[5].shape
    (20, 17)
    """
    angles = _grid("touchdown_angles", touchdown_angles, ANGLE_SPAN_DEG, ANGLE_POINTS, TOUCHDOWN_ANGLE_RANGE,
                   high_open=True)
    lowest = float(np.min(np.cos(np.radians(angles))))  # the lowest touchdown height of the angles
    if not energy > lowest:
        raise ValueError(f"energy must exceed the lowest touchdown height of the touchdown angles, cos(max |angle|) "
                         f"= {lowest:.6g}, or no apex lands (valid range: ({lowest:.6g}, inf)); got {energy!r}")
    heights = _grid("heights", heights, (lowest, energy), HEIGHT_POINTS, (0.0, energy), high_open=False)
    cells = heights.size * angles.size
    if cells > LIMITS["viability_cells"]:
        raise ValueError(f"heights x touchdown_angles must have at most {LIMITS['viability_cells']:,} cells, got "
                         f"{heights.size:,} x {angles.size:,} = {cells:,} (raise "
                         "segslip.gaits.LIMITS['viability_cells'] for more)")
    codes, next_height, next_speed = apex_map(leg, energy, heights, angles, ground, tolerances, parallel)
    viable, sweeps = viability_kernel(heights, next_height, codes != st.OK)
    return heights, angles, codes, next_height, next_speed, viable, sweeps


def viability(leg, *, energy=None, speed=None, height=None, heights=None, touchdown_angles=None, ground=None,
              tolerances=None, parallel: bool = True):
    """The viability kernel of the passive runner at one energy (docs/model.md
    "Viability"; Heim & Sproewitz 2019).

    The state is the apex height at the fixed energy E = height + speed^2/2, which the
    passive map conserves; the action is the touchdown angle. Every cell of the grid is
    one stride of the apex map (``stride(..., losses=False)``).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg (either normalisation).
    energy : float, optional
        E [l0], > 0. Or give ``speed`` and ``height``, an apex state, instead.
    speed, height : float, optional
        An apex [sqrt(g l0)], [l0] whose energy is used (``height`` is not a grid).
    heights : int or array_like, optional
        Apex heights [l0] in (0, E], strictly increasing; or their number over the
        feasible range: from the lowest touchdown height of the angles, cos(max |angle|),
        to E. Default 180 points over that range.
    touchdown_angles : int or array_like, optional
        Touchdown angles [deg] in (-90, 90), strictly increasing; or their number over
        [-10, 70]. Default 161 points over [-10, 70] (0.5 deg apart).
    ground : Ground, optional
        The compliant ground (default ``Ground()``); recorded, it does not act on the
        passive map.
    tolerances : Tolerances, optional
        Error control of the compiled strides (default ``Tolerances()``, as ``stride``).
    parallel : bool
        Rows on all cores (numba threads) or on one.

    Returns
    -------
    xarray.Dataset
        Over (height, touchdown_angle): ``status`` (codes, attribute ``status_table``;
        ``stride``'s status of that stride), ``next_height`` and ``next_speed`` (NaN where
        it fails), ``failed``, ``viable`` (the pair keeps the runner viable); over height:
        ``viable_height`` (the kernel) and ``measure`` (the fraction of the angles whose
        pair is viable); coordinates ``height``, ``touchdown_angle`` [deg] and ``speed``
        (the apex speed of each height); the settings and the kernel's summary as attributes.

    Raises
    ------
    ValueError
        Naming the parameter and its valid range: an energy at or below every touchdown
        height (no apex lands), an empty, unsorted or out-of-range grid, a grid of more
        than ``segslip.gaits.LIMITS['viability_cells']`` cells.

    Examples
    --------
    >>> import segslip
    >>> data = segslip.viability(segslip.StraightLeg(20.0), energy=2.33, heights=40, touchdown_angles=33)
    >>> data.viable.dims, bool(data.viable_height.any())
    (('height', 'touchdown_angle'), True)
    """
    import xarray as xr

    check_leg(leg)
    ground = check_ground(ground)
    tolerances = check_tolerances(tolerances)
    parallel = check.boolean("parallel", parallel)
    energy, given = _energy(energy, speed, height)
    heights, angles, codes, next_height, next_speed, viable, sweeps = kernel_on_grid(
        leg, energy, heights, touchdown_angles, ground, tolerances, parallel)
    failed = codes != st.OK
    viable_height = viable.any(axis=1)
    dims = ("height", "touchdown_angle")
    coords = {"height": ("height", heights, {"units": "l0", "long_name": "apex height"}),
              "touchdown_angle": ("touchdown_angle", angles, {"units": "deg", "long_name": "touchdown angle"}),
              "speed": ("height", np.sqrt(np.maximum(2.0 * (energy - heights), 0.0)),
                        {"units": "sqrt(g l0)", "long_name": "apex speed at the energy"})}
    variables = {
        "status": (dims, codes, status_attributes()),
        "next_height": (dims, next_height, {"units": "l0", "long_name": "next apex height (NaN where it fails)"}),
        "next_speed": (dims, next_speed, {"units": "sqrt(g l0)", "long_name": "next apex speed"}),
        "failed": (dims, failed, {"long_name": "the stride fails (status not ok)"}),
        "viable": (dims, viable, {"long_name": "the pair's next state is in the viability kernel"}),
        "viable_height": ("height", viable_height, {"long_name": "the apex height is in the viability kernel"}),
        "measure": ("height", viable.sum(axis=1) / angles.size,
                    {"long_name": "fraction of the touchdown angles whose next state is in the kernel"}),
    }
    attrs = {"leg": json.dumps(leg.to_dict()), "ground": json.dumps(ground.to_dict()),
             "tolerances": json.dumps(tolerances.to_dict()), "backend": "compiled", "map": "apex map (losses=False)",
             "energy": energy, "given": json.dumps(given), "state": "apex height at energy E = height + speed^2/2",
             "rule": RULE, "sweeps": sweeps, "viable_heights": int(viable_height.sum()),
             "viable_fraction": float(viable.mean()), "failed_fraction": float(failed.mean())}
    return xr.Dataset(variables, coords=coords, attrs=attrs)
