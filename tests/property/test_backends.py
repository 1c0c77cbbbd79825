"""Compiled stride vs the scipy reference backend over drawn legs and apex states.

The reference integrates the same equations with scipy's own DOP853 and event
location at rtol = atol = 1e-12 (an independent integrator and root finder)."""

import math

from hypothesis import HealthCheck, assume, given, settings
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


def _near_a_status_boundary(result) -> bool:
    """Liftoff with vertical or forward speed within 1e-7 of zero: the two backends may
    then legitimately disagree on which side of the boundary the stride falls."""
    lift = result.liftoff
    return lift is not None and (abs(lift["yd"]) < 1e-7 or abs(lift["xd"]) < 1e-7)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(leg=legs, ground=grounds, drop=hs.floats(0.005, 0.4), speed=hs.floats(0.3, 4.0), angle=hs.floats(5.0, 40.0))
def test_compiled_matches_scipy(leg, ground, drop, speed, angle):
    height = math.cos(math.radians(angle)) + drop  # apex above the touchdown height
    fast = stride(leg, height, speed, angle, ground)
    reference = stride(leg, height, speed, angle, ground, backend="scipy")
    assume(not _near_a_status_boundary(fast) and not _near_a_status_boundary(reference))
    assert fast.status == reference.status
    if not fast.ok:
        return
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


@settings(max_examples=25, deadline=None)
@given(leg=legs, height=hs.floats(0.9, 1.4), speed=hs.floats(0.3, 4.0), angle=hs.floats(5.0, 40.0))
def test_passive_map_conserves_energy(leg, height, speed, angle):
    result = stride(leg, height, speed, angle)
    assume(result.ok)
    # the bar for |E_next - E|
    assert abs(0.5 * result.apex_speed**2 + result.apex_height - (0.5 * speed**2 + height)) <= 1e-10
