"""The first (smallest-x) fixed point with the scan evaluated on demand (docs/model.md
"Return map and fixed points"): the route of ``segslip.fixed_point``, ``fixed_point_grid``,
``fixed_point_batch`` and the design sweeps.

The search: a coarse scan of ``n_scan`` points with cheap strides (scan tolerances, no
loss integrals, no sensitivities); grid intervals examined in increasing x for a sign
change, a hidden pair of close roots (``fixedpoint._hidden_pair``) or, next to a failure
boundary, a root the bisection of ``fixedpoint._probe_boundary`` reveals; the first
bracket whose root converges is the answer. Above it only sign changes and hidden pairs
are counted (failure boundaries there are not probed), so ``summary[S_N_BRACKETS]``
counts the roots the scan resolved.

The scan's points are evaluated in increasing x only as the interval search reaches
them (an interval reads grid points up to two beyond it); every scan point is a pure
function of (leg, x), so the order of evaluation changes no number. The search stops once
the first gait is proven (every interval below it examined); with ``count_solutions`` it
goes on to the end of the grid, for the count of brackets above it (``n_solutions``) and
the statuses of those grid points. Either way the first gait is the same bits: the
intervals above it change nothing below.

Each bracket is converged by ``_converge``: Illinois on the cheap strides, then
Newton at the leg's tolerances with its second full-accuracy stride run without the
variational equations (half the cost of one with them). ``tests/gaits/first_reference.py``
holds the reference this search is tested against: the same search with every scan point
evaluated first and each Newton step on the exact Jacobian.

Why no warm start from a neighbouring design: a neighbour can predict the interval of
the first root, but proving that no smaller root exists needs the sign of every scan
point below it and a probe of every failure boundary there, which is exactly the part
of the scan this search evaluates; the prediction would save nothing.

The compiled code of this module includes ``fixedpoint``'s, ``stance``'s and
``illinois``'s; a change to any of them starts a fresh numba cache (``jit.py``: the cache
directory is named by a hash of all of ``_core``'s sources).
"""

import numpy as np
from numba import prange

from . import stance as st
from .fixedpoint import (
    MAX_NEWTON,
    MODE_ANGLE,
    N_STRIDE_CODES,
    N_SUMMARY,
    NEWTON_TOL,
    NO_FIXED_POINT,
    NOT_CONVERGED,
    RESIDUAL_TOL,
    S_COUNTS,
    S_EVALUATIONS,
    S_N_BRACKETS,
    S_N_ROOTS,
    S_OK_MAX,
    S_OK_MIN,
    S_STATUS,
    SPEED_MISMATCH_TOL,
    _illinois,
    _interval_brackets,
    _refine,
    _valley,
    angle_range,
    energy_eigenvalue,
    evaluate,
    gait_state,
    loose_copy,
)
from .jit import jit, jit_inline, jit_parallel
from .layouts import B_DH, B_RH, B_RL, B_XH, B_XL, N_BRACKET_COLS
from .legforce import P_LOSSES, P_SENSITIVITY


@jit
def _reset(summary, first_out):
    """``summary`` and ``first_out`` as ``fixedpoint._scan`` leaves them before its grid."""
    for i in range(summary.shape[0]):
        summary[i] = 0.0
    summary[S_OK_MIN] = np.inf
    summary[S_OK_MAX] = -np.inf
    for i in range(st.N_OUT):
        first_out[i] = np.nan


@jit_inline
def _scan_upto(q, mode, a, b, lower, upper, n_scan, last, done, xs, codes, rs, summary, out, traj):
    """Scan points ``done .. last`` (capped at the grid's end) with the arithmetic of
    ``fixedpoint._scan``, counted into ``summary``; returns the new number done."""
    stop = min(last, n_scan - 1)
    for i in range(done, stop + 1):
        x = lower + (upper - lower) * i / (n_scan - 1)
        xs[i] = x
        code, r, _dr, _m = evaluate(q, mode, x, a, b, out, traj)
        codes[i] = code
        rs[i] = r
        if 0 <= code < N_STRIDE_CODES:
            summary[S_COUNTS + code] += 1.0
        if code == st.OK:
            summary[S_OK_MIN] = min(summary[S_OK_MIN], r)
            summary[S_OK_MAX] = max(summary[S_OK_MAX], r)
    return max(done, stop + 1)


