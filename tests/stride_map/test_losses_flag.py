"""The ``losses_exceed_energy`` flag of a stride (issue: damping ratio 10 lost 40 times
the gait's energy with status ok and no word).

Route: an identity of the model. The losses are evaluated on the passive trajectory,
which the damper does not change, and the leg damper's power is linear in its
coefficient b* = 2 zeta sqrt(r) (docs/model.md "Dampers"), so the leg loss at zeta = 10
is exactly 100 times the loss at zeta = 0.1; the gait's energy speed^2/2 + height is
computed here from the apex given.
"""

import pytest

import segslip
from segslip.stride_map import STRIDE_KEYS

APEX = (1.05, 1.6, 25.0)
ENERGY = 0.5 * APEX[1] ** 2 + APEX[0]


def test_flag_follows_the_losses_against_the_energy():
    light = segslip.stride(segslip.StraightLeg(20.0, damping_ratio=0.1), *APEX)
    heavy = segslip.stride(segslip.StraightLeg(20.0, damping_ratio=10.0), *APEX)
    # same trajectory, damper 100x: equal to the loss block's relative accuracy (1e-9)
    assert heavy.leg_loss == pytest.approx(100.0 * light.leg_loss, rel=1e-8)
    assert light.leg_loss + light.ground_loss < ENERGY and light.losses_exceed_energy is False
    assert heavy.leg_loss + heavy.ground_loss > ENERGY and heavy.losses_exceed_energy is True
    assert heavy.to_dict()["losses_exceed_energy"] is True and "losses_exceed_energy" in STRIDE_KEYS


def test_flag_is_none_without_losses():
    failed = segslip.stride(segslip.StraightLeg(20.0), 0.5, 1.6, 25.0)  # apex below touchdown
    assert failed.status == "no_touchdown" and failed.losses_exceed_energy is None


@pytest.mark.parametrize("name, value", [("loss_rtol", 1e-4), ("loss_atol", 1e-6), ("rtol", 1e-2)])
def test_tolerances_that_spoil_the_losses_are_refused(name, value):
    """Route: measured accuracy (``Tolerances`` docstring): at loss_rtol 1e-4 the ground
    loss is off by 6e-4, at loss_atol 1e-6 by 1.4e-2, so both are refused by name."""
    with pytest.raises(ValueError, match=name):
        segslip.Tolerances(**{name: value})
