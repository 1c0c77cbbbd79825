"""Compiled stride vs the scipy reference backend over drawn legs and apex states.

The reference integrates the same equations with scipy's own DOP853 and event
location at rtol = atol = 1e-12 (an independent integrator and root finder)."""

import math

import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as hs

from segslip import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg, stride

stiffness = hs.floats(8.0, 60.0)
zeta = hs.floats(0.0, 0.3)
ratio = hs.floats(0.4, 2.5)
knee = hs.floats(60.0, 150.0)
placement = hs.floats(0.1, 1.0)

legs = hs.one_of(
    hs.builds(StraightLeg, stiffness, damping_ratio=zeta),
    hs.builds(LinearKneeLeg, stiffness, ratio, knee, attachment=hs.tuples(placement, placement), damping_ratio=zeta,
              normalization=hs.sampled_from(["touchdown", "knee"]), damping=hs.sampled_from(["reflected", "knee"])),
    hs.builds(RotationalKneeLeg, stiffness, ratio, knee, damping_ratio=zeta,
              normalization=hs.sampled_from(["touchdown", "knee"]), damping=hs.sampled_from(["reflected", "knee"])),
)
grounds = hs.builds(Ground, hs.floats(20.0, 300.0), hs.floats(0.1, 1.0))

# the bars: next apex to 1e-9 absolute, losses to 1e-7 relative
APEX_TOL = 1e-9
LOSS_RTOL = 1e-7


def _event_time(result) -> float:
    """The stance time at which a failed stride ended, from its reason text."""
    return float(result.reason.rsplit("at stance time ", 1)[1].rstrip(")"))


def _near_a_status_boundary(result) -> bool:
    """Liftoff with vertical or forward speed within 1e-7 of zero: the two backends may
    then legitimately disagree on which side of the boundary the stride falls."""
    lift = result.liftoff
    return lift is not None and (abs(lift["yd"]) < 1e-7 or abs(lift["xd"]) < 1e-7)


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(leg=legs, ground=grounds, drop=hs.floats(0.005, 0.4), speed=hs.floats(0.3, 4.0), angle=hs.floats(5.0, 40.0))
def test_compiled_matches_scipy(leg, ground, drop, speed, angle):
    """Route: scipy's solve_ivp (DOP853, its own event location) on the same equations, for
    the status, the apex, the times, the derived outputs (stride length, minimum leg length
    and knee angle, peak force, mobility integral), the losses, and the time at which a
    failed stride ended."""
    height = math.cos(math.radians(angle)) + drop  # apex above the touchdown height
    fast = stride(leg, height, speed, angle, ground)
    reference = stride(leg, height, speed, angle, ground, backend="scipy")
    assume(not _near_a_status_boundary(fast) and not _near_a_status_boundary(reference))
    assert fast.status == reference.status
    event(fast.status)
    if fast.apex_height is None:  # ended on an event (losses_exceed_energy keeps its numbers: compared below)
        if fast.status != "no_touchdown":
            # both locate the terminal event on their dense output to ~1e-12 in time; the
            # state error there (~1e-11) shifts it by about that over the event's rate
            assert _event_time(fast) == pytest.approx(_event_time(reference), abs=1e-8)
        return
    for key in ("stride_length", "min_leg_length"):
        assert abs(getattr(fast, key) - getattr(reference, key)) <= APEX_TOL, key
    # F is Lipschitz in l with constant ~ the stiffness (<= ~200 here): 1e-9 in l -> 2e-7 in F
    assert fast.peak_force == pytest.approx(reference.peak_force, rel=1e-9, abs=2e-7)
    if fast.min_knee_angle_deg is not None:
        # acos' = 1/sin(phi); phi stays > 10 deg in stance here: 1e-9 in l -> ~1e-6 deg
        assert fast.min_knee_angle_deg == pytest.approx(reference.min_knee_angle_deg, abs=1e-5)
        assert fast.stance_mobility_integral == pytest.approx(reference.stance_mobility_integral, rel=LOSS_RTOL)
    assert abs(fast.apex_height - reference.apex_height) <= APEX_TOL
    assert abs(fast.apex_speed - reference.apex_speed) <= APEX_TOL
    assert math.isclose(fast.stance_time, reference.stance_time, rel_tol=0, abs_tol=APEX_TOL)
    for key in ("leg_loss", "ground_damping_loss", "ground_loss", "cost_of_locomotion"):
        a, b = getattr(fast, key), getattr(reference, key)
        # losses below 1e-14 are rounding-level (e.g. zeta = 0): compare absolutely there
        assert math.isclose(a, b, rel_tol=LOSS_RTOL, abs_tol=1e-14), (key, a, b)
    # the energy left in the ground at liftoff, rg lg(Ts)^2/2, is a residual that can be
    # 1e-4 of the ground loss it belongs to; it is held to the bar relative to that loss
    assert abs(fast.ground_stored - reference.ground_stored) <= LOSS_RTOL * reference.ground_loss + 1e-14


@given(leg=legs, drop=hs.floats(0.005, 0.4), speed=hs.floats(0.8, 4.0), angle=hs.floats(5.0, 35.0))
def test_passive_map_conserves_energy(leg, drop, speed, angle):
    """Route: conservation of E = xd^2/2 + y by the passive map (docs/model.md)."""
    height = math.cos(math.radians(angle)) + drop  # apex above the touchdown height
    result = stride(leg, height, speed, angle)
    event(result.status)
    assume(result.ok)
    # the bar for |E_next - E|
    assert abs(0.5 * result.apex_speed**2 + result.apex_height - (0.5 * speed**2 + height)) <= 1e-10
