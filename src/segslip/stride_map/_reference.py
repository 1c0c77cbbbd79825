"""The reference stance integration: scipy's DOP853 with terminal directed events.

Same equations as the compiled core (``_stance.stance_rhs``), an independent
integrator and event locator (``scipy.integrate.solve_ivp``, rtol = atol = 1e-12 on the
hip state). The loss integrals and the ground deflection are small numbers (1e-6 to
1e-3): an absolute tolerance of 1e-12 on them would bound them only to ~1e-6 of
themselves, making the reference the least accurate party, so their atol is 1e-16.
Fills the compiled core's output vector so both backends share one result layer.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from .._core import legforce as core
from .._core import stance as st

REFERENCE_RTOL = 1e-12
REFERENCE_ATOL = 1e-12
REFERENCE_LOSS_ATOL = 1e-16


def _event(index: int, p: np.ndarray, terminal: bool):
    def g(t, z):
        return st.event_value(index, z, p)

    g.terminal = terminal
    g.direction = st.event_direction(index)
    return g


def stride_reference(p: np.ndarray, height: float, speed: float, touchdown_angle: float,
                     out: np.ndarray, dense_samples: int = 0) -> np.ndarray | None:
    """One stride on scipy; fills ``out`` like ``stride_kernel``; returns trajectory rows
    (t, X, Y, Xd, Yd, lg) when ``dense_samples`` > 0."""
    out[:] = np.nan
    out[st.O_STEPS] = 0.0
    out[st.O_REJECTED] = 0.0
    cos_td, sin_td = math.cos(touchdown_angle), math.sin(touchdown_angle)
    drop = height - cos_td
    if not drop > 0.0:
        out[st.O_STATUS] = st.NO_TOUCHDOWN
        return None
    fall_time = math.sqrt(2.0 * drop)
    foot_x = speed * fall_time + sin_td
    out[st.O_FALL_TIME] = fall_time
    out[st.O_FOOT_X] = foot_x
    out[st.O_TOUCHDOWN:st.O_TOUCHDOWN + 4] = (speed * fall_time, cos_td, speed, -fall_time)
    p = p.copy()
    p[core.P_SENSITIVITY] = 0.0
    p[core.P_LOSSES] = 1.0
    n = st.state_size(p)
    loss = st.loss_offset(p)
    z0 = np.zeros(n)
    z0[:4] = (-sin_td, cos_td, speed, -fall_time)
    buffer = np.empty((1, n))

    def rhs(t, z):
        st.stance_rhs(t, z, p, buffer, 0)
        return buffer[0].copy()

    events = [
        _event(st.EV_LIFTOFF, p, True),
        _event(st.EV_HIP_GROUND, p, True),
        _event(st.EV_FOLD, p, True),
        _event(st.EV_OVEREXTEND, p, True),
        _event(st.EV_COMPRESSION, p, False),
    ]
    max_time = p[core.P_MAX_STANCE_TIME] if p[core.P_MAX_STANCE_TIME] > 0.0 else st.MAX_STANCE_TIME
    atol = np.full(n, REFERENCE_LOSS_ATOL)
    atol[:st.N_MECH] = REFERENCE_ATOL
    solution = solve_ivp(rhs, (0.0, max_time), z0, method="DOP853", rtol=REFERENCE_RTOL,
                         atol=atol, events=events, dense_output=dense_samples > 0)
    out[st.O_STEPS] = solution.t.size - 1
    ended = [i for i in range(4) if solution.t_events[i].size]
    if not ended:
        out[st.O_STATUS] = st.NO_LIFTOFF if solution.status == 0 else st.STEP_SIZE_UNDERFLOW
        out[st.O_EVENT_TIME] = solution.t[-1]
        return None
    first = min(ended, key=lambda i: solution.t_events[i][0])
    t_end = float(solution.t_events[first][0])
    z = solution.y_events[first][0]
    out[st.O_EVENT_TIME] = t_end
    trajectory = None
    if dense_samples > 0:
        times = np.linspace(0.0, t_end, dense_samples)
        states = solution.sol(times)
        trajectory = np.column_stack([times, states[0], states[1], states[2], states[3],
                                      states[loss + st.LOSS_GROUND_DEFLECTION]])
    if first != st.EV_LIFTOFF:
        out[st.O_STATUS] = {st.EV_HIP_GROUND: st.HIP_HITS_GROUND, st.EV_FOLD: st.LEG_FOLDED,
                            st.EV_OVEREXTEND: st.LEG_OVEREXTENDED}[first]
        return trajectory
    x_lo, y_lo, xd_lo, yd_lo = z[:4]
    out[st.O_STANCE_TIME] = t_end
    out[st.O_LIFTOFF:st.O_LIFTOFF + 4] = (foot_x + x_lo, y_lo, xd_lo, yd_lo)
    if not yd_lo > 0.0:
        out[st.O_STATUS] = st.LIFTOFF_DESCENDING
        return trajectory
    if not xd_lo > 0.0:
        out[st.O_STATUS] = st.BOUNCES_BACKWARD
        return trajectory
    compressions = solution.y_events[st.EV_COMPRESSION]
    min_length = min((math.hypot(row[0], row[1]) for row in compressions), default=1.0)
    stride_time = fall_time + t_end + yd_lo
    stride_length = foot_x + x_lo + xd_lo * yd_lo
    out[st.O_RISE_TIME] = yd_lo
    out[st.O_APEX_HEIGHT] = y_lo + 0.5 * yd_lo**2
    out[st.O_APEX_SPEED] = xd_lo
    out[st.O_STRIDE_TIME] = stride_time
    out[st.O_STRIDE_LENGTH] = stride_length
    out[st.O_MEAN_SPEED] = stride_length / stride_time
    out[st.O_MIN_LENGTH] = min_length
    out[st.O_PEAK_FORCE] = core.peak_force_on(p, min_length, 1.0)
    if int(p[core.P_KIND]) != core.STRAIGHT:
        out[st.O_MIN_KNEE_ANGLE] = core.knee_angle(p, min_length)
    out[st.O_LEG_LOSS] = z[loss + st.LOSS_LEG]
    out[st.O_GROUND_DAMPING_LOSS] = z[loss + st.LOSS_GROUND_DAMPING]
    out[st.O_GROUND_STORED] = 0.5 * p[core.P_GROUND_STIFFNESS] * z[loss + st.LOSS_GROUND_DEFLECTION] ** 2
    out[st.O_GROUND_WORK] = z[loss + st.LOSS_GROUND_WORK]
    out[st.O_MOBILITY_INTEGRAL] = z[loss + st.LOSS_MOBILITY]
    out[st.O_STATUS] = st.OK
    return trajectory
