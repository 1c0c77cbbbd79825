"""The lossy, actuated stance (``actuated``'s right-hand side) integrated in compiled
code: Dormand-Prince 8(5,3) with error control on every component and terminal events
located on the step's continuous extension, the same scheme as the passive stance
(``stance``) and scipy's ``solve_ivp(method="DOP853")`` with events.

scipy's Radau driving the compiled right-hand side from Python is the reference route
(``integrator="radau"`` of ``segslip.cost.passive_check``); the junction of leg and ground is only
mildly stiff at the grounds segslip allows (time constant (b_eff + bg)/rg of 0.007 or
more against stances of ~0.4), so an explicit method is the faster one at rtol 1e-10.

Phases: 0 compression (until the hip velocity turns away from the foot, ``EV_TURN``),
then 1 decompression (the actuator on), each ended by its first terminal event.
"""

import numpy as np

from . import dop853 as rk
from .actuated import N_STATE, actuated_rhs, contact_force, leg_length
from .illinois import illinois_point, illinois_update
from .jit import jit
from .legforce import P_L_MAX, P_L_MIN

EV_LIFTOFF = 0  # contact force G falls through zero
EV_HIP_GROUND = 1  # hip height falls through zero
EV_FOLD = 2  # l falls through the folded length |l1 - l2|
EV_OVEREXTEND = 3  # l rises through the straight length l1 + l2
EV_TURN = 4  # X Xd + Y Yd rises through zero (deepest compression): phase 0 only
N_EVENTS = 5
NO_EVENT = -1  # the time bound was reached
STEP_UNDERFLOW = -2
MAX_STEPS = 100_000
MIN_STEP = 1e-14
FIRST_STEP = 1e-3  # the controller grows it within a few steps (stances last ~0.4)


@jit
def event_value(event, z, p, gain, phase):
    """g(z) of one actuated-stance event."""
    if event == EV_LIFTOFF:
        return contact_force(z, p, gain, phase)
    if event == EV_HIP_GROUND:
        return z[1]
    if event == EV_FOLD:
        return leg_length(z) - p[P_L_MIN]
    if event == EV_OVEREXTEND:
        return leg_length(z) - p[P_L_MAX]
    return z[0] * z[2] + z[1] * z[3]


@jit
def crossed(event, g_old, g_new):
    """solve_ivp's test: g reached zero in the event's direction over the step."""
    if event == EV_OVEREXTEND or event == EV_TURN:
        return g_old <= 0.0 and g_new >= 0.0
    return g_old >= 0.0 and g_new <= 0.0


@jit
def rhs_into(p, gain, phase, z, K, row):
    actuated_rhs(z, p, gain, phase, K[row])


@jit
def dop_step(p, gain, phase, t, z, h, K, z_new, work):
    """One DOP853 step from z with K[0] = f(z): stages into K, solution into z_new,
    f(z_new) into K[12]."""
    for s in range(1, rk.N_STAGES):
        rk.stage_state(z, K, s, h, work)
        rhs_into(p, gain, phase, work, K, s)
    rk.solution_update(z, K, h, z_new)
    rhs_into(p, gain, phase, z_new, K, rk.N_STAGES)


@jit
def locate(event, z, Q, p, gain, phase, g_old, g_new, work):
    """Step fraction of the crossing on the continuous extension (Illinois regula falsi
    to double precision; scipy uses Brent on the same interpolant)."""
    lo, hi, g_lo, g_hi, side = 0.0, 1.0, g_old, g_new, 0
    for _ in range(100):
        if hi - lo <= 4e-16:
            break
        theta = illinois_point(lo, hi, g_lo, g_hi)
        rk.dense_eval(z, Q, theta, work, N_STATE)
        g = event_value(event, work, p, gain, phase)
        if g == 0.0:
            return theta
        lo, hi, g_lo, g_hi, side = illinois_update(theta, g, (g > 0.0) == (g_hi > 0.0), lo, hi, g_lo, g_hi, side)
    return hi


@jit
def first_event(p, gain, phase, z, Q, g_old, g_new, work, n_events):
    """(event, step fraction) of the earliest crossed event of the step, or (-1, 1)."""
    found = NO_EVENT
    best = 1.0
    for e in range(n_events):
        if crossed(e, g_old[e], g_new[e]):
            theta = locate(e, z, Q, p, gain, phase, g_old[e], g_new[e], work)
            if found == NO_EVENT or theta < best:
                found, best = e, theta
    return found, best


@jit
def integrate_phase(p, gain, phase, z, t, max_time, rtol, atol, h):
    """Integrate one phase from (t, z) to its first terminal event; z is updated in
    place. Returns (event or NO_EVENT / STEP_UNDERFLOW, end time, last step size)."""
    n_events = N_EVENTS if phase == 0.0 else N_EVENTS - 1
    K = np.zeros((rk.N_STAGES_EXTENDED, N_STATE))
    Q = np.zeros((rk.INTERPOLATOR_POWER, N_STATE))
    z_new = np.empty(N_STATE)
    work = np.empty(N_STATE)
    g_old = np.empty(N_EVENTS)
    g_new = np.empty(N_EVENTS)
    for e in range(n_events):
        g_old[e] = event_value(e, z, p, gain, phase)
    rhs_into(p, gain, phase, z, K, np.int64(0))  # int64, as its other calls: one version
    steps = 0
    while t < max_time and steps < MAX_STEPS:
        h = min(h, max_time - t + 1e-12)
        dop_step(p, gain, phase, t, z, h, K, z_new, work)
        error = rk.error_norm(z, z_new, K, h, N_STATE, rtol, atol, N_STATE, N_STATE, rtol, atol)
        if not (error <= 1.0):  # NaN too: a stage past a fold of the force law
            h = h * max(rk.MIN_FACTOR, rk.SAFETY * error**rk.ERROR_EXPONENT) if error == error else 0.25 * h
            if not h >= MIN_STEP:
                return STEP_UNDERFLOW, t, h
            continue
        steps += 1
        any_event = False
        for e in range(n_events):
            g_new[e] = event_value(e, z_new, p, gain, phase)
            any_event = any_event or crossed(e, g_old[e], g_new[e])
        if any_event:
            for s in range(rk.N_STAGES + 1, rk.N_STAGES_EXTENDED):
                rk.stage_state(z, K, s, h, work)
                rhs_into(p, gain, phase, work, K, s)
            rk.dense_coefficients(z, z_new, K, h, Q)
            event, theta = first_event(p, gain, phase, z, Q, g_old, g_new, work, n_events)
            if event != NO_EVENT:
                rk.dense_eval(z, Q, theta, work, N_STATE)
                z[:] = work
                return event, t + theta * h, h
        z[:] = z_new
        K[0, :] = K[rk.N_STAGES, :]
        g_old[:n_events] = g_new[:n_events]
        t += h
        h *= rk.step_factor(error)
    return NO_EVENT, t, h


@jit
def actuated_stance(p, gain, z, max_time, rtol, atol):
    """Compression then decompression from the touchdown state z (updated in place to
    the state at the stance's end). Returns (event that ended it, stance time):
    ``EV_LIFTOFF`` for a completed stance, another event for a failure, or
    NO_EVENT / STEP_UNDERFLOW."""
    h = FIRST_STEP
    t = 0.0
    for phase in (0.0, 1.0):  # each phase bounded by max_time, as solve_ivp's span per phase
        event, t, h = integrate_phase(p, gain, phase, z, t, t + max_time, rtol, atol, h)
        if event != EV_TURN:
            return event, t
    return NO_EVENT, t
