"""One apex-to-apex stride of the passive spring-legged runner, compiled.

docs/model.md "Bodies and phases": ballistic flight in closed form; stance integrated in
Cartesian coordinates about the foot with the DOP853 helpers of ``dop853``; liftoff
and the failure events located on the step's continuous extension. The loss integrals
(docs/model.md "Losses") and the force's integral over the step ride along as extra states;
the ground spring-damper is advanced in closed form over each accepted step from that
integral's continuous extension (``ground``; docs/model.md "Numerics");
with ``P_SENSITIVITY`` set, the variational equations for the derivatives of the stance
state with respect to (apex height, apex speed, touchdown angle, ln stiffness) ride along
too, and the liftoff event-time correction makes the returned Jacobian of the next apex
exact (docs/model.md "Return map and fixed points").

State vector during stance (foot at the origin), in blocks:
    0..3        X, Y, Xd, Yd
    4..19       (with P_SENSITIVITY) d(X, Y, Xd, Yd)/d(height, speed, angle, ln stiffness),
                one block of four per parameter
    L + 0..2    (with P_LOSSES; L = 4 or 20) the loss block:
      L + 0     leg damper loss, integral of b (dq/dl l_dot)^2   (eq. 13)
      L + 1     integral of l1 l2 |sin phi| dt (mobility, eq. 18, for its stance mean)
      L + 2     integral of F over the current step (reset to 0 at each step's start)
The hip state is error-controlled at (rtol, atol), the two loss integrals at the looser
(loss rtol, loss atol); the step's force integral and the sensitivities ride along on
the same steps. The ground's deflection lg (eq. 14), its damper loss (eq. 15) and the
work done on it (a balance check) live in the ``ground`` scratch array.

The integrator reads like scipy's ``integrate/_ivp`` (``rk.py``, ``ivp.py``), one role
per function, all inlined into ``stride_kernel`` by numba:
``touchdown`` (closed-form flight), ``rk_step`` (one DOP853 step), ``step_error`` and
``rejected_step_size`` (error control), ``detect_events`` / ``handle_events`` (the
events on the continuous extension, in ``events``), ``sample_step`` (trajectory rows), ``integrate_stance``
(the step loop), ``liftoff`` (the next apex), ``record_losses`` and ``liftoff_jacobian``
(the event-time correction of the sensitivities). ``stride_kernel`` allocates the arrays
once (``stance_workspace``); the step loop and the event locator run without numba's
reference counting (``jit_no_refcount``), which would otherwise cost an atomic
increment and decrement per inlined helper call and array.
"""

import math

import numpy as np

from .jit import jit, jit_inline, jit_no_refcount

from . import dop853 as rk
from . import ground as gr
# the output vector's and the trajectory's slots (O_*, N_OUT, T_*, N_TRAJ_COLS), the status
# codes and the stance state's layout, declared in ``layouts``; imported by name here, they
# are this module's globals, which numba folds
from .layouts import *  # noqa: F403
from .events import (
    EV_LIFTOFF,
    N_EVENTS,
    detect_events,
    event_values,
    extrema_wanted,
    fold_certain,
    handle_events,
    terminal_status,
)
from .legforce import (
    P_GROUND_STIFFNESS,
    P_DAMPER,
    P_KIND,
    P_LOSSES,
    P_MAX_STANCE_TIME,
    P_ATOL,
    P_RTOL,
    P_RTOL_LOSS,
    P_ATOL_LOSS,
    P_SENSITIVITY,
    P_SHANK,
    P_THIGH,
    STRAIGHT,
    force_and_slope,
    knee_angle,
    knee_cosine,
    peak_force_on,
    spring_rate_factor,
)


# With the losses on, the hip is held at a tenth of (rtol, atol) and the terminal state is
# stepped to, not interpolated (``end_state``). The full stride is the one reported and
# checked (energy conserved to 1e-10, a gait mapping to itself to 1e-11): at the apex
# map's own steps and with the interpolated end its energy error reaches ~3e-10 on knee
# legs, with both ~2e-12 (docs/model.md "Numerics").
FULL_STRIDE_HIP_FACTOR = 0.1


