"""A stride run without the variational equations has the status and the apex of the
same stride run with them, bit for bit (the thorough search's scan and failure-boundary
probes rely on it: ``segslip._core.fixedpoint._scan`` runs a grid stride after a
failed one without them first, ``_probe_boundary`` halves without them).

Independent route: an identity of the integrator, not its output. The sensitivities
ride along on the hip's steps and are left out of the step-size control
(``stance.step_error``), and no event function reads them, so the hip's steps, the
events and the apex cannot depend on them. No tolerance: the same floating-point
operations on the same numbers.

Cases: the three leg kinds over their whole feasible range of touchdown angles, at the
scan tolerances (``fixedpoint.loose_copy``) and at the leg's own, with designs chosen so
that most strides fail (a rotational knee near full fold, a soft straight leg): hip on
the ground, leg folded, liftoff while descending, as well as completing strides.
"""

import numpy as np
import pytest

import segslip
from segslip._core import fixedpoint as fpc
from segslip._core import stance as st
from segslip._core.legforce import P_SENSITIVITY
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

LEGS = {
    "straight soft": segslip.StraightLeg(8.0),
    "straight": segslip.StraightLeg(20.0),
    "linear knee": segslip.LinearKneeLeg(20.0, segment_ratio=0.6, knee_angle=150.0),
    "rotational knee, folds": segslip.RotationalKneeLeg(20.0, segment_ratio=1.0, knee_angle=70.0),
    "rotational knee": segslip.RotationalKneeLeg(20.0, segment_ratio=1.4, knee_angle=120.0),
}
GAITS = [(1.6, 1.05), (3.2, 1.0), (0.8, 1.2)]  # (apex speed, apex height)


def _strides(p, speed, height):
    """(status, apex height, apex speed) of 61 strides over the feasible angles."""
    lower, upper = fpc.angle_range(height)
    out = np.empty(st.N_OUT)
    traj = np.empty((0, st.N_TRAJ_COLS))
    rows = []
    for angle in np.linspace(lower, upper, 61):
        st.stride_kernel(p, height, speed, angle, out, traj, 0)
        rows.append((out[st.O_STATUS], out[st.O_APEX_HEIGHT], out[st.O_APEX_SPEED]))
    return np.array(rows)


@pytest.mark.parametrize("name", LEGS)
@pytest.mark.parametrize("loose", [True, False], ids=["scan tolerances", "leg tolerances"])
def test_sensitivities_change_nothing_but_the_jacobian(name, loose):
    """Status, next apex height and speed agree bit for bit with and without sensitivities."""
    with_them = core_parameters(LEGS[name], segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True, losses=False)
    if loose:
        with_them = fpc.loose_copy(with_them)
    without = with_them.copy()
    without[P_SENSITIVITY] = 0.0
    statuses = set()
    for speed, height in GAITS:
        a = _strides(with_them, speed, height)
        b = _strides(without, speed, height)
        np.testing.assert_array_equal(a, b, err_msg=f"{name}, speed {speed}, height {height}")
        statuses.update(int(code) for code in a[:, 0])
    # the cases reach both completing and failing strides (else they would test little)
    assert st.OK in statuses and len(statuses) >= 2


def test_the_cases_reach_every_failure_the_scan_skips():
    """Across the cases, the failures that dominate designs without a gait all occur:
    the hip hits the ground, the leg folds, liftoff while descending."""
    seen = set()
    for leg in LEGS.values():
        p = fpc.loose_copy(core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True,
                                           losses=False))
        for speed, height in GAITS:
            seen.update(int(code) for code in _strides(p, speed, height)[:, 0])
    assert {st.HIP_HITS_GROUND, st.LEG_FOLDED, st.LIFTOFF_DESCENDING} <= seen
