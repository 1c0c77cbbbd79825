"""Fixed points of the apex return map, compiled (MODEL.md "Return map and fixed points").

One unknown is solved from one condition, ``next apex height = apex height``; energy
conservation of the passive map then gives ``|next speed| = speed``, and a stride only
completes (status OK) with a forward liftoff speed, so every root reported here also has
``next speed = +speed`` (no bounce-back roots). The residual is |next height - height|
(<= RESIDUAL_TOL); the speed mismatch is measured too and must stay within the
integrator's energy drift (SPEED_MISMATCH_TOL), or the root is ``not_converged``.

Modes (the unknown ``x`` and the two given numbers ``a``, ``b``):
    MODE_ANGLE              x = touchdown angle [rad];  a = height, b = speed
    MODE_HEIGHT_AT_ENERGY   x = apex height;            a = angle,  b = energy, speed = sqrt(2 (E - h))
    MODE_HEIGHT_AT_SPEED    x = apex height;            a = angle,  b = speed
    MODE_SPEED              x = apex speed;             a = angle,  b = height

Algorithm: a scan of the unknown's feasible range on a grid; brackets from sign changes,
from valleys of the residual between grid points (the exact derivative at the grid points
reveals two close roots with no sign change between them), and from the last completing
stride next to a failure boundary (located by bisection); then safeguarded Newton on the
exact Jacobian (variational equations of ``_stance``) inside each bracket.

The eigenvalue on the energy level (MODEL.md): with ``v = sqrt(2 (E - h))``,
``eig = dh'/dh - dh'/dv / v`` at the fixed point; the other eigenvalue of DF is 1.
"""

import math

import numpy as np
from numba import prange

from ._jit import jit, jit_parallel
from . import _stance as st

MODE_ANGLE = 0
MODE_HEIGHT_AT_ENERGY = 1
MODE_HEIGHT_AT_SPEED = 2
MODE_SPEED = 3
N_MODES = 4

# statuses beyond the stride's (segslip.status.Status carries their names)
NO_FIXED_POINT = 100
NOT_CONVERGED = 101

N_STRIDE_CODES = 9  # stride status codes 0..8, counted over the scan for the reason
MAX_ROOTS = 16
MAX_BRACKETS = 64

RESIDUAL_TOL = 1e-12  # accepted |next height - height| (the solved condition)
# accepted |next speed - speed|: energy conservation makes it the integrator's energy drift
# (~1e-13, up to ~1e-11 for soft legs at high speed); a bounce-back root would be ~2 speed
SPEED_MISMATCH_TOL = 1e-10
NEWTON_TOL = 2e-14  # Newton stops on |h' - h| below this (well under RESIDUAL_TOL)
MAX_NEWTON = 60
EXTREMUM_STEPS = 8  # secant steps on r' looking for a hidden pair of roots

# slots of the per-row summary vector
S_STATUS = 0
S_N_ROOTS = 1
S_OK_MIN = 2  # min and max of h' - h over the completing grid strides (for the reason)
S_OK_MAX = 3
S_EVALUATIONS = 4  # strides run for this row
S_COUNTS = 5  # N_STRIDE_CODES counts of grid statuses
N_SUMMARY = S_COUNTS + N_STRIDE_CODES

# columns of the per-root table
R_X = 0
R_RESIDUAL = 1
R_ITERATIONS = 2
R_EIGENVALUE = 3
R_STATUS = 4
R_HEIGHT = 5
R_SPEED = 6
R_ANGLE = 7
R_SPEED_MISMATCH = 8
N_ROOT_COLS = 9


@jit
def gait_state(mode, x, a, b):
    """(apex height, apex speed, touchdown angle [rad]) of unknown ``x`` in ``mode``."""
    if mode == MODE_ANGLE:
        return a, b, x
    if mode == MODE_HEIGHT_AT_ENERGY:
        return x, math.sqrt(max(2.0 * (b - x), 0.0)), a
    if mode == MODE_HEIGHT_AT_SPEED:
        return x, b, a
    return b, x, a