@jit_inline
def loss_offset(p):
    """Index of the loss block: after the sensitivities when they ride along."""
    return N_MECH + (N_SENS if p[P_SENSITIVITY] > 0.0 else 0)


@jit_inline
def state_size(p):
    """Length of the stance state vector: hip, sensitivities if on, loss block if on."""
    return loss_offset(p) + (N_LOSS if p[P_LOSSES] > 0.0 else 0)

MAX_STANCE_TIME = 50.0  # default bound, in sqrt(l0/g); a stance is ~pi/sqrt(r)
MAX_STEPS = 100_000
MIN_STEP = 1e-14

# constant integer arguments of compiled calls as np.int64, not Python ints: numba types a
# literal int passed to a compiled function as its own type (Literal[int](0)) and compiles
# the callee once more for it beside the int64 version (the stride kernel: ~20 s)
NO_SAMPLES = np.int64(0)  # samples_per_step of a stride without trajectory


@jit_inline
def stance_rhs(t, z, p, out, row):
    """Right-hand side of the stance equations (docs/model.md "Bodies and phases").

    Passive dynamics: the dampers and the ground only accumulate losses (one-way).
    Writes ``out[row, :]`` (a row of the stage matrix: no array views in the hot loop)."""
    x = z[0]
    y = z[1]
    xd = z[2]
    yd = z[3]
    l = math.sqrt(x * x + y * y)
    force, slope = force_and_slope(p, l)
    inv_l = 1.0 / l
    ux = x * inv_l
    uy = y * inv_l
    out[row, 0] = xd
    out[row, 1] = yd
    out[row, 2] = force * ux
    out[row, 3] = force * uy - 1.0
    if p[P_LOSSES] > 0.0:
        loss = loss_offset(p)
        l_dot = ux * xd + uy * yd
        q_dot = spring_rate_factor(p, l) * l_dot
        out[row, loss + LOSS_LEG] = p[P_DAMPER] * q_dot * q_dot
        out[row, loss + LOSS_STEP_FORCE] = force
        if int(p[P_KIND]) != STRAIGHT:
            cos_phi = knee_cosine(p, l)
            out[row, loss + LOSS_MOBILITY] = p[P_THIGH] * p[P_SHANK] * math.sqrt((1.0 - cos_phi) * (1.0 + cos_phi))
        else:
            out[row, loss + LOSS_MOBILITY] = 0.0
    if p[P_SENSITIVITY] > 0.0:
        # Jacobian of the mechanical right-hand side with respect to (X, Y)
        f_over_l = force * inv_l
        jxx = slope * ux * ux + f_over_l * uy * uy
        jxy = (slope - f_over_l) * ux * uy
        jyy = slope * uy * uy + f_over_l * ux * ux
        for j in range(N_PARAMS_SENS):
            base = N_MECH + N_MECH * j
            sx = z[base]
            sy = z[base + 1]
            out[row, base] = z[base + 2]
            out[row, base + 1] = z[base + 3]
            out[row, base + 2] = jxx * sx + jxy * sy
            out[row, base + 3] = jxy * sx + jyy * sy
        # direct dependence on the stiffness scale s (F -> s F at s = 1): F is
        # proportional to the spring constant under either normalisation, so this
        # column is d/d(ln stiffness); the public layer divides by the stiffness.
        base = N_MECH + N_MECH * 3
        out[row, base + 2] += force * ux
        out[row, base + 3] += force * uy


@jit
def initial_step(p):
    """A first step from the leg's touchdown stiffness: a stance lasts ~pi/sqrt(r)."""
    stiffness = -force_and_slope(p, 1.0)[1]
    return 0.05 / math.sqrt(max(stiffness, 1e-2))


# ---- flight ----


