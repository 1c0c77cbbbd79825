"""``actuated_stride``'s ``no_liftoff`` outcome from a constructed case, on both of its
integrators (the compiled one and scipy's Radau).

Independent route: the damped linear oscillator in closed form. A vertical drop
(speed 0, touchdown angle 0) onto a straight leg whose damper acts back on the hip (the
actuated model) with damping ratio zeta >= 1 is critically or over-damped: the leg
length approaches its static equilibrium l* = 1 - 1/r monotonically after at most one
crossing of l*, so it never returns to l = 1 and the contact force never falls to zero:
the stance cannot end. The ground here is 100 times stiffer than the leg: in series it
moves the effective stiffness and damping by ~1 %, so at zeta = 1 the motion may be
very slightly under-damped, whose one overshoot beyond l* is below e^-20 of the drop's
amplitude, far short of the 1/r it would need to reach l = 1 again. (The passive stride,
whose damper does not act back, bounces.)
"""

from __future__ import annotations

import pytest

import segslip
from segslip import cost


@pytest.mark.parametrize("integrator", ["compiled", "radau"])
@pytest.mark.parametrize("damping_ratio", [1.0, 2.0])
def test_an_overdamped_vertical_drop_never_lifts_off(integrator, damping_ratio):
    """Route: the closed-form argument above (zeta >= 1, no actuator: gain u = 0)."""
    leg = segslip.StraightLeg(20.0, damping_ratio=damping_ratio)
    ground = segslip.Ground(100.0, 0.5)  # a damped ground (the actuated model needs bg > 0)
    result = cost.actuated_stride(leg, 1.05, 0.0, 0.0, 0.0, ground, integrator=integrator)
    assert result.status == segslip.Status.NO_LIFTOFF.value
    assert "time bound" in result.reason and not result.ok
    assert result.apex_height is None and result.stride_length is None and result.total_loss is None
    # the passive stride of the same leg and apex is lossless in its dynamics: it lifts off
    # vertically and reports no forward motion as bouncing back (not no_liftoff)
    assert segslip.stride(leg, 1.05, 0.0, 0.0).status != segslip.Status.NO_LIFTOFF.value
