"""Gaits over arrays (``segslip.fixed_point_grid``).

Independent route: the single ``segslip.fixed_point`` call at each point (its result is
built by the per-point Python route, not by the grid's array arithmetic), field by field,
failure statuses and reasons included.
"""

import json
import math

import numpy as np
import pytest
import xarray as xr

import segslip
from segslip import gaits
from segslip.stride_map import STRIDE_FIELDS


def _assert_point_equals_single(data, index, leg, **fixed):
    """Every field of one grid point equals ``fixed_point`` there (None <-> NaN; an
    undefined ``stable`` <-> False), bit for bit: the same compiled search and the same
    floating-point operations."""
    point = data.isel(index)
    request = {name: float(point[name]) for name in ("speed", "height", "touchdown_angle") if name in point.coords}
    if "given_energy" in point.coords:
        request["energy"] = float(point["given_energy"])
    request.update(fixed)
    counted = json.loads(data.attrs["count_solutions"])
    single = segslip.fixed_point(leg, count_solutions=counted, **request)
    assert ("n_solutions" in data) == counted  # not counted: absent
    assert segslip.Status.from_code(int(point.status)).value == single.status, request
    assert str(point.reason.item()) == single.reason
    for name in gaits.GAIT_FIELDS:
        value = getattr(single, name)
        if name == "n_solutions" and not counted:
            assert value is None
            continue
        got = point[name].item()
        if name == "stable":
            assert got == bool(value), name
        elif value is None:
            assert math.isnan(got), name
        else:
            assert got == value, (name, request)
    for name in STRIDE_FIELDS:
        if name in gaits.GAIT_FIELDS:
            continue
        value = None if single.stride is None else getattr(single.stride, name)
        got = point[name].item()
        if value is None:
            assert got == 0 if name == "steps" else math.isnan(got), name  # no stride: 0 steps
        else:
            assert got == value, (name, request)


@pytest.mark.parametrize("parallel", [True, False])
def test_grid_of_speeds_equals_single_calls_including_failures(any_leg, parallel):
    """Speeds from 0.2 (no gait at h = 0.95: the hip hits the ground) to 2.4 (counted on
    the parallel route, not on the serial one: both settings are checked)."""
    speeds = np.array([0.2, 1.2, 1.6, 2.0, 2.4])
    data = gaits.fixed_point_grid(any_leg, speed=speeds, height=0.95 + 0.0 * speeds, parallel=parallel,
                                  count_solutions=parallel)
    assert data.status.dims == ("dim_0",)
    assert int(data.status[0]) == segslip.Status.NO_FIXED_POINT.code
    for i in range(speeds.size):
        _assert_point_equals_single(data, {"dim_0": i}, any_leg)


@pytest.mark.parametrize("given,array", [
    # two roots at E = 2.33, 24 deg (tests/gaits/test_gaits.py); none above ~27.5 deg; none below E = cos 30
    (dict(energy=2.33), ("touchdown_angle", [24.0, 26.0, 28.0])),
    (dict(touchdown_angle=30.0), ("energy", [0.8, 2.0, 2.33])),
    (dict(speed=1.6), ("touchdown_angle", [20.0, 25.0, 30.0])),
    (dict(touchdown_angle=24.0), ("height", [0.5, 1.0, 1.1])),
    (dict(height=1.05), ("energy", [1.5, 2.33, 3.0])),
])
def test_grid_modes_equal_single_calls(given, array):
    """Every mode of ``fixed_point``, with infeasible and no-gait points among them."""
    leg = segslip.StraightLeg(20.0)
    name, values = array
    data = gaits.fixed_point_grid(leg, **given, **{name: values}, count_solutions=True)
    name = "given_energy" if name == "energy" else name
    assert data[name].dims == (name,)
    assert data.attrs["solved_for"] in gaits.MODE_NAMES.values()
    for i in range(len(values)):
        _assert_point_equals_single(data, {name: i}, leg)


def test_grid_of_the_collapse_boundary_knee_and_a_2d_xarray_grid():
    """The rotational knee at phi0 = 134 deg (a root beside a collapse boundary,
    tests/gaits/test_gaits.py) and an xarray speed x height grid labelled by its dims."""
    knee = segslip.RotationalKneeLeg(20.0, 1.0, 134.0, damping_ratio=0.1)
    data = gaits.fixed_point_grid(knee, speed=[1.5, 1.6, 1.7], height=1.05)
    for i in range(3):
        _assert_point_equals_single(data, {"speed": i}, knee, height=1.05)
    speeds = xr.DataArray([1.4, 1.8], dims="v", coords={"v": [1.4, 1.8]})
    heights = xr.DataArray([1.0, 1.1], dims="h", coords={"h": [1.0, 1.1]})
    leg = segslip.LinearKneeLeg(20.0, 1.0, 110.0)
    grid = gaits.fixed_point_grid(leg, speed=speeds, height=heights)
    assert grid.touchdown_angle_deg.dims == ("v", "h")
    _assert_point_equals_single(grid, {"v": 1, "h": 0}, leg)


@pytest.mark.parametrize("kwargs,message", [
    (dict(speed=[1.6, -1.0], height=1.05), r"speed\[1\] must be in \[0, inf\)"),
    (dict(speed=1.6), "exactly two of speed, height, energy"),
    (dict(touchdown_angle=[20.0, 95.0], energy=2.0), r"touchdown_angle\[1\] must be in \[0, 90\)"),
    (dict(speed=[1.0, 2.0], energy=1.0), r"energy\[1\] must exceed speed\^2/2"),
])
def test_grid_refuses_bad_requests_by_name_and_index(kwargs, message):
    """Independent route: the single call's documented messages, with the index."""
    with pytest.raises(ValueError, match=message):
        gaits.fixed_point_grid(segslip.StraightLeg(20.0), **kwargs)
