"""Batch strides (``segslip.strides``) and the apex map alone (``stride(..., losses=False)``).

Independent route: the single ``segslip.stride`` call at each point (the public per-point
API, built by ``result_from_core``, not by the batch's array arithmetic); for the apex
map, the full stride with its losses.
"""

import math

import numpy as np
import pytest
import xarray as xr

import segslip
from segslip.stride_map import STRIDE_FIELDS


def _assert_point_equals_single(data, index, leg, ground=None):
    """Every field of one dataset point equals the single call's (None <-> NaN), bit for bit."""
    point = data.isel(index)
    single = segslip.stride(leg, float(point.height), float(point.speed), float(point.touchdown_angle), ground)
    assert segslip.Status.from_code(int(point.status)).value == single.status
    for name in STRIDE_FIELDS:
        value = getattr(single, name)
        got = point[name].item()
        if value is None:
            assert math.isnan(got), name
        else:
            assert got == value, name  # the same compiled stride and the same arithmetic


@pytest.mark.parametrize("parallel", [True, False])
def test_batch_strides_equal_single_calls_including_failures(any_leg, parallel):
    """Independent route: ``segslip.stride`` at each point. The heights include strides
    that never touch down (0.8 < cos 20 deg) and the angles ones whose hip hits the
    ground (80 deg), so failure statuses are compared too."""
    heights = np.array([0.8, 1.05, 1.2])
    angles = np.array([20.0, 27.0, 80.0])
    data = segslip.strides(any_leg, height=heights[:, None], speed=1.6, touchdown_angle=angles[None, :],
                           parallel=parallel)
    assert data.status.shape == (3, 3) and data.status.dims == ("dim_0", "dim_1")
    codes = set(data.status.values.ravel().tolist())
    assert 0 in codes and len(codes) >= 2  # completed and failed strides both present
    for i in range(3):
        for j in range(3):
            _assert_point_equals_single(data, {"dim_0": i, "dim_1": j}, any_leg)


def test_batch_strides_label_one_array_by_its_name_and_broadcast_xarray():
    """Independent route: the single call. One 1-D input names the dimension; xarray inputs
    broadcast by their own dimension names."""
    leg = segslip.StraightLeg(20.0)
    data = segslip.strides(leg, height=1.05, speed=[1.4, 1.6, 1.8], touchdown_angle=27.0)
    assert data.apex_height.dims == ("speed",)
    assert data.speed.values.tolist() == [1.4, 1.6, 1.8]
    speeds = xr.DataArray([1.4, 1.8], dims="v", coords={"v": [1.4, 1.8]})
    angles = xr.DataArray([25.0, 27.0, 29.0], dims="angle", coords={"angle": [25.0, 27.0, 29.0]})
    grid = segslip.strides(leg, height=1.05, speed=speeds, touchdown_angle=angles)
    assert grid.apex_height.dims == ("v", "angle")
    _assert_point_equals_single(grid, {"v": 1, "angle": 2}, leg)
    ground = segslip.Ground(storage="returned")
    other = segslip.strides(leg, height=1.05, speed=1.6, touchdown_angle=[26.0, 28.0], ground=ground)
    _assert_point_equals_single(other, {"touchdown_angle": 1}, leg, ground)
    assert other.attrs["backend"] == "compiled" and "returned" in other.attrs["ground"]
    assert other.status.attrs["flag_meanings"].split()[0] == "ok"


@pytest.mark.parametrize("kwargs,message", [
    (dict(height=[1.0, -1.0], speed=1.6, touchdown_angle=27.0), r"height\[1\] must be in \(0, inf\)"),
    (dict(height=1.0, speed=[1.6, np.nan], touchdown_angle=27.0), r"speed\[1\] must be finite"),
    (dict(height=1.0, speed=1.6, touchdown_angle=[27.0, 90.0]), r"touchdown_angle\[1\] must be in \(-90, 90\)"),
])
def test_batch_strides_refuse_bad_values_by_name_and_index(kwargs, message):
    """Independent route: the documented message of the single call's checks, with the index."""
    with pytest.raises(ValueError, match=message):
        segslip.strides(segslip.StraightLeg(20.0), **kwargs)


def test_apex_map_alone_gives_the_default_calls_apex(any_leg):
    """Independent route: the default call (with the loss integrals). The loss block
    does not feed back into the motion but shares the step-size control, so the two
    integrations take different steps: both apexes carry the integrator error of
    rtol = 1e-11 on O(1) states, hence agreement within 1e-9."""
    for height, speed, angle in ((1.05, 1.6, 25.0), (1.1, 2.0, 30.0), (1.2, 1.4, 22.0)):
        full = segslip.stride(any_leg, height, speed, angle)
        apex = segslip.stride(any_leg, height, speed, angle, losses=False)
        assert apex.status == full.status
        if full.ok:
            assert apex.apex_height == pytest.approx(full.apex_height, abs=1e-9)
            assert apex.apex_speed == pytest.approx(full.apex_speed, abs=1e-9)
            assert apex.steps < full.steps  # the loss integrals no longer set the step size


def test_apex_map_alone_reports_failures_and_the_jacobian():
    """Independent routes: the default call's status and reason; the Jacobian of the
    default call with ``jacobian=True`` (the same variational equations, within the
    integrator tolerance as above, 1e-8 on O(1) derivatives)."""
    leg = segslip.StraightLeg(20.0)
    miss = segslip.stride(leg, 0.8, 1.6, 20.0, losses=False)
    assert miss.status == "no_touchdown" and miss.apex_height is None and not miss.ok
    assert miss.reason == segslip.stride(leg, 0.8, 1.6, 20.0).reason
    apex = segslip.stride(leg, 1.05, 1.6, 25.0, losses=False, jacobian=True)
    full = segslip.stride(leg, 1.05, 1.6, 25.0, jacobian=True)
    assert np.allclose(apex.jacobian, full.jacobian, rtol=0, atol=1e-8)
    assert apex.to_dict()["status"] == "ok"
    with pytest.raises(ValueError, match="losses=False"):
        segslip.stride(leg, 1.05, 1.6, 25.0, losses=False, trajectory=True)
    with pytest.raises(ValueError, match="losses must be True or False"):
        segslip.stride(leg, 1.05, 1.6, 25.0, losses="no")


def test_result_record_fills_every_field():
    """Independent route: the dataclass's own field list (the fast constructor must set
    every field, or reading one would fail)."""
    import dataclasses

    result = segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 25.0)
    assert set(vars(result)) == {f.name for f in dataclasses.fields(result)}
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.apex_height = 0.0
