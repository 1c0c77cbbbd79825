"""Every named failure outcome of the gait, passive-check and actuated-stride APIs from a
constructed case whose outcome is known beforehand (docs/model.md: a numerical failure is
a result with a named status and reason, never a crash, never a silent NaN)."""

import math

import pytest
from scipy.optimize import brentq

import segslip
from segslip import cost, gaits
from segslip._core import fixedpoint as fpc
from segslip.stride_map import Tolerances


def test_fixed_point_not_converged_when_the_integrator_drifts_more_than_the_bound():
    """Route: conservation of energy. At rtol = 1e-6 one stride's energy error (measured
    here on the apex map) exceeds SPEED_MISMATCH_TOL, so no root can satisfy the speed
    condition and the solver must say ``not_converged``, naming both bounds.

    Validation now refuses loss tolerances this loose (they make the ground loss wrong
    by ~1e-2), so the record is built past it, as the core-level tests reach
    ``leg_overextended``: the solver's own not_converged path is what is tested."""
    loose = object.__new__(Tolerances)
    for name, value in {"rtol": 1e-6, "atol": 1e-6, "loss_rtol": 1e-6, "loss_atol": 1e-6}.items():
        object.__setattr__(loose, name, value)
    leg = segslip.StraightLeg(20.0)
    drift = segslip.stride(leg, 1.05, 1.6, 25.0, tolerances=loose)
    assert abs(0.5 * drift.apex_speed**2 + drift.apex_height - (0.5 * 1.6**2 + 1.05)) > fpc.SPEED_MISMATCH_TOL
    point = gaits.fixed_point(leg, speed=1.6, height=1.05, tolerances=loose)
    assert point.status == segslip.Status.NOT_CONVERGED.value
    assert f"(bound {fpc.SPEED_MISMATCH_TOL:g})" in point.reason and "speed mismatch" in point.reason
    assert not point.ok


def test_passive_check_not_converged_below_the_rounding_floor():
    """Route: a periodicity tolerance of 1e-30 is below double-precision rounding of an
    apex state of order 1 (~1e-16), so the actuated gait cannot meet it."""
    leg = segslip.StraightLeg(20.0, damping_ratio=0.05)
    result = cost.passive_check(leg, 1.6, 1.05, tolerance=1e-30)
    assert result.status == segslip.Status.NOT_CONVERGED.value
    assert "did not become periodic" in result.reason
    assert result.actuated_cost is None and result.relative_error is None
    assert result.passive_cost is not None  # the passive side was found


def test_passive_check_without_a_passive_gait():
    """Route: docs/model.md: a touchdown-normalised rotational knee at phi0 = 150 deg and
    r = 20 has no running fixed point."""
    result = cost.passive_check(segslip.RotationalKneeLeg(20.0, 1.0, 150.0), 1.6, 1.05)
    assert result.status == segslip.Status.NO_FIXED_POINT.value and result.passive_cost is None


def _vertical_hip_ground_time(r: float, height: float) -> float:
    """Undamped vertical drop on a straight leg: y'' = r (1 - y) - 1 from y = 1,
    y' = -sqrt(2 (height - 1)); y(t) = 1 - 1/r + cos(w t)/r + y'(0) sin(w t)/w; first y = 0."""
    w = math.sqrt(r)
    v0 = -math.sqrt(2.0 * (height - 1.0))

    def y(t):
        return 1.0 - 1.0 / r + math.cos(w * t) / r + v0 * math.sin(w * t) / w

    times = [k * 1e-3 for k in range(1, int(2 * math.pi / w / 1e-3))]
    end = next(t for t in times if y(t) < 0.0)  # first sign change on a 1e-3 grid
    return brentq(y, end - 1e-3, end, xtol=1e-14)


def _stance_time_in(reason: str) -> float:
    return float(reason.rsplit("at stance time ", 1)[1].rstrip(")"))


def test_hip_hits_ground_at_the_closed_form_time():
    """Route: the closed-form vertical oscillator (above): a leg of r = 2 stores at most
    r/2 = 1 < 2 (the fall energy from 3 to 1, plus 1 to reach the ground)."""
    r, height = 2.0, 3.0
    passive = segslip.stride(segslip.StraightLeg(r, damping_ratio=0.0), height, 0.0, 0.0)
    assert passive.status == "hip_hits_ground"
    # the reason prints 6 significant digits (the event itself is located to ~1e-12)
    assert _stance_time_in(passive.reason) == pytest.approx(_vertical_hip_ground_time(r, height), rel=1e-6)
    actuated = cost.actuated_stride(segslip.StraightLeg(r, damping_ratio=0.0), height, 0.0, 0.0, 0.0,
                                    segslip.Ground(1e4, 1.0))
    assert actuated.status == "hip_hits_ground" and actuated.apex_height is None
    # a ground 1e4 times stiffer than the leg deflects by ~F/rg ~ 1e-4: the time moves ~1e-4 relative
    assert _stance_time_in(actuated.reason) == pytest.approx(_vertical_hip_ground_time(r, height), rel=1e-3)


ACTUATED_CASES = [
    # (leg, height, speed, angle [deg], status, why the outcome is known)
    (segslip.StraightLeg(20.0), 0.8, 1.6, 30.0, "no_touchdown", "apex 0.8 < cos 30 deg = 0.866"),
    (segslip.LinearKneeLeg(2.0, 2.0, 110.0, attachment=(0.5, 0.5)), 3.0, 0.0, 0.0, "leg_folded",
     "a soft knee leg of unequal segments reaches l = |l1 - l2| > 0 before the hip reaches y = 0"),
    (segslip.StraightLeg(20.0), 1.05, 1.6, 60.0, "liftoff_descending",
     "a 60 deg touchdown at speed 1.6 vaults the hip over and down before the leg is free"),
    (segslip.StraightLeg(20.0, damping_ratio=0.0), 1.2, 0.0, 20.0, "bounces_backward",
     "no forward speed and the foot ahead: the leg pushes the hip backward"),
]


@pytest.mark.parametrize("leg,height,speed,angle,status,why", ACTUATED_CASES, ids=[c[4] for c in ACTUATED_CASES])
def test_actuated_stride_failures_are_named(leg, height, speed, angle, status, why):
    """Route: each case's outcome follows from the physics stated in ``why``; the passive
    stride of the same apex fails the same way (the actuator and the small losses do not
    change which event comes first in these cases)."""
    result = cost.actuated_stride(leg, height, speed, angle, 0.2)
    assert result.status == status, why
    assert result.reason and not result.ok and result.total_loss is None and result.stride_length is None
    assert segslip.stride(leg, height, speed, angle).status == status


def test_actuated_stride_rejects_a_ground_without_damper():
    """Route: the massless junction of the actuated model needs bg > 0 (docs/model.md)."""
    with pytest.raises(ValueError, match="ground damping_ratio"):
        cost.actuated_stride(segslip.StraightLeg(20.0), 1.05, 1.6, 25.0, 0.1, segslip.Ground(100.0, 0.0))
