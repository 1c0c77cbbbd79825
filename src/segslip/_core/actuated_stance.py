"""The lossy, actuated stance (``actuated``'s right-hand side) integrated in compiled
code: Dormand-Prince 8(5,3) with error control on every component and terminal events
located on the step's continuous extension, the same scheme as the passive stance
(``stance``) and scipy's ``solve_ivp(method="DOP853")`` with events.

scipy's Radau driving the compiled right-hand side from Python is the reference route
(``integrator="radau"`` of ``segslip.cost.passive_check``); the junction of leg and ground is only
mildly stiff at the grounds segslip allows (time constant (b_eff + bg)/rg of 0.007 or
more against stances of ~0.4), so an explicit method is the faster one at rtol 1e-10.

Phases: 0 compression (until the hip velocity turns away from the foot, ``EV_TURN``),
then 1 decompression (under ``REST_LENGTH``: 1 the ramp, 2 the hold), each ended by its
first terminal event; the clock state restarts at the turn. The actuator's peak output and power are the largest over the accepted
steps' ends, the events and ``a[A_SAMPLES]`` points inside each step on the cubic
Hermite interpolant of the step (``sample_peaks``; 0 while a search iterates).
"""

import numpy as np

from . import dop853 as rk
from .actuated import A_KIND, A_SAMPLES, A_THRUST_TIME, N_STATE, REST_LENGTH, S_CLOCK, actuated_rhs, peaks_at, spring_length, liftoff_value
from .illinois import illinois_point, illinois_update
from .jit import jit, jit_inline, jit_no_refcount
from .legforce import P_L_MAX, P_L_MIN

EV_LIFTOFF = 0  # the vertical ground reaction falls through zero
EV_HIP_GROUND = 1  # hip height falls through zero
EV_FOLD = 2  # the spring leg's length falls through the folded length |l1 - l2|
EV_OVEREXTEND = 3  # it rises through the straight length l1 + l2
EV_TURN = 4  # X Xd + Y Yd rises through zero (deepest compression): phase 0 only
N_EVENTS = 5
NO_EVENT = -1  # the time bound was reached
STEP_UNDERFLOW = -2
MAX_STEPS = 100_000
MIN_STEP = 1e-14
FIRST_STEP = 1e-3  # the controller grows it within a few steps (stances last ~0.4)


@jit_inline
def event_value(event, z, p, a, phase):
    """g(z) of one actuated-stance event."""
    if event == EV_LIFTOFF:
        return liftoff_value(z, p, a, phase)
    if event == EV_HIP_GROUND:
        return z[1]
    if event == EV_FOLD:
        return spring_length(z, a, phase) - p[P_L_MIN]
    if event == EV_OVEREXTEND:
        return spring_length(z, a, phase) - p[P_L_MAX]
    return z[0] * z[2] + z[1] * z[3]


@jit_inline
def crossed(event, g_old, g_new):
    """solve_ivp's test: g reached zero in the event's direction over the step."""
    if event == EV_OVEREXTEND or event == EV_TURN:
        return g_old <= 0.0 and g_new >= 0.0
    return g_old >= 0.0 and g_new <= 0.0


@jit_inline
def rhs_into(p, a, phase, z, K, row):
    actuated_rhs(z, p, a, phase, K[row])


@jit_no_refcount
def dop_step(p, a, phase, t, z, h, K, z_new, work):
    """One DOP853 step from z with K[0] = f(z): stages into K, solution into z_new,
    f(z_new) into K[12]."""
    for s in range(1, rk.N_STAGES):
        rk.stage_state(z, K, s, h, work)
        rhs_into(p, a, phase, work, K, s)
    rk.solution_update(z, K, h, z_new)
    rhs_into(p, a, phase, z_new, K, rk.N_STAGES)


@jit_inline
def locate(event, z, Q, p, a, phase, g_old, g_new, work):
    """Step fraction of the crossing on the continuous extension (Illinois regula falsi
    to double precision; scipy uses Brent on the same interpolant)."""
    lo, hi, g_lo, g_hi, side = 0.0, 1.0, g_old, g_new, 0
    for _ in range(100):
        if hi - lo <= 4e-16:
            break
        theta = illinois_point(lo, hi, g_lo, g_hi)
        rk.dense_eval(z, Q, theta, work, N_STATE)
        g = event_value(event, work, p, a, phase)
        if g == 0.0:
            return theta
        lo, hi, g_lo, g_hi, side = illinois_update(theta, g, (g > 0.0) == (g_hi > 0.0), lo, hi, g_lo, g_hi, side)
    return hi


@jit_inline
def first_event(p, a, phase, z, Q, g_old, g_new, work, n_events):
    """(event, step fraction) of the earliest crossed event of the step, or (-1, 1)."""
    found = NO_EVENT
    best = 1.0
    for e in range(n_events):
        if crossed(e, g_old[e], g_new[e]):
            theta = locate(e, z, Q, p, a, phase, g_old[e], g_new[e], work)
            if found == NO_EVENT or theta < best:
                found, best = e, theta
    return found, best


@jit_inline
def track_peaks(z, p, a, phase, peaks):
    """peaks[0], peaks[1], peaks[2]: the largest |actuator output|, actuator power and
    |knee angular speed| so far."""
    output, power, knee_speed = peaks_at(z, p, a, phase)
    peaks[0] = max(peaks[0], abs(output))
    peaks[1] = max(peaks[1], power)
    peaks[2] = max(peaks[2], abs(knee_speed))


