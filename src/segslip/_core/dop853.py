"""Dormand-Prince 8(5,3) building blocks: tableau, stage sums, error norm, dense output.

The tableau is Hairer's DOP853 as published with scipy (``dop853_coefficients``): we
import the numbers rather than retype 300 digits. The integrator loop lives with the
problem that owns it (``_stance.py``), because numba caches fixed call graphs best;
these helpers are pure functions on arrays so that loop stays short.

Method: E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential Equations I*,
2nd ed., Sec. II.10 (DOP853: 12 stages, FSAL, 5th and 3rd order error estimates,
7th-degree continuous extension using 3 extra stages).
"""

import numpy as np
from .jit import jit_inline
from scipy.integrate._ivp import dop853_coefficients as _tableau

N_STAGES = 12  # stages of one step; stage 12 is f(t + h, y_new) (first same as last)
N_STAGES_EXTENDED = 16  # plus three stages for the continuous extension
INTERPOLATOR_POWER = 7

A = np.ascontiguousarray(_tableau.A, dtype=np.float64)
B = np.ascontiguousarray(_tableau.B, dtype=np.float64)
C = np.ascontiguousarray(_tableau.C, dtype=np.float64)
E3 = np.ascontiguousarray(_tableau.E3, dtype=np.float64)
E5 = np.ascontiguousarray(_tableau.E5, dtype=np.float64)
D = np.ascontiguousarray(_tableau.D, dtype=np.float64)

# Step-size controller (Hairer's): error exponent 1/8, safety 0.9, change bounded.
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0


@jit_inline
def stage_state(y, K, stage, h, out):
    """out = y + h * sum_j A[stage, j] K[j], the argument of stage ``stage``."""
    n = y.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(stage):
            acc += A[stage, j] * K[j, i]
        out[i] = y[i] + h * acc


@jit_inline
def solution_update(y, K, h, out):
    """out = y + h * sum_j B[j] K[j], the 8th-order solution."""
    n = y.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(N_STAGES):
            acc += B[j] * K[j, i]
        out[i] = y[i] + h * acc


@jit_inline
def error_norm(y, y_new, K, h, rtol, atol, n_tight, loose_start, loose_end):
    """Hairer's combined 5th/3rd-order error estimate, RMS-scaled over the controlled
    components: ``[0, n_tight)`` at ``rtol[0]``/``atol[0]`` (the mechanical state) and
    ``[loose_start, loose_end)`` at ``rtol[1]``/``atol[1]`` (loss integrals and the fast
    ground state, whose accuracy need is looser and which would otherwise set the step
    size). Components outside both (the sensitivities) ride along uncontrolled."""
    err5 = 0.0
    err3 = 0.0
    n_controlled = n_tight + loose_end - loose_start
    for i in range(n_tight + loose_end - loose_start):
        if i < n_tight:
            k = i
            tier = 0
        else:
            k = loose_start + i - n_tight
            tier = 1
        scale = atol[tier] + rtol[tier] * max(abs(y[k]), abs(y_new[k]))
        e5 = 0.0
        e3 = 0.0
        for j in range(N_STAGES + 1):
            e5 += E5[j] * K[j, k]
            e3 += E3[j] * K[j, k]
        err5 += (e5 / scale) ** 2
        err3 += (e3 / scale) ** 2
    if err5 == 0.0 and err3 == 0.0:
        return 0.0
    denominator = err5 + 0.01 * err3
    return abs(h) * err5 / np.sqrt(denominator * n_controlled)


@jit_inline
def step_factor(error):
    """Factor for the next step size after an error estimate ``error``."""
    if error == 0.0:
        return MAX_FACTOR
    return min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * error**ERROR_EXPONENT))


@jit_inline
def dense_coefficients(y_old, y_new, K, h, Q):
    """Fill Q (7 x n) with the continuous-extension coefficients of one step.

    K must hold all 16 stages (the 3 extra ones computed by the caller)."""
    n = y_old.shape[0]
    for i in range(n):
        delta = y_new[i] - y_old[i]
        f_old = K[0, i]
        f_new = K[N_STAGES, i]
        Q[0, i] = delta
        Q[1, i] = h * f_old - delta
        Q[2, i] = 2.0 * delta - h * (f_new + f_old)
        for r in range(INTERPOLATOR_POWER - 3):
            acc = 0.0
            for j in range(N_STAGES_EXTENDED):
                acc += D[r, j] * K[j, i]
            Q[3 + r, i] = h * acc


@jit_inline
def dense_eval(y_old, Q, theta, out, n):
    """Interpolated state at fraction ``theta`` in [0, 1] of the step, first n components."""
    one_minus = 1.0 - theta
    for i in range(n):
        acc = 0.0
        for k in range(INTERPOLATOR_POWER - 1, -1, -1):
            acc += Q[k, i]
            # factors alternate theta, (1 - theta), ... from the highest coefficient down
            if (INTERPOLATOR_POWER - 1 - k) % 2 == 0:
                acc *= theta
            else:
                acc *= one_minus
        out[i] = y_old[i] + acc
