"""The fast ``fixed_point`` (first-gait search) finds the smallest root.

Independent route: an exhaustive fine scan written here, on the public ``stride()`` alone
(no solver code): the residual h' - h of the apex map (``losses=False``) on a fine grid of
the unknown, every sign change refined by ``scipy.optimize.brentq`` on the full stride,
and every failure boundary bisected toward the failure for a root beside it. The smallest
root it finds is the gait ``fixed_point`` must return. Drawn legs can put a root in a
window of completing strides narrower than a grid step of the thorough 181-point search
(e.g. 0.2 deg between liftoff_descending and leg_folded); there the fast route
must return what that search returns (the root ``fixed_point`` returned before it).
Near a collapse (the knee folded to ~0.03 deg) the apex height carries a rounding noise of
a few 1e-12 whatever the tolerances, so h' - h may not reach the solver's bound at any
angle the iteration visits; ``fixed_point`` must then say ``not_converged`` at the fine
scan's root, and h' - h at the angles within FLOOR_ULPS ulps of that root (measured here)
must exceed the bound too.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as hs
from scipy.optimize import brentq

import segslip
from segslip._core import fixedpoint as fpc

FINE_POINTS = 1200  # 0.075 deg over 0-90 deg: far finer than the solver's 16-point scan
BOUNDARY_HALVINGS = 30
# rounding floor of h' - h near a collapse: measured 5.4e-12 to 9.1e-12 peak (std ~2.7e-12)
# over +-100 ulps of the angle at RotationalKneeLeg(10.0625, 1.38671875, 113.4375), 2.328125,
# 1.0, the same at rtol 1e-9 to 1e-13 (rounding, not truncation); a jump of h' - h across
# zero (no root) leaves residuals of the grid's size (>= 1e-6): 1e-10 separates the two
ROUNDING_FLOOR = 1e-10
# angles either side of the fine scan's root where the floor is measured: 20 ulps move
# h' - h by slope * 20 ulp ~ 300 * 20 * 1.1e-16 ~ 7e-13 at these roots, a band inside the
# noise Newton's last iterates visit
FLOOR_ULPS = 20
# both routes solve h'(angle) = h on the same full stride to |h' - h| <= 1e-12 with a
# slope dr/d(angle) of order 1 per radian, so their angles agree to ~1e-12 rad; brentq's
# xtol is 1e-14 rad: 1e-8 deg is a wide margin above both
ANGLE_TOL_DEG = 1e-8


def _residual(leg, height, speed, angle_deg, losses=False):
    result = segslip.stride(leg, height, speed, angle_deg, losses=losses)
    return result.apex_height - height if result.apex_height is not None else math.nan  # the apex, ok or not


def smallest_root_by_fine_scan(leg, height, speed):
    """The smallest touchdown angle [deg] with h' = h (speed > 0 forward), or None."""
    lowest = math.degrees(math.acos(height)) + 1e-6 if height < 1.0 else 1e-5
    angles = np.linspace(lowest, 90.0 - 1e-5, FINE_POINTS)
    values = [_residual(leg, height, speed, a) for a in angles]

    def full(angle):
        value = _residual(leg, height, speed, angle, losses=True)
        return value

    for i in range(FINE_POINTS - 1):
        r0, r1 = values[i], values[i + 1]
        if math.isfinite(r0) and math.isfinite(r1):
            if (r0 < 0.0) != (r1 < 0.0):
                return brentq(full, angles[i], angles[i + 1], xtol=1e-14, rtol=1e-15)
        elif math.isfinite(r0) != math.isfinite(r1):
            ok, bad = (angles[i], angles[i + 1]) if math.isfinite(r0) else (angles[i + 1], angles[i])
            r_ok = r0 if math.isfinite(r0) else r1
            edge = ok
            for _ in range(BOUNDARY_HALVINGS):
                middle = 0.5 * (edge + bad)
                value = _residual(leg, height, speed, middle)
                if math.isfinite(value):
                    if (value < 0.0) != (r_ok < 0.0):
                        lo, hi = sorted((ok, middle))
                        return brentq(full, lo, hi, xtol=1e-14, rtol=1e-15)
                    edge = middle
                else:
                    bad = middle
    return None


def _same(angle, other):
    if angle is None or other is None:
        return angle is None and other is None
    return abs(angle - other) <= ANGLE_TOL_DEG


