"""The actuated lossy stride apex to apex, and its periodic gait, compiled
(docs/model.md "Actuated gait").

``stride`` flies from the apex (height, speed) to touchdown at the angle theta in closed
form, integrates the actuated stance (``actuated_stance``) and flies to the next apex,
filling the ``R_*`` slots of ``out``. ``periodic_gait`` solves theta and the actuator's
magnitude u together so that the next apex is the same one: Newton's method on the two
apex residuals, its Jacobian by forward differences of ``stride`` (steps ``FD_STEP``),
each step halved until the residual falls (at most ``MAX_HALVINGS`` times); between
fresh Jacobians, Broyden's rank-one updates (one stride an iteration), a fresh one
whenever a step does not cut the miss by 4. u is kept
inside the actuator's bounds; a gait whose Newton step keeps pushing u past one is
``NO_ACTUATED_GAIT``. ``return_map_jacobian`` differentiates the apex-to-apex map
(h, v) -> (h', v') at fixed (theta, u) by central differences (``MAP_STEP``): the map is
2-D, as the actuated runner's energy is not conserved.
"""

import math

import numpy as np

from . import actuated as ac
from . import actuated_stance as ast
from .jit import jit
from .layouts import (
    BOUNCES_BACKWARD,
    HIP_HITS_GROUND,
    LEG_FOLDED,
    LEG_OVEREXTENDED,
    LIFTOFF_DESCENDING,
    NO_LIFTOFF,
    NO_TOUCHDOWN,
    OK,
    STEP_SIZE_UNDERFLOW,
)
from .legforce import P_GROUND_STIFFNESS

R_HEIGHT = 0
R_SPEED = 1
R_STANCE_TIME = 2
R_STRIDE_TIME = 3
R_STRIDE_LENGTH = 4
R_POSITIVE_WORK = 5
R_NEGATIVE_WORK = 6
R_LEG_LOSS = 7
R_GROUND_LOSS = 8
R_GROUND_STORED = 9
R_SPRING_LEFT = 10
R_PEAK_OUTPUT = 11
R_PEAK_POWER = 12
R_SWEEP = 13  # leg angle swept in stance [rad]: theta at liftoff - theta at touchdown
R_PEAK_KNEE_SPEED = 14  # largest |d phi / dt| [rad / sqrt(l0/g)]; 0 on a straight leg
N_R = 15

NOT_CONVERGED = 101  # segslip.model.Status codes
NO_ACTUATED_GAIT = 104

FD_STEP = 1e-6  # in theta [rad] and u: integration noise (~1e-11) / step stays ~1e-5 of J
MAP_STEP = 1e-4  # central: truncation ~1e-8, noise ~1e-7 in the map's Jacobian
MAX_HALVINGS = 12


@jit
def stride(p, a, height, speed, angle, rtol, atol, max_time, out):
    """One apex-to-apex stride; returns its status code and fills ``out``."""
    drop = height - math.cos(angle)
    if not drop > 0.0:
        return NO_TOUCHDOWN
    fall_time = math.sqrt(2.0 * drop)
    foot_x = speed * fall_time + math.sin(angle)
    z = np.zeros(ac.N_STATE)
    z[0] = -math.sin(angle)
    z[1] = math.cos(angle)
    z[2] = speed
    z[3] = -fall_time
    peaks = np.zeros(3)
    event, stance_time, phase = ast.actuated_stance(p, a, z, max_time, rtol, atol, peaks)
    out[R_STANCE_TIME] = stance_time  # also where a failure ended the stance
    if event != ast.EV_LIFTOFF:
        if event == ast.EV_HIP_GROUND:
            return HIP_HITS_GROUND
        if event == ast.EV_FOLD:
            return LEG_FOLDED
        if event == ast.EV_OVEREXTEND:
            return LEG_OVEREXTENDED
        if event == ast.STEP_UNDERFLOW:
            return STEP_SIZE_UNDERFLOW
        return NO_LIFTOFF
    x_lo, y_lo, xd_lo, yd_lo = z[0], z[1], z[2], z[3]
    if not yd_lo > 0.0:
        return LIFTOFF_DESCENDING
    if not xd_lo > 0.0:
        return BOUNCES_BACKWARD
    lg = z[ac.S_LG]
    out[R_HEIGHT] = y_lo + 0.5 * yd_lo * yd_lo
    out[R_SPEED] = xd_lo
    out[R_STANCE_TIME] = stance_time
    out[R_STRIDE_TIME] = fall_time + stance_time + yd_lo
    out[R_STRIDE_LENGTH] = foot_x + x_lo + xd_lo * yd_lo
    out[R_POSITIVE_WORK] = z[ac.S_POSITIVE_WORK]
    out[R_NEGATIVE_WORK] = z[ac.S_NEGATIVE_WORK]
    out[R_LEG_LOSS] = z[ac.S_LEG_LOSS]
    out[R_GROUND_LOSS] = z[ac.S_GROUND_LOSS]
    out[R_GROUND_STORED] = 0.5 * p[P_GROUND_STIFFNESS] * lg * lg
    out[R_SPRING_LEFT] = ac.spring_energy(p, ac.spring_length(z, a, phase))
    out[R_PEAK_OUTPUT] = peaks[0]
    out[R_PEAK_POWER] = peaks[1]
    out[R_SWEEP] = math.atan2(x_lo, y_lo) + angle
    out[R_PEAK_KNEE_SPEED] = peaks[2]
    return OK