@jit_inline
def _accurate_ends(p, mode, a, b, xl, xh, out, traj, subs):
    """The end of ``_converge`` when its Newton steps leave the bracket: the
    safeguarded Newton of ``_refine`` on the accurate bracket ends (split by ``_valley``
    when they no longer bracket). Returns (found, x, r, speed mismatch, strides)."""
    cl, rl, dl, _m = evaluate(p, mode, xl, a, b, out, traj)
    ch, rh, dh, _m = evaluate(p, mode, xh, a, b, out, traj)
    full = 2
    if cl != st.OK or ch != st.OK:
        return False, np.nan, np.nan, np.nan, full
    if (rl < 0.0) == (rh < 0.0):
        count, used = _valley(p, mode, a, b, xl, rl, dl, xh, rh, dh, out, traj, subs)
        full += used
        if count == 0:
            return False, np.nan, np.nan, np.nan, full
        xh = subs[0, B_XH]
        rh = subs[0, B_RH]
        dh = subs[0, B_DH]
    x, r, mismatch, used, code = _refine(p, mode, a, b, xl, rl, dl, xh, rh, dh, out, traj, MAX_NEWTON)
    full += used
    return code == st.OK or int(out[st.O_STATUS]) == st.OK, x, r, mismatch, full


@jit_inline
def _converge(p, p_apex, p_plain, q, mode, a, b, xl, rl, xh, rh, out, traj, subs):
    """The root in the cheap-stride bracket [xl, xh]: Illinois on ``q`` down to
    |h' - h| ~ 1e-7; a Newton step on the exact slope of ``p_apex`` (``p`` without the
    loss integrals); a second full-accuracy stride without the variational equations
    (``p_plain``: about half the cost), stepped with that same slope; Newton on ``p``;
    and the safeguarded Newton of ``_refine`` on the accurate bracket ends when a step
    leaves the bracket (``_accurate_ends``).

    The sensitivities are not in the step-size control, so ``p_plain`` gives the very
    residual ``p`` gives at that x; the step it makes is ~1e-12, whose slope error
    (~1e-8 relative) moves the next x by ~1e-20, below one ulp: the same root as Newton
    on the exact slope throughout, to |h' - h| <= NEWTON_TOL. The accepted stride is
    always on ``p`` (its Jacobian gives the eigenvalue). Returns (found, x, r, speed
    mismatch, strides on q, strides at the leg's tolerances); ``out`` holds the stride
    at x when found."""
    x, cheap, _a, _b, _c, _e = _illinois(q, mode, a, b, xl, rl, xh, rh, out, traj, 1e-7, 40)
    code, r, slope, mismatch = evaluate(p_apex, mode, x, a, b, out, traj)
    full = 1
    newton = code == st.OK and xl <= x - r / slope <= xh
    if newton:
        x = x - r / slope
        code, r, _d, mismatch = evaluate(p_plain, mode, x, a, b, out, traj)
        full += 1
        # stop where Newton on the exact slope would (a failure, a step out of the bracket)
        newton = code == st.OK and (abs(r) <= NEWTON_TOL or xl <= x - r / slope <= xh)
        if newton and abs(r) > NEWTON_TOL:
            x = x - r / slope
    if newton:
        for _n in range(4):  # Newton on p
            code, r, dr, mismatch = evaluate(p, mode, x, a, b, out, traj)
            full += 1
            if code != st.OK:
                break
            if abs(r) <= NEWTON_TOL:
                return True, x, r, mismatch, cheap, full
            x_new = x - r / dr
            if not (xl <= x_new <= xh):
                break
            x = x_new
    found, x, r, mismatch, used = _accurate_ends(p, mode, a, b, xl, xh, out, traj, subs)
    return found, x, r, mismatch, cheap, full + used