@jit_inline
def sample_peaks(z0, z1, f0, f1, h, end, p, a, phase, peaks, work):
    """track_peaks at a[A_SAMPLES] points inside [0, end] of the step, on the cubic
    Hermite through (z0, f0) and (z1, f1) (4th order; no stage evaluated)."""
    samples = int(a[A_SAMPLES])
    for i in range(1, samples + 1):
        s = end * i / (samples + 1)
        h00 = (1.0 + 2.0 * s) * (1.0 - s) ** 2
        h10 = s * (1.0 - s) ** 2
        h01 = s * s * (3.0 - 2.0 * s)
        h11 = s * s * (s - 1.0)
        for k in range(N_STATE):
            work[k] = h00 * z0[k] + h10 * h * f0[k] + h01 * z1[k] + h11 * h * f1[k]
        track_peaks(work, p, a, phase, peaks)


@jit_no_refcount
def integrate_phase(p, a, phase, z, t, max_time, rtol, atol, h, peaks, K, Q, z_new, work, g_old, g_new):
    """Integrate one phase from (t, z) to its first terminal event; z is updated in
    place, peaks (``track_peaks``) too; K, Q, z_new, work, g_old, g_new are the caller's
    scratch (no allocation here: the loop runs without reference counting, see ``jit``).
    Returns (event or NO_EVENT / STEP_UNDERFLOW, end time, last step size)."""
    n_events = N_EVENTS if phase == 0.0 else N_EVENTS - 1
    for e in range(n_events):
        g_old[e] = event_value(e, z, p, a, phase)
    rhs_into(p, a, phase, z, K, np.int64(0))  # int64, as its other calls: one version
    steps = 0
    while t < max_time and steps < MAX_STEPS:
        h = min(h, max_time - t + 1e-12)
        dop_step(p, a, phase, t, z, h, K, z_new, work)
        error = rk.error_norm(z, z_new, K, h, N_STATE, rtol, atol, N_STATE, N_STATE, rtol, atol)
        if not (error <= 1.0):  # NaN too: a stage past a fold of the force law
            h = h * max(rk.MIN_FACTOR, rk.SAFETY * error**rk.ERROR_EXPONENT) if error == error else 0.25 * h
            if not h >= MIN_STEP:
                return STEP_UNDERFLOW, t, h
            continue
        steps += 1
        any_event = False
        for e in range(n_events):
            g_new[e] = event_value(e, z_new, p, a, phase)
            any_event = any_event or crossed(e, g_old[e], g_new[e])
        if any_event:
            for s in range(rk.N_STAGES + 1, rk.N_STAGES_EXTENDED):
                rk.stage_state(z, K, s, h, work)
                rhs_into(p, a, phase, work, K, s)
            rk.dense_coefficients(z, z_new, K, h, Q)
            event, theta = first_event(p, a, phase, z, Q, g_old, g_new, work, n_events)
            if event != NO_EVENT:
                sample_peaks(z, z_new, K[0], K[rk.N_STAGES], h, theta, p, a, phase, peaks, work)
                rk.dense_eval(z, Q, theta, work, N_STATE)
                for k in range(N_STATE):
                    z[k] = work[k]
                track_peaks(z, p, a, phase, peaks)
                return event, t + theta * h, h
        sample_peaks(z, z_new, K[0], K[rk.N_STAGES], h, 1.0, p, a, phase, peaks, work)
        for k in range(N_STATE):
            z[k] = z_new[k]
            K[0, k] = K[rk.N_STAGES, k]
        track_peaks(z, p, a, phase, peaks)
        for e in range(n_events):
            g_old[e] = g_new[e]
        t += h
        h *= rk.step_factor(error)
    return NO_EVENT, t, h


@jit
def actuated_stance(p, a, z, max_time, rtol, atol, peaks):
    """Compression, then decompression, from the touchdown state z (updated in place to
    the state at the stance's end; peaks as ``track_peaks``, from zero). Returns (event
    that ended it, stance time, the phase it ended in): ``EV_LIFTOFF`` for a completed
    stance, another event for a failure, or NO_EVENT / STEP_UNDERFLOW.

    Under REST_LENGTH the decompression is two phases, the ramp (1, for the time
    ``a[A_THRUST_TIME]``) and the hold (2): the ramp's end is a jump of the stroke's
    second derivative, which a step across it would resolve only by many rejections."""
    h = FIRST_STEP
    t = 0.0
    peaks[0] = 0.0
    peaks[1] = 0.0
    peaks[2] = 0.0
    K = np.zeros((rk.N_STAGES_EXTENDED, N_STATE))
    Q = np.zeros((rk.INTERPOLATOR_POWER, N_STATE))
    z_new = np.empty(N_STATE)
    work = np.empty(N_STATE)
    g_old = np.empty(N_EVENTS)
    g_new = np.empty(N_EVENTS)
    ramped = int(a[A_KIND]) == REST_LENGTH
    for phase_index in range(3 if ramped else 2):
        phase = float(phase_index)
        if phase_index < 2:
            z[S_CLOCK] = 0.0
        track_peaks(z, p, a, phase, peaks)
        # each phase bounded by max_time, as solve_ivp's span per phase; the ramp by its time
        ramp = ramped and phase_index == 1
        bound = t + (a[A_THRUST_TIME] if ramp else max_time)
        event, t, h = integrate_phase(p, a, phase, z, t, bound, rtol, atol, h, peaks, K, Q, z_new, work,
                                      g_old, g_new)
        if phase_index == 0:
            if event != EV_TURN:
                return event, t, phase
        elif ramp and event == NO_EVENT and t >= bound - 1e-9:
            continue  # the ramp ran its time: hold
        else:
            return event, t, phase
    return NO_EVENT, t, 2.0
