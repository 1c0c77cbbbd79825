"""The stance's events, compiled: where a stride's stance ends, and how it is found
(docs/model.md "Bodies and phases", "Numerics").

Each event is a function g(z) of the hip state that crosses zero in one direction when
the event happens (scipy ``integrate/_ivp``'s event convention): liftoff (the leg back
at its rest length), the hip reaching the ground, the leg folding to its shortest
length, the leg overextending, and, not terminal, the deepest compression (l_dot = 0),
which gives the stance's extrema. After each accepted step, ``detect_events`` tests the
signs and ``handle_events`` locates the crossings on the step's continuous extension
(scipy's ``find_active_events`` and ``handle_events``); ``terminal_status`` maps the
first terminal event to the stride's status. ``fold_certain`` ends a rotational-knee
stance early when energy already decides that the leg folds.
"""

import math

import numpy as np

from .jit import jit_inline, jit_no_refcount

from . import dop853 as rk
from .illinois import illinois_point, illinois_update
from .layouts import HIP_HITS_GROUND, LEG_FOLDED, LEG_OVEREXTENDED, N_MECH, OK
from .legforce import P_KIND, P_L_MAX, P_L_MIN, P_NO_EXTREMA, P_REST_KNEE, P_SPRING, ROTATIONAL_KNEE, knee_angle

# events: index, then direction (+1: rising through zero, -1: falling)
EV_LIFTOFF = 0
EV_HIP_GROUND = 1
EV_FOLD = 2
EV_OVEREXTEND = 3
EV_COMPRESSION = 4  # l_dot = 0 rising: deepest compression (not terminal)
N_EVENTS = 5

FOLD_CHECK_DISTANCE = 5e-2  # [l0] from its fold, a rotational-knee leg is tested by fold_certain


@jit_inline
def event_value(event, z, p):
    """g(z) of one stance event; the event happens where g crosses zero."""
    x = z[0]
    y = z[1]
    if event == EV_COMPRESSION:
        return x * z[2] + y * z[3]
    if event == EV_HIP_GROUND:
        return y
    l = math.sqrt(x * x + y * y)
    if event == EV_LIFTOFF:
        return l - 1.0
    if event == EV_FOLD:
        return l - p[P_L_MIN]
    return l - p[P_L_MAX]


@jit_inline
def event_values(z, p, g):
    """All of ``event_value`` into g at once (one square root for the three length events)."""
    x = z[0]
    y = z[1]
    l = math.sqrt(x * x + y * y)
    g[EV_LIFTOFF] = l - 1.0
    g[EV_HIP_GROUND] = y
    g[EV_FOLD] = l - p[P_L_MIN]
    g[EV_OVEREXTEND] = l - p[P_L_MAX]
    g[EV_COMPRESSION] = x * z[2] + y * z[3]


@jit_inline
def event_direction(event):
    """+1 if the event fires when its g rises through zero, -1 when it falls."""
    if event == EV_HIP_GROUND or event == EV_FOLD:
        return -1.0
    return 1.0


@jit_inline
def crossed(direction, g_old, g_new):
    """Whether g went through zero in ``direction`` over a step (g_old -> g_new)."""
    if direction > 0.0:
        return g_old < 0.0 and g_new >= 0.0
    return g_old > 0.0 and g_new <= 0.0


@jit_no_refcount
def locate_event(event, z_old, Q, p, g_old, g_new, work):
    """Fraction of the step at which event g crosses zero on the dense output
    (Illinois regula falsi, to the resolution of double precision; scipy's
    ``solve_event_equation`` uses Brent's method on the same interpolant)."""
    lo = 0.0
    hi = 1.0
    g_lo = g_old
    g_hi = g_new
    side = 0
    for _ in range(100):
        if hi - lo <= 4e-16:
            break
        theta = illinois_point(lo, hi, g_lo, g_hi)
        rk.dense_eval(z_old, Q, theta, work, N_MECH)
        g = event_value(event, work, p)
        if g == 0.0:
            return theta
        lo, hi, g_lo, g_hi, side = illinois_update(theta, g, (g > 0.0) == (g_hi > 0.0), lo, hi, g_lo, g_hi, side)
    # the root is bracketed in [lo, hi]: return the side past the crossing
    return hi


@jit_inline
def extrema_wanted(p):
    """Whether the stride finds its stance extrema (the deepest compression: shortest
    leg, peak force, smallest knee angle); the scans' strides leave them out
    (``P_NO_EXTREMA``)."""
    return not p[P_NO_EXTREMA] > 0.0


