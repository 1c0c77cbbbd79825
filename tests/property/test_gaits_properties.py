"""Properties of the fixed-point solver over random legs and gaits (hypothesis, small).

Independent routes: the stride maps every reported gait to itself; energy
conservation; the batch row result does not depend on its neighbours."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as stg

from segslip import Ground, LinearKneeLeg, StraightLeg, stride
from segslip import gaits
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

stiffnesses = stg.floats(10.0, 40.0)
speeds = stg.floats(0.8, 3.0)
heights = stg.floats(0.95, 1.3)


@settings(max_examples=25, deadline=None)
@given(stiffness=stiffnesses, speed=speeds, height=heights)
def test_every_angle_root_is_a_forward_gait_that_maps_to_itself(stiffness, speed, height):
    leg = StraightLeg(stiffness)
    points = gaits.fixed_points(leg, speed=speed, height=height, scan_points=61)
    angles = [p.touchdown_angle_deg for p in points]
    assert angles == sorted(angles) and len(set(angles)) == len(angles)
    for point in points:
        result = stride(leg, height, speed, point.touchdown_angle_deg)
        assert result.ok
        # issue bar 1e-11 for "maps to itself", both components (so next speed = +speed)
        assert abs(result.apex_height - height) <= 1e-11
        assert abs(result.apex_speed - speed) <= 1e-11
        assert result.stride_length > 0.0
    if not points:
        assert gaits.fixed_point(leg, speed=speed, height=height, scan_points=61).reason


@settings(max_examples=20, deadline=None)
@given(stiffness=stiffnesses, angle=stg.floats(15.0, 30.0), energy=stg.floats(1.5, 3.5))
def test_energy_mode_roots_keep_the_energy(stiffness, angle, energy):
    leg = LinearKneeLeg(stiffness, 1.0, 110.0, attachment=(0.4, 0.6))
    for point in gaits.fixed_points(leg, touchdown_angle=angle, energy=energy, scan_points=61):
        assert point.energy == energy or abs(point.energy - energy) <= 1e-12  # closed form v = sqrt(2 (E - h))
        result = stride(leg, point.apex_height, point.apex_speed, angle)
        assert abs(result.apex_height - point.apex_height) <= 1e-11  # the self-map bar
        assert (abs(point.eigenvalue) < 1.0) == point.stable


@settings(max_examples=20, deadline=None)
@given(stiffness=stg.lists(stiffnesses, min_size=2, max_size=5), speed=speeds, height=heights)
def test_batch_row_does_not_depend_on_its_neighbours(stiffness, speed, height):
    params = np.array([core_parameters(StraightLeg(k), Ground(), DEFAULT_TOLERANCES, sensitivity=True)
                       for k in stiffness])
    n = len(stiffness)
    whole = gaits.fixed_point_batch(params, np.full(n, speed), np.full(n, height))
    last = gaits.fixed_point_batch(params[-1:], np.full(1, speed), np.full(1, height), parallel=False)
    for key in whole:
        assert np.array_equal(whole[key][-1:], last[key], equal_nan=True), key
    ok = whole["status"] == 0
    assert np.all(np.isfinite(whole["touchdown_angle"][ok]))
    none = whole["status"] == 100  # no_fixed_point: numbers are NaN, never made up
    assert np.all(np.isnan(whole["touchdown_angle"][none]))
    assert np.all(whole["residual"][ok] <= 1e-12)
    assert all(math.isfinite(e) for e in whole["eigenvalue"][ok])
