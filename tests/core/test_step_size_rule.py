"""The compiled integrator's step-size rule (``segslip._core.stance.rejected_step_size``,
``segslip._core.dop853.step_factor``) against scipy's DOP853 controller.

Independent route: scipy's own constants and formula (``scipy.integrate._ivp.rk``:
SAFETY, MIN_FACTOR, MAX_FACTOR, error exponent -1/(error_estimator_order + 1) = -1/8),
evaluated here. A NaN error estimate (a stage past a singularity of the force law) has
no scipy counterpart; the core's documented rule is a quarter of the step, so a retry is
always a smaller, positive step. (The force law is clamped, so no validated leg reached
that branch in a scan of 1,728 knee strides near collapse: the rule is tested here.)
"""

from __future__ import annotations

import math

import pytest
from scipy.integrate._ivp import rk as scipy_rk

from segslip._core import dop853, stance

EXPONENT = -1.0 / (scipy_rk.DOP853.error_estimator_order + 1)


def _scipy_rejected(h: float, error: float) -> float:
    """scipy RungeKutta._step_impl after a rejected step (error_norm > 1)."""
    return h * max(scipy_rk.MIN_FACTOR, scipy_rk.SAFETY * error**EXPONENT)


def _scipy_accepted_factor(error: float) -> float:
    """scipy's factor for the next step after an accepted one (error_norm <= 1)."""
    if error == 0.0:
        return scipy_rk.MAX_FACTOR
    return min(scipy_rk.MAX_FACTOR, scipy_rk.SAFETY * error**EXPONENT)


@pytest.mark.parametrize("h", [1e-6, 1e-3, 0.05, 1.0])
@pytest.mark.parametrize("error", [1.0000001, 1.5, 3.0, 1e3, 1e30, math.inf])
def test_rejected_step_follows_scipy(h, error):
    """scipy's rule after a rejection; the same few operations in the same order, so
    equal to rounding (1e-15 relative)."""
    assert stance.rejected_step_size(h, error) == pytest.approx(_scipy_rejected(h, error), rel=1e-15)


@pytest.mark.parametrize("h", [1e-6, 1e-3, 0.05, 0.2, 1.0, 3.0])
def test_a_nan_error_quarters_the_step(h):
    """A NaN error estimate retries with h / 4 (documented rule): smaller and positive,
    whatever h (an exact power-of-two scaling, so compared exactly)."""
    retry = stance.rejected_step_size(h, math.nan)
    assert retry == h / 4.0
    assert 0.0 < retry < h


@pytest.mark.parametrize("error", [0.0, 1e-300, 1e-12, 1e-3, 0.5, 1.0])
def test_accepted_step_factor_follows_scipy(error):
    """The growth factor after an accepted step, scipy's formula (rounding only)."""
    assert dop853.step_factor(error) == pytest.approx(_scipy_accepted_factor(error), rel=1e-15)


def test_a_stance_whose_every_step_is_nan_quarters_down_to_the_minimum_step():
    """End to end in the kernel: a NaN leg damper makes the loss block of every trial
    step NaN (the error estimate is NaN from the first step), so the kernel retries with
    quarter steps from its first step 0.05 / sqrt(r) (docs: ``initial_step``) until one is
    below MIN_STEP = 1e-14, then says ``step_size_underflow`` at stance time 0 with no
    accepted step. Independent route: the closed form of that sequence, the count n of
    quarterings with 0.05 / sqrt(r) / 4^n < 1e-14, computed here."""
    import numpy as np

    import segslip
    from segslip._core import legforce
    from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters

    stiffness = 20.0
    p = core_parameters(segslip.StraightLeg(stiffness, damping_ratio=0.1), segslip.Ground(), DEFAULT_TOLERANCES)
    p[legforce.P_DAMPER] = np.nan
    out = np.empty(stance.N_OUT)
    stance.stride_kernel(p, 1.05, 1.6, math.radians(25.0), out, np.empty((0, stance.N_TRAJ_COLS)), 0)
    first = 0.05 / math.sqrt(stiffness)
    quarterings = math.floor(math.log(first / 1e-14, 4)) + 1  # first / 4^n < 1e-14 <= first / 4^(n-1)
    assert int(out[stance.O_STATUS]) == stance.STEP_SIZE_UNDERFLOW
    assert out[stance.O_REJECTED] == quarterings and out[stance.O_STEPS] == 0
    assert out[stance.O_EVENT_TIME] == 0.0