def _check(leg, speed, height, strict=True):
    """The fast route returns the fine scan's smallest root. ``strict=False`` allows two
    exceptions, each checked against the fine scan:

    - ``fixed_point`` says not_converged at the fine scan's root (within ANGLE_TOL_DEG)
      because h' - h there has a rounding floor above the solver's bound: the largest
      |h' - h| at the angles within FLOOR_ULPS ulps of that root (strides run here) must
      exceed the bound, be at least the residual ``fixed_point`` reports (its best
      iterate lies in that noise), and stay below ROUNDING_FLOOR (a floor, not a jump
      across zero);
    - the thorough 181-point search (the route before the fast one) misses that root
      too -- a window of completing strides narrower than its grid step, next to a
      collapse -- and the fast route returns what the thorough search returns."""
    expected = smallest_root_by_fine_scan(leg, height, speed)
    found = segslip.fixed_point(leg, speed=speed, height=height)
    # a root whose stride is not physical (losses above the energy) is still the apex map's root
    angle = found.touchdown_angle_deg if found.ok or found.status == "losses_exceed_energy" else None
    if _same(angle, expected):
        return "agrees with the fine scan"
    assert not strict, (leg, speed, height, expected, angle, found.reason)
    if found.status == "not_converged" and _same(found.touchdown_angle_deg, expected):
        step = math.ulp(expected)
        floor = max(abs(_residual(leg, height, speed, expected + k * step, losses=True))
                    for k in range(-FLOOR_ULPS, FLOOR_ULPS + 1))
        assert fpc.RESIDUAL_TOL < floor <= ROUNDING_FLOOR, (leg, speed, height, expected, floor)
        assert found.residual <= floor, (leg, speed, height, floor, found.reason)
        return "not_converged at the fine scan's root: a rounding floor above the bound"
    thorough = segslip.fixed_points(leg, speed=speed, height=height)
    previous = thorough[0].touchdown_angle_deg if thorough else None
    assert not _same(previous, expected), (leg, speed, height, expected, angle)
    assert _same(angle, previous), (leg, speed, height, previous, angle)
    return "agrees with the thorough search"


@pytest.mark.parametrize("leg,speed,height", [
    # the rotational knee at phi0 = 134 deg: h' - h jumps from -0.68 to +0.90 within 1 deg of
    # the hip_hits_ground boundary (tests/gaits/test_gaits.py regression)
    (segslip.RotationalKneeLeg(20.0, 1.0, 134.0, damping_ratio=0.1), 1.6, 1.05),
    (segslip.RotationalKneeLeg(20.0, 1.0, 136.0, damping_ratio=0.1), 1.6, 1.05),
    (segslip.RotationalKneeLeg(20.0, 1.0, 150.0), 1.6, 1.05),  # no gait (docs/model.md)
    (segslip.StraightLeg(20.0), 1.6, 1.05),
    (segslip.StraightLeg(20.0), 0.2, 0.95),  # no gait: the hip hits the ground
    (segslip.StraightLeg(20.0), 0.5, 1.0),  # bounce-back roots only (tests/gaits/test_gaits.py)
    (segslip.LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6)), 1.6, 1.05),
    (segslip.LinearKneeLeg(20.0, 1.3, 100.0, attachment=(0.3, 0.7)), 2.4, 1.15),
])
def test_fast_fixed_point_is_the_smallest_root_of_a_fine_scan(leg, speed, height):
    _check(leg, speed, height)


def smallest_height_by_fine_scan(leg, angle, energy):
    """The smallest apex height with h' = h at fixed energy and touchdown angle [deg]
    (speed = sqrt(2 (E - h))), and how many sign changes the fine grid sees; sign changes
    refined by brentq on the full stride, failure boundaries bisected for a root beside
    them."""
    def residual(h, losses=False):
        result = segslip.stride(leg, h, math.sqrt(max(2.0 * (energy - h), 0.0)), angle, losses=losses)
        return result.apex_height - h if result.apex_height is not None else math.nan  # the apex, ok or not

    heights = np.linspace(math.cos(math.radians(angle)) + 1e-9, energy - 1e-9, FINE_POINTS)
    values = [residual(h) for h in heights]
    roots = []
    for i in range(FINE_POINTS - 1):
        r0, r1 = values[i], values[i + 1]
        if math.isfinite(r0) and math.isfinite(r1):
            if (r0 < 0.0) != (r1 < 0.0):
                roots.append(brentq(lambda h: residual(h, True), heights[i], heights[i + 1], xtol=1e-15))
        elif math.isfinite(r0) != math.isfinite(r1):
            ok, bad = (heights[i], heights[i + 1]) if math.isfinite(r0) else (heights[i + 1], heights[i])
            r_ok, edge = (r0 if math.isfinite(r0) else r1), ok
            for _ in range(2 * BOUNDARY_HALVINGS):
                middle = 0.5 * (edge + bad)
                value = residual(middle)
                if not math.isfinite(value):
                    bad = middle
                elif (value < 0.0) != (r_ok < 0.0):
                    roots.append(brentq(lambda h: residual(h, True), *sorted((ok, middle)), xtol=1e-15))
                    break
                else:
                    edge = middle
    return (min(roots) if roots else None), len(roots)


