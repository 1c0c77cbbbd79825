"""The scipy reference backend's failure outcomes, each from a constructed case, with the
time at which the stride ended checked against an independent route."""

import math

import numpy as np
import pytest
from conftest import RUNNING_APEX, model_leg
from scipy.integrate import solve_ivp

from segslip import Ground, RotationalKneeLeg, StraightLeg
from segslip._core import legforce as core
from segslip._core import stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters, stride_reference

ANGLE = math.radians(RUNNING_APEX["touchdown_angle"])


def _run_both(p):
    reference, compiled = np.empty(st.N_OUT), np.empty(st.N_OUT)
    stride_reference(p, RUNNING_APEX["height"], RUNNING_APEX["speed"], ANGLE, reference)
    st.stride_kernel(p, RUNNING_APEX["height"], RUNNING_APEX["speed"], ANGLE, compiled,
                     np.empty((0, st.N_TRAJ_COLS)), 0)
    return reference, compiled


def test_reference_leg_overextended_where_the_leg_first_reaches_its_cut_length():
    """Route: the test's own stance ODE (docs/model.md force law of the rotational knee,
    from tests/conftest.py ``model_leg``) with a scipy event at l = 0.99 on the way out:
    a leg whose straight length is cut to 0.99 l0 overextends exactly there."""
    leg = RotationalKneeLeg(20.0, 1.0, 110.0)
    p = core_parameters(leg, Ground(), DEFAULT_TOLERANCES)
    p[core.P_L_MAX] = 0.99
    reference, compiled = _run_both(p)
    assert reference[st.O_STATUS] == st.LEG_OVEREXTENDED == compiled[st.O_STATUS]
    m = model_leg(leg)
    fall = math.sqrt(2.0 * (RUNNING_APEX["height"] - math.cos(ANGLE)))

    def rhs(t, z):
        l = math.hypot(z[0], z[1])
        f = m.force(l)
        return [z[2], z[3], f * z[0] / l, f * z[1] / l - 1.0]

    def reach(t, z):
        return math.hypot(z[0], z[1]) - 0.99

    reach.terminal, reach.direction = True, 1.0
    sol = solve_ivp(rhs, (0.0, 5.0), [-math.sin(ANGLE), math.cos(ANGLE), RUNNING_APEX["speed"], -fall],
                    method="DOP853", rtol=1e-12, atol=1e-13, events=reach)
    expected = float(sol.t_events[0][0])
    # the l = 0.99 crossing on the way down (l_dot < 0) is not an overextension: direction +1 only;
    # three integrators at ~1e-12 on a crossing with |l_dot| ~ 1: 1e-9
    assert reference[st.O_EVENT_TIME] == pytest.approx(expected, abs=1e-9)
    assert compiled[st.O_EVENT_TIME] == pytest.approx(expected, abs=1e-9)


_NAN_FORCE_LAW = """
import math, numpy as np
from segslip import Ground, StraightLeg
from segslip._core import legforce as core, stance as st
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters, stride_reference
p = core_parameters(StraightLeg(20.0), Ground(), DEFAULT_TOLERANCES)
p[core.P_SPRING] = np.nan
out = np.empty(st.N_OUT)
stride_reference(p, 1.05, 1.6, math.radians(25.0), out)
print(int(out[st.O_STATUS]), out[st.O_APEX_HEIGHT])
"""


def test_reference_step_size_underflow_on_a_nan_force_law():
    """Route: a force law that is NaN everywhere cannot be integrated by any step size; the
    compiled backend says ``step_size_underflow`` and the scipy backend must too. It runs in
    a subprocess with a time bound: scipy's solve_ivp alone never returns on a NaN
    right-hand side (its step size becomes NaN and its minimum-step check never fires)."""
    import subprocess
    import sys

    p = core_parameters(StraightLeg(20.0), Ground(), DEFAULT_TOLERANCES)
    p[core.P_SPRING] = np.nan
    compiled = np.empty(st.N_OUT)
    st.stride_kernel(p, 1.05, 1.6, ANGLE, compiled, np.empty((0, st.N_TRAJ_COLS)), 0)
    assert compiled[st.O_STATUS] == st.STEP_SIZE_UNDERFLOW
    try:
        # a working backend returns in well under a second after import (~5 s on a loaded machine)
        done = subprocess.run([sys.executable, "-c", _NAN_FORCE_LAW], capture_output=True, text=True, timeout=15)
    except subprocess.TimeoutExpired:
        raise AssertionError("the scipy backend did not return within 15 s on a NaN force law") from None
    status, apex = done.stdout.split()
    assert int(status) == st.STEP_SIZE_UNDERFLOW
    assert apex == "nan"  # no number is made up
