"""Properties of the fixed-point solver over random legs and gaits (hypothesis).

Independent routes: the stride itself maps every reported gait to itself (within the
solver's own acceptance bounds); energy conservation gives the apex speed in closed form;
the eigenvalue against a central difference of the stride's 1-D map on the energy level;
a batch row's result does not depend on its neighbours. Draws with no gait are filtered
by ``assume`` and counted with ``hypothesis.event`` (``pytest --hypothesis-show-statistics``).
The number of examples comes from the profile in tests/conftest.py (``ci`` or ``dev``).
"""

import math

import numpy as np
from hypothesis import assume, event, given
from hypothesis import strategies as stg

from segslip import Ground, LinearKneeLeg, StraightLeg, stride
from segslip import gaits
from segslip._core import fixedpoint as fpc
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

stiffnesses = stg.floats(10.0, 40.0)
speeds = stg.floats(0.8, 3.0)
heights = stg.floats(0.95, 1.3)

# The solver accepts a root when |h' - h| <= RESIDUAL_TOL (the solved condition) and
# |v' - v| <= SPEED_MISMATCH_TOL (energy drift); the re-run stride is the same
# computation at an angle converted deg <-> rad (a relative change of ~1e-16, moving the
# apex by ~1e-15), so those bounds plus 1e-13 hold exactly.
HEIGHT_BOUND = fpc.RESIDUAL_TOL + 1e-13
SPEED_BOUND = fpc.SPEED_MISMATCH_TOL + 1e-13


@given(stiffness=stiffnesses, speed=speeds, height=heights)
def test_every_angle_root_is_a_forward_gait_that_maps_to_itself(stiffness, speed, height):
    """Route: the stride run again at each reported angle returns to the same apex, with
    the same sign of speed (no bounce-back root), and the roots are distinct and sorted."""
    leg = StraightLeg(stiffness)
    points = gaits.fixed_points(leg, speed=speed, height=height, scan_points=61)
    event(f"gaits found: {len(points)}")
    assume(points)
    angles = [p.touchdown_angle_deg for p in points]
    assert angles == sorted(angles) and len(set(angles)) == len(angles)
    for point in points:
        result = stride(leg, height, speed, point.touchdown_angle_deg)
        assert result.ok
        assert abs(result.apex_height - height) <= HEIGHT_BOUND
        assert abs(result.apex_speed - speed) <= SPEED_BOUND
        assert result.stride_length > 0.0


@given(stiffness=stiffnesses, angle=stg.floats(15.0, 30.0), energy=stg.floats(1.5, 3.5))
def test_energy_mode_roots_keep_the_energy(stiffness, angle, energy):
    """Route: closed form v = sqrt(2 (E - h)) for the apex speed; the stride maps the
    gait to itself; the eigenvalue equals the central-difference slope of the stride's
    1-D map h -> h' on the energy level (docs/model.md "Return map")."""
    leg = LinearKneeLeg(stiffness, 1.0, 110.0, attachment=(0.4, 0.6))
    points = gaits.fixed_points(leg, touchdown_angle=angle, energy=energy, scan_points=61)
    event(f"gaits found: {len(points)}")
    assume(points)
    for point in points:
        h = point.apex_height
        assert point.apex_speed == math.sqrt(2.0 * (energy - h)) or \
            abs(point.apex_speed - math.sqrt(2.0 * (energy - h))) <= 1e-12  # one sqrt: rounding
        result = stride(leg, h, point.apex_speed, angle)
        assert abs(result.apex_height - h) <= HEIGHT_BOUND
        slopes = []
        for step in (2e-6, 1e-6, 5e-7):
            after = [stride(leg, h + d, math.sqrt(2.0 * (energy - h - d)), angle) for d in (step, -step)]
            assume(all(a.ok for a in after))  # a root within 2e-6 of a failure boundary
            slopes.append((after[0].apex_height - after[1].apex_height) / (2.0 * step))
        # Richardson (the step^2 error cancels) at two levels; their difference estimates the
        # extrapolation's own error, which grows where the map is steep (slopes up to ~60
        # beside a failure boundary); 1e-5 relative covers the integrator noise 1e-13/step
        coarse = (4.0 * slopes[1] - slopes[0]) / 3.0
        slope = (4.0 * slopes[2] - slopes[1]) / 3.0
        assert abs(point.eigenvalue - slope) <= 1e-5 * max(1.0, abs(slope)) + 10.0 * abs(coarse - slope)


@given(stiffness=stg.lists(stiffnesses, min_size=2, max_size=5), speed=speeds, height=heights)
def test_batch_row_does_not_depend_on_its_neighbours(stiffness, speed, height):
    """Route: the last row solved alone (serial) equals the same row in a parallel batch,
    bit for bit; rows without a gait carry NaN, never made-up numbers."""
    params = np.array([core_parameters(StraightLeg(k), Ground(), DEFAULT_TOLERANCES, sensitivity=True)
                       for k in stiffness])
    n = len(stiffness)
    whole = gaits.fixed_point_batch(params, np.full(n, speed), np.full(n, height))
    last = gaits.fixed_point_batch(params[-1:], np.full(1, speed), np.full(1, height), parallel=False)
    for key in whole:
        assert np.array_equal(whole[key][-1:], last[key], equal_nan=True), key
    ok = whole["status"] == 0
    event(f"rows with a gait: {int(ok.sum())} of {n}")
    assert np.all(np.isfinite(whole["touchdown_angle"][ok]))
    none = whole["status"] == fpc.NO_FIXED_POINT
    assert np.all(np.isnan(whole["touchdown_angle"][none]))
    assert np.all(whole["residual"][ok] <= fpc.RESIDUAL_TOL)