@jit
def _residual(p, a, height, speed, angle, u, rtol, atol, max_time, out, r):
    a[ac.A_MAGNITUDE] = u
    code = stride(p, a, height, speed, angle, rtol, atol, max_time, out)
    if code == OK:
        r[0] = out[R_HEIGHT] - height
        r[1] = out[R_SPEED] - speed
    return code


@jit
def _fd_jacobian(p, a, height, speed, angle, u, rtol, atol, max_time, scratch, r, r_fd, jac):
    """Forward differences of the residual r at (theta, u); a failed perturbed stride is
    retried on the other side. False when both sides fail."""
    for column in range(2):
        done = False
        for sign in (1.0, -1.0):
            step = sign * FD_STEP
            if column == 0:
                code = _residual(p, a, height, speed, angle + step, u, rtol, atol, max_time, scratch, r_fd)
            else:
                code = _residual(p, a, height, speed, angle, u + step, rtol, atol, max_time, scratch, r_fd)
            if code == OK:
                jac[0, column] = (r_fd[0] - r[0]) / step
                jac[1, column] = (r_fd[1] - r[1]) / step
                done = True
                break
        if not done:
            return False
    return True


@jit
def periodic_gait(p, a, height, speed, angle, u, u_low, u_high, tolerance, max_iterations, rtol, atol, max_time,
                  out):
    """Newton on (theta, u). Returns (status code, theta, u, apex miss, iterations, at a
    bound); ``out`` holds the last accepted stride."""
    r = np.zeros(2)
    r_try = np.zeros(2)
    r_fd = np.zeros(2)
    scratch = np.zeros(N_R)
    u = min(max(u, u_low), u_high)
    code = _residual(p, a, height, speed, angle, u, rtol, atol, max_time, out, r)
    if code != OK:
        return code, angle, u, math.inf, 0, False
    miss = math.hypot(r[0], r[1])
    pushed = False
    jac = np.zeros((2, 2))
    need_fd = True  # take a forward-difference Jacobian at the current iterate
    is_fd = False  # jac is one (else a Broyden update of one)
    for iteration in range(max_iterations):
        if miss <= tolerance:
            return OK, angle, u, miss, iteration, False
        if need_fd:
            if not _fd_jacobian(p, a, height, speed, angle, u, rtol, atol, max_time, scratch, r, r_fd, jac):
                return NOT_CONVERGED, angle, u, miss, iteration, pushed
            need_fd = False
            is_fd = True
        det = jac[0, 0] * jac[1, 1] - jac[0, 1] * jac[1, 0]
        if not abs(det) > 0.0:
            return NOT_CONVERGED, angle, u, miss, iteration, pushed
        d_angle = -(jac[1, 1] * r[0] - jac[0, 1] * r[1]) / det
        d_u = -(-jac[1, 0] * r[0] + jac[0, 0] * r[1]) / det
        factor = 1.0
        accepted = False
        for halving in range(MAX_HALVINGS):
            u_try = u + factor * d_u
            pushed = u_try < u_low or u_try > u_high
            u_try = min(max(u_try, u_low), u_high)
            angle_try = angle + factor * d_angle
            if abs(angle_try) < 0.5 * math.pi:
                try_code = _residual(p, a, height, speed, angle_try, u_try, rtol, atol, max_time, scratch, r_try)
                if try_code == OK:
                    miss_try = math.hypot(r_try[0], r_try[1])
                    if miss_try < miss:
                        accepted = True
                        break
            if not is_fd:
                break  # a Broyden Jacobian that does not help: take a fresh one first
            factor *= 0.5
        if not accepted:
            if is_fd:
                return NO_ACTUATED_GAIT if pushed else NOT_CONVERGED, angle, u, miss, iteration + 1, pushed
            need_fd = True
            continue
        # Broyden's rank-one update along the accepted step (one stride an iteration)
        step_angle = angle_try - angle
        step_u = u_try - u
        norm2 = step_angle * step_angle + step_u * step_u
        for row in range(2):
            miss_row = (r_try[row] - r[row]) - (jac[row, 0] * step_angle + jac[row, 1] * step_u)
            jac[row, 0] += miss_row * step_angle / norm2
            jac[row, 1] += miss_row * step_u / norm2
        is_fd = False
        need_fd = not miss_try < 0.25 * miss  # slow progress: a fresh Jacobian
        angle, u, miss = angle_try, u_try, miss_try
        r[0] = r_try[0]
        r[1] = r_try[1]
        out[:] = scratch
    if miss <= tolerance:
        return OK, angle, u, miss, max_iterations, False
    return NO_ACTUATED_GAIT if pushed else NOT_CONVERGED, angle, u, miss, max_iterations, pushed


@jit
def return_map_jacobian(p, a, height, speed, angle, rtol, atol, max_time, jac):
    """d(h', v')/d(h, v) at fixed (theta, u) by central differences; returns a code."""
    plus = np.zeros(N_R)
    minus = np.zeros(N_R)
    for column in range(2):
        h_plus, v_plus, h_minus, v_minus = height, speed, height, speed
        if column == 0:
            h_plus += MAP_STEP
            h_minus -= MAP_STEP
        else:
            v_plus += MAP_STEP
            v_minus -= MAP_STEP
        code = stride(p, a, h_plus, v_plus, angle, rtol, atol, max_time, plus)
        if code != OK:
            return code
        code = stride(p, a, h_minus, v_minus, angle, rtol, atol, max_time, minus)
        if code != OK:
            return code
        jac[0, column] = (plus[R_HEIGHT] - minus[R_HEIGHT]) / (2.0 * MAP_STEP)
        jac[1, column] = (plus[R_SPEED] - minus[R_SPEED]) / (2.0 * MAP_STEP)
    return OK
