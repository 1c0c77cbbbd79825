"""The compiled core against the scipy reference backend, which has its own force laws
(complex-step derivatives of each spring's potential through the law of cosines), its
own leg constants, events, integrator and event location. Rows B1-B3 of
docs/validation.md."""

import math

import numpy as np
from _page import check_row

from segslip import LinearKneeLeg, RotationalKneeLeg, StraightLeg, gaits, stride
from segslip.stride_map._reference import reference_leg

LEGS = [StraightLeg(20.0), LinearKneeLeg(20.0, 1.0, 110.0), RotationalKneeLeg(20.0, 1.0, 110.0),
        LinearKneeLeg(400.0, 0.6, 95.0, attachment=(0.8, 0.2), damping="knee", normalization="knee"),
        RotationalKneeLeg(15.0, 1.7, 125.0, damping="knee", normalization="knee")]


def test_force_laws_agree():
    """B1: the core's closed-form force laws and spring constants against the
    reference's potentials (relative difference over lengths and legs)."""
    worst = 0.0
    for leg in LEGS:
        model = reference_leg(leg)
        low = max(leg.feasible_range[0], 0.4)
        for l in np.linspace(low + 1e-3, 1.0, 30):
            scale = max(abs(leg.force(float(l))), 1.0)
            worst = max(worst, abs(leg.force(float(l)) - model.force(float(l))) / scale)
        worst = max(worst, abs(model.spring / leg.spring_constant - 1.0))
        if leg.damper_coefficient > 0:
            worst = max(worst, abs(model.damper / leg.damper_coefficient - 1.0))
    check_row("B1", worst)


def test_strides_agree():
    """B2: next apex (absolute) and leg and ground losses (relative), compiled vs scipy,
    on five legs at one running apex."""
    apex_diff = loss_diff = 0.0
    for leg in LEGS:
        a = stride(leg, 1.05, 1.6, 25.0)
        b = stride(leg, 1.05, 1.6, 25.0, backend="scipy")
        assert a.ok and b.ok
        apex_diff = max(apex_diff, abs(a.apex_height - b.apex_height), abs(a.apex_speed - b.apex_speed))
        for key in ("leg_loss", "ground_loss"):
            loss_diff = max(loss_diff, abs(getattr(a, key) / getattr(b, key) - 1.0))
    check_row("B2", apex_diff, loss_diff)


def test_fixed_points_agree():
    """B3: the default gait (speed 1.6, height 1.05) of the three default legs, found by
    the compiled Newton solver and by the scipy backend with brentq."""
    worst = 0.0
    for leg in LEGS[:3]:
        fast = gaits.fixed_point(leg, speed=1.6, height=1.05)
        slow = gaits.fixed_point(leg, speed=1.6, height=1.05, backend="scipy")
        worst = max(worst, abs(fast.touchdown_angle_deg - slow.touchdown_angle_deg))
    check_row("B3", worst)