@pytest.mark.parametrize("leg,angle,energy,count", [
    # two gaits at E = 2.33, 24 deg (tests/gaits/test_gaits.py)
    (segslip.StraightLeg(20.0), 24.0, 2.33, 2),
    # the first root 7e-6 above the touchdown height, beside the no-stride region (a drawn
    # case of tests/property/test_gaits_properties.py): ten halvings of the coarse grid
    # step do not reach it, the secant-guided extra halvings do
    (segslip.LinearKneeLeg(18.25, 1.0, 110.0, attachment=(0.4, 0.6)), 23.5, 3.5, 2),
])
def test_energy_mode_returns_the_lowest_root_of_a_fine_scan(leg, angle, energy, count):
    """Independent route: the fine scan over the apex height at that energy (written
    here). |h' - h| <= 1e-12 on both routes and dG/dh = eig - 1 is at least of order 1
    here, so the heights agree within 1e-10."""
    lowest, found_count = smallest_height_by_fine_scan(leg, angle, energy)
    assert found_count == count
    found = segslip.fixed_point(leg, touchdown_angle=angle, energy=energy, count_solutions=True)
    assert found.apex_height == pytest.approx(lowest, abs=1e-10)
    assert found.n_solutions == count


LEGS = hs.one_of(
    hs.builds(segslip.StraightLeg, hs.floats(10.0, 40.0)),
    hs.builds(lambda k, ratio, phi0: segslip.LinearKneeLeg(k, ratio, phi0),
              hs.floats(10.0, 40.0), hs.floats(0.7, 1.4), hs.floats(70.0, 150.0)),
    hs.builds(lambda k, ratio, phi0: segslip.RotationalKneeLeg(k, ratio, phi0),
              hs.floats(10.0, 40.0), hs.floats(0.7, 1.4), hs.floats(70.0, 145.0)),
)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(leg=LEGS, speed=hs.floats(0.6, 3.0), height=hs.floats(0.95, 1.3))
def test_fast_fixed_point_matches_a_fine_scan_over_drawn_legs_and_gaits(leg, speed, height):
    event(_check(leg, speed, height, strict=False))


def test_a_root_at_a_rounding_floor_near_the_bound_converges():
    """A drawn case near a collapse (knee folded to 0.046 deg at the root, 56.42 deg):
    h' - h scatters by +-5e-12 between neighbouring angles (ulps apart); the safeguarded
    Newton passed |h' - h| = 1.5e-13 and used to end on its last iterate, 2.7e-12,
    not_converged. It returns its best iterate now; the fine scan's root (brentq, here)
    is the independent route (ANGLE_TOL_DEG: both within the noise band of ~1e-14 rad)."""
    assert _check(segslip.RotationalKneeLeg(10.0625, 1.390625, 113.5), 2.328125, 1.0) == "agrees with the fine scan"


def test_a_root_below_a_rounding_floor_above_the_bound():
    """Near a collapse (knee folded to ~0.03 deg) h' - h scatters by up to ~9e-12 between
    neighbouring angles (rounding: the same at rtol 1e-9 to 1e-13), so whether an iterate
    reaches 1e-12 is a draw from that noise. Here (found beside the drawn knees above)
    the solver's best iterate had 1.5e-12, not_converged. Either outcome must pass the
    lenient check: the fine scan's root, ok, or not_converged there with a floor above
    the bound measured by strides within FLOOR_ULPS of it (the independent route)."""
    leg = segslip.RotationalKneeLeg(10.0625, 1.39, 113.60000000000001)  # (113.6 converges: a noise draw)
    assert _check(leg, 2.328125, 1.0, strict=False) in (
        "agrees with the fine scan", "not_converged at the fine scan's root: a rounding floor above the bound")


def test_a_root_in_a_window_narrower_than_the_thorough_grid():
    """A drawn case (rotational knee, 0.2 deg of completing strides between
    liftoff_descending and leg_folded): the fine scan finds the root at ~64.96
    deg, the thorough search does not, and the fast route returns what that search
    returns (no gait). Recorded so that a better search shows up here."""
    leg = segslip.RotationalKneeLeg(22.676225127067063, 0.906794005193813, 122.08827081827752)
    assert _check(leg, 2.884113409966886, 1.0037290223876085, strict=False) == "agrees with the thorough search"