@jit_inline
def touchdown(p, height, speed, touchdown_angle, z, out):
    """Ballistic fall from the apex to touchdown, in closed form (docs/model.md "Bodies
    and phases"); writes the touchdown outputs and the stance's initial state ``z``
    (foot at the origin; with ``P_SENSITIVITY`` also its derivatives).

    Returns (fall_time, foot_x); fall_time is NaN when the foot never reaches the
    ground (apex height <= cos(touchdown_angle))."""
    cos_td = math.cos(touchdown_angle)
    sin_td = math.sin(touchdown_angle)
    drop = height - cos_td
    if not drop > 0.0:
        return np.nan, np.nan
    fall_time = math.sqrt(2.0 * drop)
    x_touchdown = speed * fall_time
    foot_x = x_touchdown + sin_td
    out[O_FALL_TIME] = fall_time
    out[O_FOOT_X] = foot_x
    out[O_TOUCHDOWN] = x_touchdown
    out[O_TOUCHDOWN + 1] = cos_td
    out[O_TOUCHDOWN + 2] = speed
    out[O_TOUCHDOWN + 3] = -fall_time
    z[0] = -sin_td
    z[1] = cos_td
    z[2] = speed
    z[3] = -fall_time
    if p[P_SENSITIVITY] > 0.0:
        # touchdown state as a closed-form function of (height, speed, angle, stiffness)
        z[N_MECH + 3] = -1.0 / fall_time  # d yd / d height
        z[N_MECH + N_MECH + 2] = 1.0  # d xd / d speed
        z[N_MECH + 2 * N_MECH] = -cos_td  # d X / d angle
        z[N_MECH + 2 * N_MECH + 1] = -sin_td  # d Y / d angle
        z[N_MECH + 2 * N_MECH + 3] = -sin_td / fall_time  # d yd / d angle
    return fall_time, foot_x


# ---- one step and its error control (scipy's rk_step and RungeKutta._step_impl) ----


@jit_inline
def rk_step(p, t, z, h, K, z_new, work):
    """One DOP853 step attempt of the stance loop (``dop853_step``)."""
    dop853_step(p, t, z, h, K, z_new, work)


@jit_no_refcount
def dop853_step(p, t, z, h, K, z_new, work):
    """One DOP853 step from (t, z), K[0] = f(t, z): stages 1..11 into K, the 8th-order
    solution into ``z_new`` and its derivative into K[12] (first same as last).

    Called, not inlined, like ``dense_output``: a call per step costs nothing beside the
    step, while inlining ``stance_rhs`` at every site of the step loop and ``end_state``
    would compile it once per site, and each compiled caller of the kernel optimises
    again all the code it links (``jit.py``)."""
    for s in range(1, rk.N_STAGES):
        rk.stage_state(z, K, s, h, work)
        stance_rhs(t + rk.C[s] * h, work, p, K, s)
    rk.solution_update(z, K, h, z_new)
    stance_rhs(t + h, z_new, p, K, rk.N_STAGES)


@jit_inline
def step_error(p, z, z_new, K, h):
    """Scaled error norm of the step (<= 1: accept): the hip state at (rtol, atol), the
    leg-loss and mobility integrals (when integrated) at (loss rtol, loss atol); the
    step's force integral and the sensitivities uncontrolled (the hip's steps carry them)."""
    loss = loss_offset(p)
    hip = 1.0
    loose_end = loss
    if p[P_LOSSES] > 0.0:
        hip = FULL_STRIDE_HIP_FACTOR
        loose_end = loss + N_LOSS_CONTROLLED
    return rk.error_norm(z, z_new, K, h, N_MECH, hip * p[P_RTOL], hip * p[P_ATOL], loss, loose_end,
                         p[P_RTOL_LOSS], p[P_ATOL_LOSS])


@jit_inline
def rejected_step_size(h, error):
    """The smaller step to retry after a rejected one; a NaN error (a stage past a
    singularity of the force law) quarters it."""
    if error == error:
        return h * max(rk.MIN_FACTOR, rk.SAFETY * error**rk.ERROR_EXPONENT)
    return h * 0.25