@jit
def evaluate(p, mode, x, a, b, out, traj):
    """One stride at unknown ``x``: (stride status, r = h' - h, dr/dx, speed mismatch).

    dr/dx comes from the exact Jacobian ``out[O_JACOBIAN]`` (``p`` must request it)."""
    height, speed, angle = gait_state(mode, x, a, b)
    st.stride_kernel(p, height, speed, angle, out, traj, 0)
    status = int(out[st.O_STATUS])
    if status != st.OK:
        return status, np.nan, np.nan, np.nan
    r = out[st.O_APEX_HEIGHT] - height
    speed_mismatch = out[st.O_APEX_SPEED] - speed
    j = st.O_JACOBIAN
    if mode == MODE_ANGLE:
        dr = out[j + 2]
    elif mode == MODE_HEIGHT_AT_ENERGY:
        dr = out[j] - out[j + 1] / speed - 1.0
    elif mode == MODE_HEIGHT_AT_SPEED:
        dr = out[j] - 1.0
    else:
        dr = out[j + 1]
    return status, r, dr, speed_mismatch


@jit
def energy_eigenvalue(out, speed):
    """Eigenvalue of the return map restricted to the energy level (MODEL.md)."""
    j = st.O_JACOBIAN
    return out[j] - out[j + 1] / speed


@jit
def _refine(p, mode, a, b, xl, rl, dl, xh, rh, dh, out, traj, max_iter):
    """Safeguarded Newton (Newton inside a sign bracket, bisection when Newton leaves it
    or stalls). Returns (x, r, speed mismatch, evaluations, status); ``out`` holds the
    stride at the returned x."""
    # first step: Newton from the better end, else the secant point
    if abs(rl) < abs(rh):
        x = xl - rl / dl
    else:
        x = xh - rh / dh
    lo = min(xl, xh)
    hi = max(xl, xh)
    if not (lo < x < hi):
        x = xl - rl * (xh - xl) / (rh - rl)
        if not (lo < x < hi):
            x = 0.5 * (xl + xh)
    dx_old = abs(xh - xl)
    evaluations = 0
    status = -1
    r = np.nan
    mismatch = np.nan
    while evaluations < max_iter:
        status, r, dr, mismatch = evaluate(p, mode, x, a, b, out, traj)
        evaluations += 1
        if status == st.OK:
            if abs(r) <= NEWTON_TOL:
                return x, r, mismatch, evaluations, st.OK
            if (r < 0.0) == (rl < 0.0):
                xl = x
                rl = r
            else:
                xh = x
                rh = r
            lo = min(xl, xh)
            hi = max(xl, xh)
            x_new = x - r / dr
            # bisect when Newton leaves the bracket or does not halve the step (rtsafe)
            if not (lo < x_new < hi) or abs(2.0 * r) > abs(dx_old * dr):
                x_new = 0.5 * (xl + xh)
        else:
            # a failed stride inside the bracket: fall back towards the better end
            x_new = 0.5 * (x + (xl if abs(rl) < abs(rh) else xh))
        dx_old = abs(x_new - x)
        if abs(xh - xl) <= 4e-16 * max(1.0, abs(x)) or x_new == x:
            break
        x = x_new
    # the bracket collapsed or the budget ran out: accept only a small enough residual
    if status == st.OK and abs(r) <= RESIDUAL_TOL:
        return x, r, mismatch, evaluations, st.OK
    return x, r, mismatch, evaluations, NOT_CONVERGED


@jit
def _put(brackets, k, xl, rl, dl, xh, rh, dh):
    brackets[k, 0] = xl
    brackets[k, 1] = rl
    brackets[k, 2] = dl
    brackets[k, 3] = xh
    brackets[k, 4] = rh
    brackets[k, 5] = dh


