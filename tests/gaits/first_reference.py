"""The reference of the first-gait search (``segslip._core.firstgait.solve_first_on_demand``),
kept for its tests and its benchmark (``benchmarks/bench_first_gait.py``); no package code
calls it.

``solve_first_reference`` evaluates every scan point before it searches the intervals,
and converges each bracket with Newton on the exact Jacobian at every full-accuracy
step (``_converge``); the package's search evaluates the scan as it reaches it and runs
its second full-accuracy stride without the variational equations. Both examine the
same intervals in the same order with the same brackets and failure-boundary probes, so
they agree on every gait: bit for bit but for the last ulp of the root at a few points
(``test_first_gait_on_demand.py`` says where).
"""

import numpy as np

from segslip._core import stance as st
from segslip._core.fixedpoint import (
    MAX_NEWTON,
    NEWTON_TOL,
    NO_FIXED_POINT,
    NOT_CONVERGED,
    RESIDUAL_TOL,
    SPEED_MISMATCH_TOL,
    _illinois,
    _interval_brackets,
    _refine,
    _scan,
    _valley,
    energy_eigenvalue,
    evaluate,
    gait_state,
    loose_copy,
)
from segslip._core.jit import jit
from segslip._core.layouts import (
    B_DH,
    B_RH,
    B_RL,
    B_XH,
    B_XL,
    N_BRACKET_COLS,
    S_EVALUATIONS,
    S_N_BRACKETS,
    S_N_ROOTS,
    S_STATUS,
)
from segslip._core.legforce import P_LOSSES, P_SENSITIVITY


@jit
def _converge(p, p_apex, q, mode, a, b, xl, rl, xh, rh, out, traj, subs):
    """The root in the cheap-stride bracket [xl, xh]: Illinois on ``q`` down to
    |h' - h| ~ 1e-7, Newton on the exact Jacobian of ``p`` (the leg's tolerances; its first
step on ``p_apex``, ``p`` without the loss integrals), and the
    safeguarded Newton of ``solve`` on the accurate bracket ends when that fails.
    Returns (found, x, r, speed mismatch, strides on q, strides on p); ``out`` holds the
    stride at x when found."""
    x, cheap, _a, _b, _c, _e = _illinois(q, mode, a, b, xl, rl, xh, rh, out, traj, 1e-7, 40)
    r = np.nan
    mismatch = np.nan
    full = 0
    for n in range(6):
        # the first step, from |h' - h| ~ 1e-6 (the cheap strides' accuracy), needs the
        # exact slope but not the losses: the apex map alone, a third of the time
        code, r, dr, mismatch = evaluate(p_apex if n == 0 else p, mode, x, a, b, out, traj)
        full += 1
        if code != st.OK:
            break
        if abs(r) <= NEWTON_TOL and n > 0:
            return True, x, r, mismatch, cheap, full
        x_new = x - r / dr
        if not (xl <= x_new <= xh):
            break
        x = x_new
    cl, rl2, dl2, _m = evaluate(p, mode, xl, a, b, out, traj)
    ch, rh2, dh2, _m = evaluate(p, mode, xh, a, b, out, traj)
    full += 2
    if cl != st.OK or ch != st.OK:
        return False, x, r, mismatch, cheap, full
    if (rl2 < 0.0) == (rh2 < 0.0):
        # the accurate ends no longer bracket: two close roots, or none
        count, used = _valley(p, mode, a, b, xl, rl2, dl2, xh, rh2, dh2, out, traj, subs)
        full += used
        if count == 0:
            return False, x, r, mismatch, cheap, full
        xh = subs[0, B_XH]
        rh2 = subs[0, B_RH]
        dh2 = subs[0, B_DH]
    x, r, mismatch, used, code = _refine(p, mode, a, b, xl, rl2, dl2, xh, rh2, dh2, out, traj, MAX_NEWTON)
    full += used
    found = code == st.OK or int(out[st.O_STATUS]) == st.OK
    return found, x, r, mismatch, cheap, full


@jit
def solve_first_reference(p, mode, a, b, lower, upper, n_scan, n_boundary, summary, first_out):
    """The first (smallest-x) fixed point only, every scan point evaluated first
    (docs/model.md "Return map and fixed points").

    A coarse scan of ``n_scan`` points with cheap strides (scan tolerances, no loss
    integrals, no sensitivities); grid intervals are then examined in increasing x for a
    sign change, a hidden pair of close roots (``_hidden_pair``) or, next to a failure
    boundary, a root the bisection of ``_probe_boundary`` (``n_boundary`` halvings)
    reveals; the first bracket whose root converges (``_converge``) is the answer.
    Above it only sign changes and hidden pairs are counted (failure boundaries there are
    not probed), so ``summary[S_N_BRACKETS]`` counts the roots the scan resolved.

    Returns (status, x, residual, speed mismatch, eigenvalue, strides at the leg's
    tolerances); ``summary`` as in ``solve``, ``first_out`` the stride at the root.
    Depends only on its arguments (no state between calls)."""
    traj = np.empty((0, st.N_TRAJ_COLS))
    out = np.empty(st.N_OUT)
    q = loose_copy(p)
    q[P_SENSITIVITY] = 0.0
    p_apex = p.copy()
    p_apex[P_LOSSES] = 0.0
    subs = np.empty((2, N_BRACKET_COLS))
    found = np.empty((2, N_BRACKET_COLS))
    xs, codes, rs, _drs, evaluations = _scan(q, mode, a, b, lower, upper, n_scan, summary, first_out, out, traj)
    n_brackets = 0
    status = NO_FIXED_POINT
    x = np.nan
    r = np.nan
    mismatch = np.nan
    eig = np.nan
    newton = 0
    for i in range(n_scan - 1):
        searching = status == NO_FIXED_POINT
        count, used = _interval_brackets(q, mode, a, b, xs, codes, rs, i, n_scan, n_boundary, searching, out,
                                         traj, found)
        evaluations += used
        n_brackets += count
        for k in range(count):
            if status != NO_FIXED_POINT:
                break
            ok, xk, rk, mk, cheap, full = _converge(p, p_apex, q, mode, a, b, found[k, B_XL], found[k, B_RL],
                                                   found[k, B_XH], found[k, B_RH], out, traj, subs)
            evaluations += cheap
            newton += full
            if not ok:
                continue
            x = xk
            r = rk
            mismatch = mk
            height, speed, angle = gait_state(mode, x, a, b)
            eig = energy_eigenvalue(out, speed)
            status = st.OK
            if not (abs(r) <= RESIDUAL_TOL and abs(mismatch) <= SPEED_MISMATCH_TOL):
                status = NOT_CONVERGED
            for j in range(st.N_OUT):
                first_out[j] = out[j]
    summary[S_N_BRACKETS] = n_brackets
    summary[S_STATUS] = status
    summary[S_N_ROOTS] = 1 if status != NO_FIXED_POINT else 0
    summary[S_EVALUATIONS] = evaluations + newton
    return status, x, abs(r), mismatch, eig, newton