@jit_inline
def detect_events(p, z_new, g_old, g_new):
    """Fill g_new at the step's end; whether any event crossed zero in its direction."""
    any_event = False
    event_values(z_new, p, g_new)
    extrema = extrema_wanted(p)  # the deepest compression is an event only when asked for
    for e in range(N_EVENTS):
        if crossed(event_direction(e), g_old[e], g_new[e]) and (extrema or e != EV_COMPRESSION):
            any_event = True
    return any_event


@jit_no_refcount
def handle_events(p, z, Q, g_old, g_new, work, min_length):
    """Locate the crossed events on the continuous extension.

    Returns (terminal, theta, min_length): the first terminal event (-1: none), the
    step fraction where the step ends (1.0 without one), and the shortest leg length so
    far, updated by a deepest compression (l_dot = 0) that falls before that end."""
    terminal = -1
    event_theta = 1.0
    for e in range(N_EVENTS):
        if e == EV_COMPRESSION:
            continue
        if crossed(event_direction(e), g_old[e], g_new[e]):
            theta = locate_event(e, z, Q, p, g_old[e], g_new[e], work)
            if theta < event_theta or terminal < 0:
                event_theta = theta
                terminal = e
    e = np.int64(EV_COMPRESSION)  # int64 as in the loop above: one compiled locate_event
    if extrema_wanted(p) and crossed(1.0, g_old[e], g_new[e]):
        theta = locate_event(e, z, Q, p, g_old[e], g_new[e], work)
        if terminal < 0 or theta <= event_theta:
            rk.dense_eval(z, Q, theta, work, N_MECH)
            min_length = min(min_length, math.sqrt(work[0] ** 2 + work[1] ** 2))
    return terminal, event_theta, min_length


@jit_inline
def terminal_status(event):
    """The stride status a terminal stance event ends with."""
    if event == EV_LIFTOFF:
        return OK
    if event == EV_HIP_GROUND:
        return HIP_HITS_GROUND
    if event == EV_FOLD:
        return LEG_FOLDED
    return LEG_OVEREXTENDED


@jit_inline
def fold_barrier(p, l):
    """U(l_min) - U(l) of a rotational knee spring, U = c (phi0 - phi)^2 / 2: the work the
    leg must do against the spring to fold from length l, c phi (2 phi0 - phi) / 2."""
    phi = knee_angle(p, l)
    return 0.5 * p[P_SPRING] * phi * (2.0 * p[P_REST_KNEE] - phi)


@jit_inline
def fold_certain(p, z, g):
    """Whether a rotational-knee leg at state ``z`` (event values ``g``) must reach its
    fold: it is closing on it faster than everything between can stop it
    (docs/model.md "Numerics").

    The knee spring's force grows like 1/sqrt(l - l_min) at the fold, so error control
    creeps toward it in ~100 step attempts (half of them rejected) until the fold event
    or a step-size underflow ends the stance. Its potential ``c (phi0 - phi)^2 / 2`` is
    finite there, so energy decides earlier: within FOLD_CHECK_DISTANCE, the leg folds
    if half its closing speed squared exceeds twice the sum of the spring's barrier
    ``U(l_min) - U(l)``, the gain of the tangential energy ``L^2 / (2 l^2)`` (L the
    angular momentum about the foot, which gravity's torque changes by at most l per
    unit time) and the largest rise of the hip, over the time the closing takes at
    the speed left (at least 1/sqrt(2) of today's when the test passes), and the hip
    cannot fall to the ground in that time (the other stance events cannot come first
    while the leg closes)."""
    if int(p[P_KIND]) != ROTATIONAL_KNEE or not p[P_L_MIN] > 0.0:
        return False
    distance = g[EV_FOLD]
    if not (distance > 0.0 and distance < FOLD_CHECK_DISTANCE):
        return False
    l_min = p[P_L_MIN]
    l = l_min + distance
    closing = -g[EV_COMPRESSION] / l  # -l_dot
    if not closing > 0.0:
        return False
    barrier = fold_barrier(p, l)
    x = z[0]
    y = z[1]
    xd = z[2]
    yd = z[3]
    time_left = math.sqrt(2.0) * distance / closing
    angular = abs(x * yd - y * xd)
    angular_max = angular + l * time_left
    tangential_gain = 0.5 * (angular_max * angular_max / (l_min * l_min) - angular * angular / (l * l))
    rise = (math.sqrt(xd * xd + yd * yd) + time_left) * time_left
    if not y > rise:  # the hip could reach the ground first: left to the integration
        return False
    return 0.5 * closing * closing > 2.0 * (barrier + tangential_gain + rise)