@jit_no_refcount
def dense_output(p, t, z, z_new, K, h, Q, work):
    """The step's continuous extension: the three extra stages, then Q (called, not
    inlined: see ``dop853_step``)."""
    for s in range(rk.N_STAGES + 1, rk.N_STAGES_EXTENDED):
        rk.stage_state(z, K, s, h, work)
        stance_rhs(t + rk.C[s] * h, work, p, K, s)
    rk.dense_coefficients(z, z_new, K, h, Q)


@jit_inline
def force_extension(p, z, z_new, K, h, Q, work, column):
    """The continuous extension of the step's force integral (state ``column``) alone, for
    the ground on a step without events or samples: the three extra stages need only the
    hip's stage state, its rates and the force there (the hip equations of
    ``stance_rhs``), and Q only that column."""
    for s in range(rk.N_STAGES + 1, rk.N_STAGES_EXTENDED):
        rk.stage_state_head(z, K, s, h, work, N_MECH)
        x = work[0]
        y = work[1]
        l = math.sqrt(x * x + y * y)
        force = force_and_slope(p, l)[0]
        K[s, 0] = work[2]
        K[s, 1] = work[3]
        K[s, 2] = force * x / l
        K[s, 3] = force * y / l - 1.0
        K[s, column] = force
    rk.dense_coefficients_of(z, z_new, K, h, Q, column)


# ---- the accepted step: its end at an event, its samples, its continuous extension, the ground ----


@jit_inline
def end_state(p, t, z, h, event_theta, K, Q, z_new, work):
    """The state at the terminal event, at fraction ``event_theta`` of the step, into z_new.

    With the losses on (the stride that is reported), one more DOP853 step from the
    step's start to the event (K[0] still holds f there): 8th order, where the continuous
    extension is 7th order and its error dominated the next apex. The apex map alone
    interpolates (a step less: its own accuracy suffices for the fixed-point scans). The
    step to the event completes the last accepted step; it is not a step attempt."""
    if p[P_LOSSES] > 0.0:
        dop853_step(p, t, z, event_theta * h, K, z_new, work)
    else:
        rk.dense_eval(z, Q, event_theta, z_new, z.shape[0])


@jit_no_refcount
def sample_step(p, t, h, z, Q, event_theta, samples_per_step, traj, rows, work, ground):
    """Append ``samples_per_step`` dense rows (t, X, Y, Xd, Yd, lg) of the accepted
    step, up to its end fraction ``event_theta``, while ``traj`` has room (lg from the
    ground's propagator over the step's first fraction theta)."""
    losses = p[P_LOSSES] > 0.0
    for j in range(samples_per_step):
        theta = (j + 1.0) / samples_per_step * event_theta
        if rows < traj.shape[0]:
            rk.dense_eval(z, Q, theta, work, N_MECH)
            traj[rows, T_TIME] = t + theta * h
            for c in range(N_MECH):
                traj[rows, T_STATE + c] = work[c]
            lg = 0.0
            if losses:
                lg = gr.ground_advance(p, ground[gr.G_DEFLECTION], h, theta, ground)[0]
            traj[rows, T_GROUND] = lg
            rows += 1
    return rows


@jit_inline
def extend_step(p, t, z, z_new, K, h, Q, work, full, ground):
    """The accepted step's continuous extension: of the whole state when ``full`` (events
    or samples), else (with the losses on) of the force integral alone; then, with the
    losses on, the step's force polynomial for the ground."""
    step_force = loss_offset(p) + LOSS_STEP_FORCE
    if full:
        dense_output(p, t, z, z_new, K, h, Q, work)
    elif p[P_LOSSES] > 0.0:
        force_extension(p, z, z_new, K, h, Q, work, step_force)
    if p[P_LOSSES] > 0.0:
        gr.force_polynomial(Q, step_force, h, ground)


@jit_inline
def advance_ground(p, h, event_theta, ground):
    """Carry the ground (deflection, damper loss, work) over the accepted step's first
    ``event_theta`` with its exact propagator (``ground``; docs/model.md "Numerics")."""
    lg, damping, work_done = gr.ground_advance(p, ground[gr.G_DEFLECTION], h, event_theta, ground)
    ground[gr.G_DEFLECTION] = lg
    ground[gr.G_DAMPING] += damping
    ground[gr.G_WORK] += work_done


