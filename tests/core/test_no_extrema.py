"""``P_NO_EXTREMA``, which the fixed-point scans set (``fixedpoint.loose_copy``): the
stance's extrema are outputs only, so leaving them out changes no step, no event and no
apex. Every other output of the stride is the same bit for bit, the three extrema are
NaN, on every leg kind and status the draw meets."""

import numpy as np
import pytest

import segslip
from segslip._core import fixedpoint as fpc
from segslip._core import legforce as lf
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

EXTREMA = (st.O_MIN_LENGTH, st.O_PEAK_FORCE, st.O_MIN_KNEE_ANGLE)
LEGS = [segslip.StraightLeg(20.0), segslip.LinearKneeLeg(20.0, 1.3, 115.0),
        segslip.RotationalKneeLeg(20.0, 0.7, 140.0), segslip.RotationalKneeLeg(20.0, 1.0, 136.0)]


@pytest.mark.parametrize("leg", LEGS, ids=lambda leg: leg.kind)
@pytest.mark.parametrize("sensitivity, losses", [(False, False), (True, False), (True, True)])
def test_only_the_extrema_change(leg, sensitivity, losses):
    p = core_parameters(leg, segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=sensitivity, losses=losses)
    q = p.copy()
    q[lf.P_NO_EXTREMA] = 1.0
    traj = np.empty((0, st.N_TRAJ_COLS))
    with_extrema, without = np.empty(st.N_OUT), np.empty(st.N_OUT)
    others = [k for k in range(st.N_OUT) if k not in EXTREMA]
    statuses = set()
    for speed in (1.0, 1.6, 3.0):
        lower, upper = fpc.angle_range(1.05)
        for angle in np.linspace(lower, upper, 25):
            st.stride_kernel(p, 1.05, speed, angle, with_extrema, traj, st.NO_SAMPLES)
            st.stride_kernel(q, 1.05, speed, angle, without, traj, st.NO_SAMPLES)
            np.testing.assert_array_equal(without[others], with_extrema[others])
            assert np.all(np.isnan(without[list(EXTREMA)]))
            statuses.add(int(with_extrema[st.O_STATUS]))
    assert st.OK in statuses and len(statuses) >= 2  # completing and failing strides both met


def test_the_scan_copy_asks_for_no_extrema_and_the_leg_keeps_them():
    p = core_parameters(segslip.LinearKneeLeg(20.0), segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    assert p[lf.P_NO_EXTREMA] == 0.0 and fpc.loose_copy(p)[lf.P_NO_EXTREMA] == 1.0
    stride = segslip.stride(segslip.LinearKneeLeg(20.0), height=1.05, speed=1.6, touchdown_angle=27.0)
    assert stride.min_leg_length is not None and stride.peak_force is not None  # what a user asks keeps them
