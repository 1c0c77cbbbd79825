"""The model's identities and symmetries (docs/model.md "Legs", "What an independent
check found"), rows I1-I6 of docs/validation.md.

Independent routes: the law of cosines evaluated directly; the same ODE reached by two
different legs; energy conservation of the passive map."""

import math

import numpy as np
from _page import check_row

from segslip import LinearKneeLeg, RotationalKneeLeg, StraightLeg, gaits, stride

APEX = dict(height=1.05, speed=1.6, touchdown_angle=25.0)


def _apex(leg):
    result = stride(leg, **APEX)
    assert result.ok, result.reason
    return np.array([result.apex_height, result.apex_speed])


def test_spring_length_identity():
    """I1: lk^2 = (p1 - p2)(p1 l1^2 - p2 l2^2) + p1 p2 l^2 against the law of cosines
    (knee angle from l, spring length from the knee angle) over legs and lengths."""
    worst = 0.0
    for ratio, knee, p1, p2 in ((1.0, 110.0, 0.3, 0.6), (0.5, 80.0, 0.9, 0.2), (2.0, 150.0, 0.4, 0.4)):
        leg = LinearKneeLeg(20.0, ratio, knee, attachment=(p1, p2))
        l1, l2 = leg.segment_lengths
        for l in np.linspace(max(abs(l1 - l2), 0.3) + 1e-6, 1.0, 25):
            cos_phi = (l1**2 + l2**2 - l**2) / (2 * l1 * l2)
            a, c = p1 * l1, p2 * l2
            by_cosines = a * a + c * c - 2 * a * c * cos_phi
            by_identity = (p1 - p2) * (p1 * l1**2 - p2 * l2**2) + p1 * p2 * l**2
            worst = max(worst, abs(by_cosines - by_identity))
    check_row("I1", worst)


def test_equal_placement_is_a_straight_leg():
    """I2: p1 = p2 = p gives exactly the straight leg of stiffness p^2 rk (the same ODE
    on different step sequences: the page's bound)."""
    worst = 0.0
    for p, rk in ((0.5, 80.0), (0.8, 25.0)):
        for ratio, knee in ((1.0, 110.0), (0.5, 80.0), (2.0, 150.0)):
            knee_leg = LinearKneeLeg(rk, ratio, knee, attachment=(p, p), normalization="knee")
            worst = max(worst, float(np.max(np.abs(_apex(knee_leg) - _apex(StraightLeg(p * p * rk))))))
    check_row("I2", worst)


def test_rotational_leg_inverse_ratio_symmetry():
    """I3: the rotational leg is unchanged under lambda -> 1/lambda (the knee sees only
    the product l1 l2 and l1^2 + l2^2)."""
    rotational = max(float(np.max(np.abs(_apex(RotationalKneeLeg(20.0, x, 100.0))
                                        - _apex(RotationalKneeLeg(20.0, 1.0 / x, 100.0)))))
                     for x in (0.5, 0.8, 1.7))
    check_row("I3", rotational)


def test_linear_leg_inverse_ratio_and_swap_symmetry():
    """I4: the linear leg is unchanged under (lambda, p1, p2) -> (1/lambda, p2, p1)."""
    linear = max(float(np.max(np.abs(_apex(LinearKneeLeg(20.0, x, 105.0, attachment=(p1, p2)))
                                    - _apex(LinearKneeLeg(20.0, 1.0 / x, 105.0, attachment=(p2, p1))))))
                 for x, (p1, p2) in ((0.6, (0.3, 0.9)), (1.8, (0.7, 0.2))))
    check_row("I4", linear)


def test_passive_map_conserves_energy():
    """I5: |E' - E| over the three default legs and several apex states (the passive
    map is conservative: the dampers and the ground only measure losses)."""
    drift = 0.0
    for leg in (StraightLeg(), LinearKneeLeg(), RotationalKneeLeg()):
        for height, speed, angle in ((1.05, 1.6, 25.0), (1.2, 2.5, 30.0), (1.0, 1.0, 15.0)):
            result = stride(leg, height, speed, angle)
            if result.ok:
                drift = max(drift, abs(result.apex_speed**2 / 2 + result.apex_height - speed**2 / 2 - height))
    check_row("I5", drift)


def test_touchdown_normalisation_gives_stiffness_r():
    """I6: every knee leg under the touchdown normalisation has -dF/dl = r at l = 1
    (central difference of the leg force, step 1e-5: truncation of order h^2 times the
    third derivative, ~1e-9 of r, plus rounding ~1e-16/h; the page's bound 1e-7 leaves
    margin)."""
    stiffness_error = 0.0
    step = 1e-5
    for leg in (LinearKneeLeg(20.0, 0.7, 95.0, attachment=(0.8, 0.3)), RotationalKneeLeg(20.0, 1.4, 120.0)):
        slope = (leg.force(1.0 - step) - leg.force(1.0 + step)) / (2 * step)
        stiffness_error = max(stiffness_error, abs(slope / 20.0 - 1.0))
    check_row("I6", stiffness_error)


def test_nearly_straight_rotational_knee_has_no_gait():
    """I7: the independent check's finding, phi0 >= 140 deg at r = 20: no running gait
    at the default apex (speed 1.6, height 1.05)."""
    found = [gaits.fixed_point(RotationalKneeLeg(20.0, 1.0, knee), speed=1.6, height=1.05).ok
             for knee in (140.0, 150.0, 160.0)]
    assert not any(found)
    check_row("I7", 140.0)