@jit
def solve(p, mode, a, b, lower, upper, n_scan, n_boundary, thorough, roots, summary, first_out):
    """All fixed points of ``mode`` with the unknown in [lower, upper].

    ``roots`` (MAX_ROOTS x N_ROOT_COLS) receives the distinct roots sorted by x,
    ``summary`` (N_SUMMARY) the status, root count and what the scan saw, ``first_out``
    (N_OUT) the stride at the first root. ``thorough`` = 0: look for roots next to a
    failure boundary only where the residual heads for zero (design sweeps); 1: always.
    Depends only on its arguments (no state between calls)."""
    traj = np.empty((0, st.N_TRAJ_COLS))
    out = np.empty(st.N_OUT)
    for i in range(summary.shape[0]):
        summary[i] = 0.0
    summary[S_OK_MIN] = np.inf
    summary[S_OK_MAX] = -np.inf
    for i in range(st.N_OUT):
        first_out[i] = np.nan
    xs = np.empty(n_scan)
    codes = np.empty(n_scan, dtype=np.int64)
    rs = np.empty(n_scan)
    drs = np.empty(n_scan)
    evaluations = 0
    for i in range(n_scan):
        x = lower + (upper - lower) * i / (n_scan - 1)
        xs[i] = x
        code, r, dr, _m = evaluate(p, mode, x, a, b, out, traj)
        evaluations += 1
        codes[i] = code
        rs[i] = r
        drs[i] = dr
        if 0 <= code < N_STRIDE_CODES:
            summary[S_COUNTS + code] += 1.0
        if code == st.OK:
            summary[S_OK_MIN] = min(summary[S_OK_MIN], r)
            summary[S_OK_MAX] = max(summary[S_OK_MAX], r)

    # ---- brackets: (xl, rl, dl, xh, rh, dh) with rl, rh of opposite signs ----
    brackets = np.empty((MAX_BRACKETS, 6))
    n_brackets = 0
    for i in range(n_scan - 1):
        if n_brackets > MAX_BRACKETS - 2:
            break
        ok_left = codes[i] == st.OK
        ok_right = codes[i + 1] == st.OK
        if ok_left and ok_right:
            r0 = rs[i]
            r1 = rs[i + 1]
            if (r0 < 0.0) != (r1 < 0.0):
                _put(brackets, n_brackets, xs[i], r0, drs[i], xs[i + 1], r1, drs[i + 1])
                n_brackets += 1
                continue
            d0 = drs[i]
            d1 = drs[i + 1]
            valley = r0 > 0.0 and d0 < 0.0 and d1 > 0.0
            peak = r0 < 0.0 and d0 > 0.0 and d1 < 0.0
            if not (valley or peak):
                continue
            # an extremum lies between: does it cross zero? (secant on r')
            lo = xs[i]
            hi = xs[i + 1]
            dlo = d0
            dhi = d1
            for _k in range(EXTREMUM_STEPS):
                xm = lo - dlo * (hi - lo) / (dhi - dlo)
                margin = 1e-3 * (hi - lo)
                xm = min(max(xm, lo + margin), hi - margin)
                code, rm, dm, _m = evaluate(p, mode, xm, a, b, out, traj)
                evaluations += 1
                if code != st.OK:
                    break
                if (rm < 0.0) != (r0 < 0.0):
                    _put(brackets, n_brackets, xs[i], r0, d0, xm, rm, dm)
                    _put(brackets, n_brackets + 1, xm, rm, dm, xs[i + 1], r1, d1)
                    n_brackets += 2
                    break
                if abs(dm) * (hi - lo) < 0.01 * abs(rm):
                    break  # the extremum is located and stays on one side of zero
                if (dm < 0.0) == (dlo < 0.0):
                    lo = xm
                    dlo = dm
                else:
                    hi = xm
                    dhi = dm
        elif ok_left != ok_right:
            # a failure boundary: a root may sit between the completing grid stride and it
            if ok_left:
                x_ok = xs[i]
                x_bad = xs[i + 1]
                r_ok = rs[i]
                d_ok = drs[i]
            else:
                x_ok = xs[i + 1]
                x_bad = xs[i]
                r_ok = rs[i + 1]
                d_ok = drs[i + 1]
            if thorough == 0:
                predicted = r_ok + 2.0 * d_ok * (x_bad - x_ok)
                if not ((predicted < 0.0) != (r_ok < 0.0)):
                    continue
            x_edge = x_ok
            r_edge = r_ok
            d_edge = d_ok
            for _k in range(n_boundary):
                xm = 0.5 * (x_edge + x_bad)
                code, rm, dm, _m = evaluate(p, mode, xm, a, b, out, traj)
                evaluations += 1
                if code == st.OK:
                    x_edge = xm
                    r_edge = rm
                    d_edge = dm
                    if (r_edge < 0.0) != (r_ok < 0.0):
                        break
                else:
                    x_bad = xm
            if x_edge != x_ok and (r_edge < 0.0) != (r_ok < 0.0):
                _put(brackets, n_brackets, x_ok, r_ok, d_ok, x_edge, r_edge, d_edge)
                n_brackets += 1

    # ---- refine every bracket ----
    n_roots = 0
    for k in range(n_brackets):
        if n_roots >= MAX_ROOTS:
            break
        x, r, mismatch, used, code = _refine(p, mode, a, b, brackets[k, 0], brackets[k, 1], brackets[k, 2],
                                            brackets[k, 3], brackets[k, 4], brackets[k, 5], out, traj, MAX_NEWTON)
        evaluations += used
        residual = abs(r)
        if code == st.OK and not (residual <= RESIDUAL_TOL and abs(mismatch) <= SPEED_MISMATCH_TOL):
            code = NOT_CONVERGED
        height, speed, angle = gait_state(mode, x, a, b)
        # brackets come in increasing x; skip a repeat of the previous root
        if n_roots > 0 and abs(x - roots[n_roots - 1, R_X]) <= 1e-10 * max(1.0, abs(x)):
            continue
        roots[n_roots, R_X] = x
        roots[n_roots, R_RESIDUAL] = residual
        roots[n_roots, R_SPEED_MISMATCH] = mismatch
        roots[n_roots, R_ITERATIONS] = used
        roots[n_roots, R_EIGENVALUE] = energy_eigenvalue(out, speed) if int(out[st.O_STATUS]) == st.OK else np.nan
        roots[n_roots, R_STATUS] = code
        roots[n_roots, R_HEIGHT] = height
        roots[n_roots, R_SPEED] = speed
        roots[n_roots, R_ANGLE] = angle
        if n_roots == 0:
            for i in range(st.N_OUT):
                first_out[i] = out[i]
        n_roots += 1
    summary[S_N_ROOTS] = n_roots
    summary[S_EVALUATIONS] = evaluations
    if n_roots == 0:
        summary[S_STATUS] = NO_FIXED_POINT
    else:
        summary[S_STATUS] = roots[0, R_STATUS]
    return n_roots