# ---- the stance ----


@jit_inline
def stance_workspace(n):
    """The stance's arrays for a state of n components, in one allocation per stride:
    the state (zeros), the stages K, the dense-output coefficients Q, the step's end
    state, a scratch state, the event functions at the step's start and end, and the
    ground's scratch (``ground``; deflection, loss and work zero at touchdown)."""
    n_stages = rk.N_STAGES_EXTENDED * n
    n_dense = rk.INTERPOLATOR_POWER * n
    block = np.empty(n_stages + n_dense + 3 * n + 2 * N_EVENTS + gr.N_GROUND)
    K = block[:n_stages].reshape((rk.N_STAGES_EXTENDED, n))
    Q = block[n_stages:n_stages + n_dense].reshape((rk.INTERPOLATOR_POWER, n))
    start = n_stages + n_dense
    z = block[start:start + n]
    z[:] = 0.0
    z_new = block[start + n:start + 2 * n]
    work = block[start + 2 * n:start + 3 * n]
    g_old = block[start + 3 * n:start + 3 * n + N_EVENTS]
    g_new = block[start + 3 * n + N_EVENTS:start + 3 * n + 2 * N_EVENTS]
    ground = block[start + 3 * n + 2 * N_EVENTS:]
    ground[:] = 0.0
    return z, K, Q, z_new, work, g_old, g_new, ground


@jit_no_refcount
def initial_rates(z, p, K):
    """K[0] = f(0, z), the rates at touchdown (a call once per stride: one inlined copy of
    ``stance_rhs`` fewer to compile)."""
    stance_rhs(0.0, z, p, K, 0)


@jit_no_refcount
def integrate_stance(p, z, K, Q, z_new, work, g_old, g_new, ground, traj, samples_per_step, out):
    """Integrate the stance from touchdown state ``z`` to the first terminal event
    (scipy's ``solve_ivp`` loop); the arrays are ``stance_workspace``'s. With the losses
    on, every accepted step builds its continuous extension, from which the ground is
    advanced (``advance_ground``).

    On return ``z`` holds the state at the end; writes the step counts and the end time
    into ``out``. Returns (status, end time, shortest leg length, trajectory rows); the
    status is OK at liftoff, else the failure that ended the stance."""
    n = z.shape[0]
    max_time = p[P_MAX_STANCE_TIME] if p[P_MAX_STANCE_TIME] > 0.0 else MAX_STANCE_TIME
    event_values(z, p, g_old)
    g_old[EV_LIFTOFF] = -1.0  # l = 1 at touchdown and l_dot < 0: the stance starts inside
    initial_rates(z, p, K)
    t = 0.0
    h = initial_step(p)
    min_length = np.inf
    status = NO_LIFTOFF
    rows = 0
    steps = 0
    rejected = 0
    while t < max_time and steps < MAX_STEPS:
        rk_step(p, t, z, h, K, z_new, work)
        error = step_error(p, z, z_new, K, h)
        if not (error <= 1.0):  # also catches NaN from a stage past a singularity
            rejected += 1
            h = rejected_step_size(h, error)
            if not h >= MIN_STEP:  # also a NaN step from a NaN force law
                status = STEP_SIZE_UNDERFLOW
                break
            continue
        steps += 1
        any_event = detect_events(p, z_new, g_old, g_new)
        extend_step(p, t, z, z_new, K, h, Q, work, any_event or samples_per_step > 0, ground)
        terminal = -1
        event_theta = 1.0
        if any_event:
            terminal, event_theta, min_length = handle_events(p, z, Q, g_old, g_new, work, min_length)
        if samples_per_step > 0:
            rows = sample_step(p, t, h, z, Q, event_theta, samples_per_step, traj, rows, work, ground)
        if p[P_LOSSES] > 0.0:
            advance_ground(p, h, event_theta, ground)
            z_new[loss_offset(p) + LOSS_STEP_FORCE] = 0.0  # the next step's force integral starts at 0
        if terminal >= 0:
            end_state(p, t, z, h, event_theta, K, Q, z_new, work)
            t = t + event_theta * h
            status = terminal_status(terminal)
            for i in range(n):
                z[i] = z_new[i]
            break
        if fold_certain(p, z_new, g_new):
            t += h
            status = LEG_FOLDED
            for i in range(n):
                z[i] = z_new[i]
            break
        for i in range(n):
            z[i] = z_new[i]
            K[0, i] = K[rk.N_STAGES, i]
        for e in range(N_EVENTS):
            g_old[e] = g_new[e]
        t += h
        h *= rk.step_factor(error)
    out[O_STEPS] = steps
    out[O_REJECTED] = rejected
    out[O_EVENT_TIME] = t
    return status, t, min_length, rows