@jit
def solve_first_on_demand(p, mode, a, b, lower, upper, n_scan, n_boundary, count_solutions, summary, first_out):
    """The first (smallest-x) fixed point of ``mode`` with the unknown in [lower, upper]
    (the module docstring has the search).

    ``n_scan`` grid points, ``n_boundary`` halvings toward each failure boundary below the
    first gait; ``count_solutions`` (bool): scan on past the first gait to count the
    brackets above it, else stop there and leave ``summary[S_N_BRACKETS]`` at -1 (not
    counted) when a gait was found; ``summary`` (``layouts.SUMMARY``) as
    ``fixedpoint.solve`` fills it, ``first_out`` (N_OUT) the stride at the root. Depends
    only on its arguments.

    Returns (status, x, residual, speed mismatch, eigenvalue, strides at the leg's
    tolerances)."""
    traj = np.empty((0, st.N_TRAJ_COLS))
    out = np.empty(st.N_OUT)
    q = loose_copy(p)
    q[P_SENSITIVITY] = 0.0
    p_apex = p.copy()
    p_apex[P_LOSSES] = 0.0
    p_plain = p.copy()
    p_plain[P_SENSITIVITY] = 0.0
    subs = np.empty((2, N_BRACKET_COLS))
    found = np.empty((2, N_BRACKET_COLS))
    xs = np.empty(n_scan)
    codes = np.empty(n_scan, dtype=np.int64)
    rs = np.empty(n_scan)
    _reset(summary, first_out)
    # an interval (i, i + 1) reads grid points up to i + 2 (``_hidden_pair``)
    # (int64 bounds, as the loop's: one compiled _scan_upto, see ``stance.NO_SAMPLES``)
    done = _scan_upto(q, mode, a, b, lower, upper, n_scan, np.int64(1), np.int64(0), xs, codes, rs, summary,
                      out, traj)
    evaluations = 0
    n_brackets = 0
    status = NO_FIXED_POINT
    x = np.nan
    r = np.nan
    mismatch = np.nan
    eig = np.nan
    newton = 0
    for i in range(n_scan - 1):
        searching = status == NO_FIXED_POINT
        if not (searching or count_solutions):
            break  # the first gait is proven: every interval below it was examined
        done = _scan_upto(q, mode, a, b, lower, upper, n_scan, i + 2, done, xs, codes, rs, summary, out, traj)
        count, used = _interval_brackets(q, mode, a, b, xs, codes, rs, i, n_scan, n_boundary, searching, out,
                                         traj, found)
        evaluations += used
        n_brackets += count
        for k in range(count):
            if status != NO_FIXED_POINT:
                break
            ok, xk, rk, mk, cheap, full = _converge(p, p_apex, p_plain, q, mode, a, b, found[k, B_XL],
                                                         found[k, B_RL], found[k, B_XH], found[k, B_RH], out, traj,
                                                         subs)
            evaluations += cheap
            newton += full
            if not ok:
                continue
            x = xk
            r = rk
            mismatch = mk
            _height, speed, _angle = gait_state(mode, x, a, b)
            eig = energy_eigenvalue(out, speed)
            status = st.OK
            if not (abs(r) <= RESIDUAL_TOL and abs(mismatch) <= SPEED_MISMATCH_TOL):
                status = NOT_CONVERGED
            for j in range(st.N_OUT):
                first_out[j] = out[j]
    summary[S_N_BRACKETS] = n_brackets if (count_solutions or status == NO_FIXED_POINT) else -1
    summary[S_STATUS] = status
    summary[S_N_ROOTS] = 1 if status != NO_FIXED_POINT else 0
    summary[S_EVALUATIONS] = done + evaluations + newton
    return status, x, abs(r), mismatch, eig, newton


@jit_inline
def _row(params, modes, a_values, b_values, lowers, uppers, i, n_scan, n_boundary, count_solutions, status, x,
         residual, mismatch, eigenvalue, strides, n_brackets, evaluations, outs):
    # one leg for every row (params has one row) or one per row
    p = params[i] if params.shape[0] > 1 else params[0]
    summary = np.empty(N_SUMMARY)
    code, xi, ri, mi, eig, used = solve_first_on_demand(p, modes[i], a_values[i], b_values[i], lowers[i],
                                                        uppers[i], n_scan, n_boundary, count_solutions,
                                                        summary, outs[i])
    status[i] = code
    x[i] = xi
    residual[i] = ri
    mismatch[i] = mi
    eigenvalue[i] = eig
    strides[i] = used
    n_brackets[i] = int(summary[S_N_BRACKETS])
    evaluations[i] = int(summary[S_EVALUATIONS])