@jit
def angle_range(height):
    """Feasible touchdown angles at apex height ``height``: cos(angle) < height, angle < 90 deg."""
    lower = 1e-7
    if height < 1.0:
        lower = math.acos(height) + 1e-9
    return lower, 0.5 * math.pi - 1e-7


@jit
def _batch_row(params, speeds, heights, i, n_scan, n_boundary, status, angle, eigenvalue, residual,
               iterations, n_solutions, evaluations, stride_out):
    roots = np.empty((MAX_ROOTS, N_ROOT_COLS))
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
    n = solve(params[i], MODE_ANGLE, height, speed, lower, upper, n_scan, n_boundary, 0, roots, summary,
              stride_out[i])
    status[i] = int(summary[S_STATUS])
    n_solutions[i] = n
    evaluations[i] = int(summary[S_EVALUATIONS])
    iterations[i] = 0
    if n > 0:
        angle[i] = roots[0, R_X]
        eigenvalue[i] = roots[0, R_EIGENVALUE]
        residual[i] = roots[0, R_RESIDUAL]
        iterations[i] = int(roots[0, R_ITERATIONS])


@jit_parallel
def fixed_point_batch_parallel(params, speeds, heights, n_scan, n_boundary, status, angle, eigenvalue,
                               residual, iterations, n_solutions, evaluations, stride_out):
    """Touchdown angle of the gait at each row's apex (speed, height), rows in parallel."""
    for i in prange(speeds.shape[0]):
        _batch_row(params, speeds, heights, i, n_scan, n_boundary, status, angle, eigenvalue, residual,
                   iterations, n_solutions, evaluations, stride_out)


@jit
def fixed_point_batch_serial(params, speeds, heights, n_scan, n_boundary, status, angle, eigenvalue,
                             residual, iterations, n_solutions, evaluations, stride_out):
    """The same as ``fixed_point_batch_parallel`` on one thread."""
    for i in range(speeds.shape[0]):
        _batch_row(params, speeds, heights, i, n_scan, n_boundary, status, angle, eigenvalue, residual,
                   iterations, n_solutions, evaluations, stride_out)


@jit_parallel
def solve_batch(params, modes, a_values, b_values, lowers, uppers, n_scan, n_boundary, thorough, roots,
                summaries, first_outs):
    """``solve`` for many independent requests (maps, windows), rows in parallel."""
    for i in prange(a_values.shape[0]):
        solve(params[i], modes[i], a_values[i], b_values[i], lowers[i], uppers[i], n_scan, n_boundary,
              thorough, roots[i], summaries[i], first_outs[i])