# ---- liftoff ----


@jit_inline
def liftoff(p, z, stance_time, fall_time, foot_x, min_length, out):
    """The rise to the next apex, in closed form, from the liftoff state ``z``; writes
    the stride's outputs. Returns OK, LIFTOFF_DESCENDING or BOUNCES_BACKWARD."""
    x_lo = z[0]
    y_lo = z[1]
    xd_lo = z[2]
    yd_lo = z[3]
    out[O_STANCE_TIME] = stance_time
    out[O_LIFTOFF] = foot_x + x_lo
    out[O_LIFTOFF + 1] = y_lo
    out[O_LIFTOFF + 2] = xd_lo
    out[O_LIFTOFF + 3] = yd_lo
    if not yd_lo > 0.0:
        return LIFTOFF_DESCENDING
    if not xd_lo > 0.0:
        return BOUNCES_BACKWARD
    rise_time = yd_lo
    out[O_RISE_TIME] = rise_time
    out[O_APEX_HEIGHT] = y_lo + 0.5 * yd_lo * yd_lo
    out[O_APEX_SPEED] = xd_lo
    stride_time = fall_time + stance_time + rise_time
    stride_length = foot_x + x_lo + xd_lo * rise_time
    out[O_STRIDE_TIME] = stride_time
    out[O_STRIDE_LENGTH] = stride_length
    out[O_MEAN_SPEED] = stride_length / stride_time
    if not extrema_wanted(p):
        return OK  # left NaN
    if not min_length < np.inf:
        min_length = 1.0  # no interior minimum located (cannot happen after a touchdown)
    out[O_MIN_LENGTH] = min_length
    out[O_PEAK_FORCE] = peak_force_on(p, min_length, 1.0)
    if int(p[P_KIND]) != STRAIGHT:
        out[O_MIN_KNEE_ANGLE] = knee_angle(p, min_length)
    return OK


@jit_inline
def record_losses(p, z, ground, out):
    """The loss integrals at liftoff (docs/model.md "Losses", eqs. 13-15, 18)."""
    loss = loss_offset(p)
    out[O_LEG_LOSS] = z[loss + LOSS_LEG]
    out[O_GROUND_DAMPING_LOSS] = ground[gr.G_DAMPING]
    lg = ground[gr.G_DEFLECTION]
    out[O_GROUND_STORED] = 0.5 * p[P_GROUND_STIFFNESS] * lg * lg
    out[O_GROUND_WORK] = ground[gr.G_WORK]
    out[O_MOBILITY_INTEGRAL] = z[loss + LOSS_MOBILITY]