@jit_parallel
def first_rows_parallel(params, modes, a_values, b_values, lowers, uppers, n_scan, n_boundary, count_solutions,
                        status, x, residual, mismatch, eigenvalue, strides, n_brackets, evaluations, outs):
    """``solve_first_on_demand`` on every row (mode, a, b, range), rows in parallel;
    ``params`` has one row (one leg for all) or one per row. Each row depends only on its
    inputs. Outputs per row: status, x, residual, speed mismatch, eigenvalue,
    full-accuracy strides, brackets the scan resolved, all strides, the stride at x."""
    for i in prange(a_values.shape[0]):
        _row(params, modes, a_values, b_values, lowers, uppers, i, n_scan, n_boundary, count_solutions, status, x,
             residual, mismatch, eigenvalue, strides, n_brackets, evaluations, outs)


@jit
def first_rows_serial(params, modes, a_values, b_values, lowers, uppers, n_scan, n_boundary, count_solutions,
                      status, x, residual, mismatch, eigenvalue, strides, n_brackets, evaluations, outs):
    """The same as ``first_rows_parallel`` on one thread."""
    for i in range(a_values.shape[0]):
        _row(params, modes, a_values, b_values, lowers, uppers, i, n_scan, n_boundary, count_solutions, status, x,
             residual, mismatch, eigenvalue, strides, n_brackets, evaluations, outs)


@jit_inline
def _batch_row(params, speeds, heights, i, n_scan, n_boundary, count_solutions, status, angle, eigenvalue, residual,
               iterations, n_solutions, evaluations, stride_out):
    """``solve_first_on_demand`` for the touchdown angle at the row's apex speed and
    height; an infeasible row (height <= 0 or speed < 0) is ``NO_FIXED_POINT``."""
    summary = np.empty(N_SUMMARY)
    height = heights[i]
    speed = speeds[i]
    if not (height > 0.0 and speed >= 0.0):
        status[i] = NO_FIXED_POINT
        n_solutions[i] = 0
        for j in range(st.N_OUT):
            stride_out[i, j] = np.nan
        return
    lower, upper = angle_range(height)
    # the mode as an int64, as the other callers pass it: a literal would compile the whole search again
    code, x, res, _mismatch, eig, newton = solve_first_on_demand(params[i], np.int64(MODE_ANGLE), height, speed,
                                                                 lower, upper, n_scan, n_boundary,
                                                                 count_solutions, summary, stride_out[i])
    status[i] = code
    n_solutions[i] = int(summary[S_N_BRACKETS]) if code != NO_FIXED_POINT else 0  # -1: not counted
    evaluations[i] = int(summary[S_EVALUATIONS])
    iterations[i] = newton
    if code != NO_FIXED_POINT:
        angle[i] = x
        eigenvalue[i] = eig
        residual[i] = res


@jit_parallel
def batch_parallel(params, speeds, heights, n_scan, n_boundary, count_solutions, status, angle, eigenvalue, residual,
                   iterations, n_solutions, evaluations, stride_out):
    """Touchdown angle of the gait at each row's apex (speed, height), rows in parallel
    (``solve_first_on_demand``; ``params`` has one row per request); the kernel of
    ``segslip.gaits.fixed_point_batch``."""
    for i in prange(speeds.shape[0]):
        _batch_row(params, speeds, heights, i, n_scan, n_boundary, count_solutions, status, angle, eigenvalue,
                   residual, iterations, n_solutions, evaluations, stride_out)


@jit
def batch_serial(params, speeds, heights, n_scan, n_boundary, count_solutions, status, angle, eigenvalue, residual,
                 iterations, n_solutions, evaluations, stride_out):
    """The same as ``batch_parallel`` on one thread."""
    for i in range(speeds.shape[0]):
        _batch_row(params, speeds, heights, i, n_scan, n_boundary, count_solutions, status, angle, eigenvalue,
                   residual, iterations, n_solutions, evaluations, stride_out)
