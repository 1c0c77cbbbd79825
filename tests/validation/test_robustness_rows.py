"""Robustness rows of docs/validation.md (docs/model.md "Viability", "Robustness of one
gait", "Robustness in design").

Independent routes: loops of public ``segslip.stride`` calls written here (the lossless
apex map, ``losses=False``), not the kernel's batch nor the bisection's own runs; the
p1 = p2 identity of the linear knee leg (its spring is then a straight spring of the same
touchdown stiffness, docs/model.md "Legs").
"""

from __future__ import annotations

import math

import numpy as np

import segslip
from _page import check_row

GAIT = {"speed": 1.6, "height": 1.05}
LEGS = {"straight": segslip.StraightLeg(20.0), "linear-knee": segslip.LinearKneeLeg(20.0),
        "rotational-knee": segslip.RotationalKneeLeg(20.0)}


def _completed(leg, height, speed, angle_deg, strides=50):
    for k in range(strides):
        result = segslip.stride(leg, height, speed, angle_deg, losses=False)
        if result.status != "ok" or not math.isfinite(result.apex_height):
            return k
        height, speed = result.apex_height, result.apex_speed
    return strides


def test_step_tolerance_against_a_loop_of_strides():
    """R2: for each default leg, the runner stepped by max_step_down (max_step_up) keeps
    running for 50 strides of public stride calls, and fails within them at the
    bracket's failed end, at most 1e-4 l0 further."""
    inside = outside = runs = 0
    widest = 0.0
    for leg in LEGS.values():
        found = segslip.robustness(leg, **GAIT, viability=False)
        h, v, angle = found.apex_height, found.apex_speed, found.touchdown_angle_deg
        for sign, bracket in ((1.0, found.step_down_bracket), (-1.0, found.step_up_bracket)):
            inside += _completed(leg, h + sign * bracket[0], v, angle) == 50
            outside += _completed(leg, h + sign * bracket[1], v, angle) < 50
            widest = max(widest, bracket[1] - bracket[0])
            runs += 1
    # the bound 1.001e-4: the bisection stops at a bracket of at most step_tolerance = 1e-4, to rounding
    check_row("R2", inside, runs, outside, runs, widest)


def test_equal_attachments_have_the_straight_twins_kernel():
    """I8: the p1 = p2 linear knee leg (a straight spring of the same touchdown
    stiffness) has its straight twin's failure set and viability kernel, cell for cell,
    on the default grid at the default gait's energy."""
    energy = GAIT["height"] + 0.5 * GAIT["speed"] ** 2
    straight = segslip.viability(segslip.StraightLeg(20.0), energy=energy)
    twin = segslip.viability(segslip.LinearKneeLeg(20.0, 0.8, 120.0, attachment=(0.5, 0.5)), energy=energy)
    failed = int((straight.failed.values != twin.failed.values).sum())
    viable = int((straight.viable.values != twin.viable.values).sum())
    height = float(np.nanmax(np.abs(straight.next_height.values - twin.next_height.values)))
    check_row("I8", failed, viable, height)