@jit_inline
def liftoff_jacobian(p, stance_time, z, out):
    """d(next apex height, next apex speed)/d(height, speed, angle, ln stiffness) and
    d(stance time)/d(same), from the sensitivities at liftoff corrected for the moving
    event time (docs/model.md "Return map and fixed points"): liftoff is l = 1, so
    dt/dp = -(dl/dp) / l_dot, and each state derivative gains f * dt/dp."""
    rate = np.empty((1, z.shape[0]))
    stance_rhs(stance_time, z, p, rate, 0)
    x_lo = z[0]
    y_lo = z[1]
    yd_lo = z[3]
    ux = x_lo / math.sqrt(x_lo * x_lo + y_lo * y_lo)
    uy = y_lo / math.sqrt(x_lo * x_lo + y_lo * y_lo)
    g_rate = ux * rate[0, 0] + uy * rate[0, 1]  # d(l - 1)/dt at liftoff
    for j in range(N_PARAMS_SENS):
        base = N_MECH + N_MECH * j
        dt_dp = -(ux * z[base] + uy * z[base + 1]) / g_rate
        dy = z[base + 1] + rate[0, 1] * dt_dp
        dxd = z[base + 2] + rate[0, 2] * dt_dp
        dyd = z[base + 3] + rate[0, 3] * dt_dp
        out[O_JACOBIAN + j] = dy + yd_lo * dyd
        out[O_JACOBIAN + N_PARAMS_SENS + j] = dxd
        out[O_DSTANCE_TIME + j] = dt_dp


# ---- one stride ----


@jit
def stride_kernel(p, height, speed, touchdown_angle, out, traj, samples_per_step):
    """One apex-to-apex stride of the passive runner (docs/model.md "Bodies and
    phases", "Losses", "Return map and fixed points").

    Parameters
    ----------
    p : float64 array (N_PARAMS,)
        The packed leg, ground and tolerances (``legforce`` slots).
    height, speed : float
        Apex height and forward speed [l0, sqrt(g l0)].
    touchdown_angle : float
        Leg angle from the vertical at touchdown [rad].
    out : float64 array (N_OUT,)
        Filled with the stride's outputs (``O_*`` slots); NaN where not reached.
    traj : float64 array (rows, N_TRAJ_COLS)
        Receives dense stance samples (t, X, Y, Xd, Yd, lg); may have zero rows.
    samples_per_step : int
        Dense samples per accepted step (0: none).

    Returns
    -------
    int
        Trajectory rows written. The status (``OK`` or a failure code) is ``out[O_STATUS]``;
        a failure is a status, never an exception.

    Examples
    --------
    >>> import numpy as np
    >>> from segslip._core import legforce, stance
    >>> p = np.zeros(legforce.N_PARAMS)
    >>> p[legforce.P_SPRING], p[legforce.P_L_MIN], p[legforce.P_L_MAX] = 20.0, -1.0, np.inf
    >>> p[legforce.P_RTOL], p[legforce.P_ATOL] = 1e-11, 1e-12
    >>> out = np.empty(stance.N_OUT)
    >>> rows = stance.stride_kernel(p, 1.05, 1.6, np.radians(25.0), out, np.empty((0, 6)), 0)
    >>> int(out[stance.O_STATUS]) == stance.OK, bool(abs(out[stance.O_APEX_SPEED] - 1.6) < 0.1)
    (True, True)
    """
    for i in range(N_OUT):
        out[i] = np.nan
    out[O_STEPS] = 0.0
    out[O_REJECTED] = 0.0
    z, K, Q, z_new, work, g_old, g_new, ground = stance_workspace(state_size(p))
    fall_time, foot_x = touchdown(p, height, speed, touchdown_angle, z, out)
    if not fall_time == fall_time:
        out[O_STATUS] = NO_TOUCHDOWN
        return 0
    status, stance_time, min_length, rows = integrate_stance(p, z, K, Q, z_new, work, g_old, g_new, ground,
                                                             traj, samples_per_step, out)
    if status == OK:
        status = liftoff(p, z, stance_time, fall_time, foot_x, min_length, out)
    if status == OK:
        if p[P_LOSSES] > 0.0:
            record_losses(p, z, ground, out)
        if p[P_SENSITIVITY] > 0.0:
            liftoff_jacobian(p, stance_time, z, out)
    out[O_STATUS] = status
    return rows


@jit
def stride_batch_serial(params, heights, speeds, touchdown_angles, out):
    """Many strides in a row on one thread, one row of ``params`` each (benchmarks);
    statuses, never exceptions."""
    n = heights.shape[0]
    traj = np.empty((0, N_TRAJ_COLS))
    for i in range(n):
        stride_kernel(params[i], heights[i], speeds[i], touchdown_angles[i], out[i], traj, 0)
