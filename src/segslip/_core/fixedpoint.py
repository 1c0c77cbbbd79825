"""Fixed points of the apex return map, compiled (docs/model.md "Return map and fixed points").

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
exact Jacobian (variational equations of ``stance``) inside each bracket (``solve``:
every root). The first root only, the route of ``fixed_point`` and the sweeps, is
``firstgait.solve_first_on_demand``, built from this module's helpers. Many requests at
once: ``drivers``. The layouts of the summary, root and bracket rows: ``layouts``.

The eigenvalue on the energy level (docs/model.md): with ``v = sqrt(2 (E - h))``,
``eig = dh'/dh - dh'/dv / v`` at the fixed point; the other eigenvalue of DF is 1.
"""

import math

import numpy as np

from .illinois import illinois_point, illinois_update
from .jit import jit, jit_inline
from . import stance as st
# the summary's, the roots' and the brackets' columns (S_*, R_*, B_*, their lengths), declared in ``layouts``
from .layouts import *  # noqa: F403
from .legforce import P_ATOL, P_ATOL_LOSS, P_LOSSES, P_NO_EXTREMA, P_RTOL, P_RTOL_LOSS, P_SENSITIVITY

MODE_ANGLE = 0
MODE_HEIGHT_AT_ENERGY = 1
MODE_HEIGHT_AT_SPEED = 2
MODE_SPEED = 3

# statuses beyond the stride's (segslip.model.Status carries their names)
NO_FIXED_POINT = 100
NOT_CONVERGED = 101

MAX_ROOTS = 16
MAX_BRACKETS = 64

RESIDUAL_TOL = 1e-12  # accepted |next height - height| (the solved condition)
# accepted |next speed - speed|: energy conservation makes it the integrator's energy drift
# (~1e-13, up to ~1e-11 for soft legs at high speed); a bounce-back root would be ~2 speed
SPEED_MISMATCH_TOL = 1e-10
NEWTON_TOL = 2e-14  # Newton stops on |h' - h| below this (well under RESIDUAL_TOL)
MAX_NEWTON = 60
EXTREMUM_STEPS = 16
BOUNDARY_EXTRA = 40  # first-gait search: halvings beyond n_boundary while the secant heads for zero
# full search: of its n_boundary halvings toward a failure boundary, the first PLAIN_HALVINGS
# always, the rest only while the secant heads for zero (``_probe_boundary``)
PLAIN_HALVINGS = 10

# the design-sweep scan integrates at these tolerances (the refinement at the leg's own):
# the scan only needs signs and slopes, and an endpoint this close to zero is re-run
SCAN_RTOL = 1e-6
SCAN_ATOL = 1e-8
SCAN_LOSS_RTOL = 1e-3
SCAN_LOSS_ATOL = 1e-6
SCAN_TRUST = 1e-4  # |h' - h| below this at a loose scan point: recompute it at full accuracy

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
    st.stride_kernel(p, height, speed, angle, out, traj, st.NO_SAMPLES)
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
    """Eigenvalue of the return map restricted to the energy level (docs/model.md)."""
    j = st.O_JACOBIAN
    return out[j] - out[j + 1] / speed


@jit
def _hermite_root(x0, r0, d0, x1, r1, d1):
    """Root in (x0, x1) of the cubic Hermite interpolant (r0, r1 of opposite signs), by
    bisection on the cubic (no strides); NaN when the slopes are not finite."""
    width = x1 - x0
    m0 = d0 * width
    m1 = d1 * width
    if not (math.isfinite(m0) and math.isfinite(m1)):
        return np.nan
    lo = 0.0
    hi = 1.0
    negative_low = r0 < 0.0
    for _ in range(48):
        t = 0.5 * (lo + hi)
        t2 = t * t
        t3 = t2 * t
        value = ((2.0 * t3 - 3.0 * t2 + 1.0) * r0 + (t3 - 2.0 * t2 + t) * m0
                 + (-2.0 * t3 + 3.0 * t2) * r1 + (t3 - t2) * m1)
        if (value < 0.0) == negative_low:
            lo = t
        else:
            hi = t
    return x0 + 0.5 * (lo + hi) * width


@jit
def _hermite_extremum(x0, r0, d0, x1, r1, d1):
    """Where the cubic Hermite interpolant's slope vanishes in (x0, x1) (d0, d1 of
    opposite signs), by bisection on its quadratic slope; the midpoint if not finite."""
    width = x1 - x0
    m0 = d0 * width
    m1 = d1 * width
    if not (math.isfinite(m0) and math.isfinite(m1) and math.isfinite(r0) and math.isfinite(r1)):
        return 0.5 * (x0 + x1)
    c2 = 6.0 * r0 + 3.0 * m0 - 6.0 * r1 + 3.0 * m1
    c1 = -6.0 * r0 - 4.0 * m0 + 6.0 * r1 - 2.0 * m1
    lo = 0.0
    hi = 1.0
    negative_low = m0 < 0.0
    for _ in range(48):
        t = 0.5 * (lo + hi)
        if ((c2 * t + c1) * t + m0 < 0.0) == negative_low:
            lo = t
        else:
            hi = t
    return x0 + 0.5 * (lo + hi) * width


@jit
def _refine(p, mode, a, b, xl, rl, dl, xh, rh, dh, out, traj, max_iter):
    """Safeguarded Newton (Newton inside a sign bracket, bisection when Newton leaves it
    or stalls). Returns (x, r, speed mismatch, evaluations, status); ``out`` holds the
    stride at the returned x.

    Where the loop ends without |r| <= NEWTON_TOL (the bracket collapsed to an ulp or
    the budget ran out) the best completing iterate (smallest |r|) is returned, as
    Brent's method returns its best end: near a collapse the apex height carries a noise
    of a few 1e-12 from the adaptive step sequence (docs/model.md "Return map and fixed
    points"), and the last iterate of a bracket shrinking inside that noise band is a
    draw from it, not the iteration's best estimate."""
    # first point: the root of the cubic Hermite interpolant of the bracket (values and
    # exact slopes at both ends), which usually leaves two or three Newton steps
    x = _hermite_root(xl, rl, dl, xh, rh, dh)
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
    best_x = np.nan
    best_r = np.inf
    best_signed = np.nan
    best_mismatch = np.nan
    best_out = np.empty(out.shape[0])
    while evaluations < max_iter:
        status, r, dr, mismatch = evaluate(p, mode, x, a, b, out, traj)
        evaluations += 1
        if status == st.OK:
            if abs(r) <= NEWTON_TOL:
                return x, r, mismatch, evaluations, st.OK
            if abs(r) < best_r:
                best_x = x
                best_r = abs(r)
                best_signed = r
                best_mismatch = mismatch
                best_out[:] = out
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
    # the bracket collapsed or the budget ran out: the best completing iterate, accepted
    # only with a small enough residual
    if best_r < np.inf and (status != st.OK or best_x != x):
        x = best_x
        r = best_signed
        mismatch = best_mismatch
        out[:] = best_out
        status = st.OK
    if status == st.OK and abs(r) <= RESIDUAL_TOL:
        return x, r, mismatch, evaluations, st.OK
    return x, r, mismatch, evaluations, NOT_CONVERGED


@jit
def _put(brackets, k, xl, rl, dl, xh, rh, dh):
    brackets[k, B_XL] = xl
    brackets[k, B_RL] = rl
    brackets[k, B_DL] = dl
    brackets[k, B_XH] = xh
    brackets[k, B_RH] = rh
    brackets[k, B_DH] = dh


@jit
def _valley(p, mode, a, b, x0, r0, d0, x1, r1, d1, out, traj, subs):
    """Two close roots between x0 and x1 where r has one sign at both ends? If the slopes
    say an extremum lies between and heads for zero, locate it (extremum of the cubic
    Hermite interpolant, a secant on r' would stall on one end) and split the interval
    there when r changes sign. Returns (brackets written to ``subs`` (0 or 2), strides)."""
    valley = r0 > 0.0 and d0 < 0.0 and d1 > 0.0
    peak = r0 < 0.0 and d0 > 0.0 and d1 < 0.0
    if not (valley or peak):
        return 0, 0
    lo = x0
    hi = x1
    rlo = r0
    rhi = r1
    dlo = d0
    dhi = d1
    used = 0
    for _k in range(EXTREMUM_STEPS):
        xm = _hermite_extremum(lo, rlo, dlo, hi, rhi, dhi)
        margin = 1e-3 * (hi - lo)
        xm = min(max(xm, lo + margin), hi - margin)
        code, rm, dm, _m = evaluate(p, mode, xm, a, b, out, traj)
        used += 1
        if code != st.OK:
            return 0, used
        if (rm < 0.0) != (r0 < 0.0):
            _put(subs, 0, x0, r0, d0, xm, rm, dm)
            _put(subs, 1, xm, rm, dm, x1, r1, d1)
            return 2, used
        if abs(dm) * (hi - lo) < 1e-3 * abs(rm):
            return 0, used  # the extremum is located and stays on one side of zero
        if (dm < 0.0) == (dlo < 0.0):
            lo = xm
            rlo = rm
            dlo = dm
        else:
            hi = xm
            rhi = rm
            dhi = dm
    return 0, used


@jit
def _add_root(roots, n_roots, mode, a, b, x, r, mismatch, used, code, out, first_out):
    """Record a refined root (``out`` holds its stride); skip a repeat of the previous one.
    Brackets are refined in increasing x, so the table stays sorted."""
    if n_roots >= MAX_ROOTS:
        return n_roots
    if n_roots > 0 and abs(x - roots[n_roots - 1, R_X]) <= 1e-10 * max(1.0, abs(x)):
        return n_roots
    residual = abs(r)
    if code == st.OK and not (residual <= RESIDUAL_TOL and abs(mismatch) <= SPEED_MISMATCH_TOL):
        code = NOT_CONVERGED
    height, speed, angle = gait_state(mode, x, a, b)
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
    return n_roots + 1


@jit
def _without_sensitivities(p):
    """``p`` itself when its strides carry no variational equations, else a copy without
    them (the same steps, status and residual: they are not in the step-size control)."""
    if p[P_SENSITIVITY] > 0.0:
        q = p.copy()
        q[P_SENSITIVITY] = 0.0
        return q
    return p


@jit_inline
def _evaluate_cheap_first(p_scan, cheap, mode, x, a, b, out, traj):
    """``evaluate`` on ``p_scan`` where a failure is expected: the stride without the
    variational equations first (``cheap``, about half the cost), and with them only when
    it completes. The sensitivities are not in the step-size control, so both give the
    same status and residual bit for bit; the slope comes from the second. Returns
    ``evaluate``'s tuple and the strides run (1 or 2)."""
    code, r, dr, mismatch = evaluate(cheap, mode, x, a, b, out, traj)
    if code != st.OK:
        return code, r, dr, mismatch, 1
    code, r, dr, mismatch = evaluate(p_scan, mode, x, a, b, out, traj)
    return code, r, dr, mismatch, 2


@jit
def _scan(p_scan, mode, a, b, lower, upper, n_scan, summary, first_out, out, traj):
    """The unknown's range on an even grid: (xs, stride codes, r = h' - h, dr/dx, strides
    run). Resets ``summary`` and ``first_out`` and counts the grid's statuses into
    ``summary``.

    Failures come in runs along the grid (a whole range of angles makes the hip hit the
    ground, say), and a failing stride integrated with the variational equations costs
    twice one without: after a failed grid stride the next is run without them first
    (``_evaluate_cheap_first``), which gives the same codes, residuals and slopes for a
    fraction of the cost on a grid that mostly fails (a design with no gait)."""
    for i in range(summary.shape[0]):
        summary[i] = 0.0
    summary[S_OK_MIN] = np.inf
    summary[S_OK_MAX] = -np.inf
    for i in range(st.N_OUT):
        first_out[i] = np.nan
    cheap = _without_sensitivities(p_scan)
    sensitive = p_scan[P_SENSITIVITY] > 0.0
    xs = np.empty(n_scan)
    codes = np.empty(n_scan, dtype=np.int64)
    rs = np.empty(n_scan)
    drs = np.empty(n_scan)
    strides = 0
    for i in range(n_scan):
        x = lower + (upper - lower) * i / (n_scan - 1)
        xs[i] = x
        if sensitive and (i == 0 or codes[i - 1] != st.OK):
            code, r, dr, _m, used = _evaluate_cheap_first(p_scan, cheap, mode, x, a, b, out, traj)
        else:
            code, r, dr, _m = evaluate(p_scan, mode, x, a, b, out, traj)
            used = 1
        strides += used
        codes[i] = code
        rs[i] = r
        drs[i] = dr
        if 0 <= code < N_STRIDE_CODES:
            summary[S_COUNTS + code] += 1.0
        if code == st.OK:
            summary[S_OK_MIN] = min(summary[S_OK_MIN], r)
            summary[S_OK_MAX] = max(summary[S_OK_MAX], r)
    return xs, codes, rs, drs, strides


@jit
def _probe_boundary(p_scan, mode, a, b, x_ok, r_ok, d_ok, x_bad, n_boundary, n_extra, out, traj):
    """Bisect from the completing grid stride ``x_ok`` toward the failing one ``x_bad``
    until the residual changes sign (a root beside the failure boundary) or
    ``n_boundary`` halvings. Every boundary is probed: next to a collapse the residual
    can turn and cross zero within a fraction of a grid step (rotational knees near
    phi0 ~ 135 deg), where no secant from the grid predicts it.

    Then up to ``n_extra`` more halvings while the secant through the last two
    completing strides heads for zero before the failing point, or while no stride
    beyond ``x_ok`` has completed: a root closer to the boundary than ``n_boundary``
    halvings resolve (an apex height within 1e-5 of the touchdown height, say) is then
    still bracketed, and a residual that stays clear of zero costs no extra stride.
    ``n_extra = 0`` is the plain bisection.

    The halvings run without the variational equations (about half of them fail, and
    only the slope at the last completing one is returned); with ``p_scan`` asking for
    them, that one stride is run again with them: the same residual, and the slope
    ``p_scan`` gives there.
    Returns (x_edge, r_edge, dr_edge, strides used); x_edge = x_ok when nothing completed."""
    cheap = _without_sensitivities(p_scan)
    x_edge = x_ok
    r_edge = r_ok
    d_edge = d_ok
    x_prev = np.nan
    r_prev = np.nan
    used = 0
    for k in range(n_boundary + n_extra):
        if k >= n_boundary and x_edge != x_ok:
            # (while nothing beyond x_ok has completed, the halving goes on: the
            # completing side is narrower than n_boundary halvings resolve)
            if not (math.isfinite(x_prev) and r_edge != r_prev):
                break
            x_zero = x_edge - r_edge * (x_edge - x_prev) / (r_edge - r_prev)
            if not (min(x_edge, x_bad) <= x_zero <= max(x_edge, x_bad)):
                break  # the residual does not head for zero before the boundary
        xm = 0.5 * (x_edge + x_bad)
        code, rm, _dm, _m = evaluate(cheap, mode, xm, a, b, out, traj)
        used += 1
        if code == st.OK:
            x_prev = x_edge
            r_prev = r_edge
            x_edge = xm
            r_edge = rm
            if (r_edge < 0.0) != (r_ok < 0.0):
                break
        else:
            x_bad = xm
    if x_edge != x_ok and p_scan[P_SENSITIVITY] > 0.0:
        _code, _r, d_edge, _m = evaluate(p_scan, mode, x_edge, a, b, out, traj)
        used += 1
    return x_edge, r_edge, d_edge, used


@jit
def solve(p, p_scan, mode, a, b, lower, upper, n_scan, n_boundary, max_refine, roots, summary,
          first_out):
    """All fixed points of ``mode`` with the unknown in [lower, upper].

    ``p_scan`` is the packed leg the scan and bracketing use (``p`` itself, or a copy at
    looser tolerances, see ``loose_copy``); Newton always runs on ``p``. At most
    ``max_refine`` brackets are refined (all when it is >= MAX_ROOTS); ``summary``
    records how many brackets were found.

    ``roots`` (MAX_ROOTS x N_ROOT_COLS) receives the distinct roots sorted by x,
    ``summary`` (N_SUMMARY) the status, root count and what the scan saw, ``first_out``
    (N_OUT) the stride at the first root. Every failure boundary of the grid is probed
    for a root beside it. Depends only on its arguments (no state between calls)."""
    traj = np.empty((0, st.N_TRAJ_COLS))
    out = np.empty(st.N_OUT)
    xs, codes, rs, drs, evaluations = _scan(p_scan, mode, a, b, lower, upper, n_scan, summary, first_out, out, traj)

    # ---- brackets (``layouts.BRACKET``): rl, rh of opposite signs ----
    brackets = np.empty((MAX_BRACKETS, N_BRACKET_COLS))
    subs = np.empty((2, N_BRACKET_COLS))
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
            count, used = _valley(p_scan, mode, a, b, xs[i], r0, drs[i], xs[i + 1], r1, drs[i + 1], out, traj,
                                  subs)
            evaluations += used
            for j in range(count):
                _put(brackets, n_brackets, subs[j, B_XL], subs[j, B_RL], subs[j, B_DL], subs[j, B_XH], subs[j, B_RH],
                     subs[j, B_DH])
                n_brackets += 1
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
            # n_extra an int64 as in _interval_brackets: one compiled version (``stance.NO_SAMPLES``)
            plain = min(n_boundary, PLAIN_HALVINGS)
            x_edge, r_edge, d_edge, used = _probe_boundary(p_scan, mode, a, b, x_ok, r_ok, d_ok, x_bad, plain,
                                                           n_boundary - plain, out, traj)
            evaluations += used
            if x_edge != x_ok and (r_edge < 0.0) != (r_ok < 0.0):
                _put(brackets, n_brackets, x_ok, r_ok, d_ok, x_edge, r_edge, d_edge)
                n_brackets += 1

    # ---- refine every bracket ----
    n_roots = 0
    loose = p_scan[P_RTOL] != p[P_RTOL] or p_scan[P_ATOL] != p[P_ATOL]
    for k in range(n_brackets):
        if n_roots >= MAX_ROOTS or k >= max_refine:
            break
        if loose:
            # a loose endpoint this close to zero may carry the wrong sign: recompute it (each
            # end's r and dr/dx follow its x, ``layouts.BRACKET``)
            for end in (B_XL, B_XH):
                if abs(brackets[k, end + 1]) < SCAN_TRUST:
                    code, r_end, d_end, _m = evaluate(p, mode, brackets[k, end], a, b, out, traj)
                    evaluations += 1
                    if code == st.OK:
                        brackets[k, end + 1] = r_end
                        brackets[k, end + 2] = d_end
            if (brackets[k, B_RL] < 0.0) == (brackets[k, B_RH] < 0.0):
                # the accurate ends no longer bracket a root: two close roots (or none)
                count, used = _valley(p, mode, a, b, brackets[k, B_XL], brackets[k, B_RL], brackets[k, B_DL],
                                      brackets[k, B_XH], brackets[k, B_RH], brackets[k, B_DH], out, traj, subs)
                evaluations += used
                for j in range(count):
                    x, r, mismatch, used, code = _refine(p, mode, a, b, subs[j, B_XL], subs[j, B_RL],
                                                        subs[j, B_DL], subs[j, B_XH], subs[j, B_RH], subs[j, B_DH],
                                                        out, traj, MAX_NEWTON)
                    evaluations += used
                    n_roots = _add_root(roots, n_roots, mode, a, b, x, r, mismatch, used, code, out, first_out)
                continue
        x, r, mismatch, used, code = _refine(p, mode, a, b, brackets[k, B_XL], brackets[k, B_RL],
                                            brackets[k, B_DL], brackets[k, B_XH], brackets[k, B_RH],
                                            brackets[k, B_DH], out, traj, MAX_NEWTON)
        evaluations += used
        n_roots = _add_root(roots, n_roots, mode, a, b, x, r, mismatch, used, code, out, first_out)
    summary[S_N_ROOTS] = n_roots
    summary[S_N_BRACKETS] = n_brackets
    summary[S_EVALUATIONS] = evaluations
    if n_roots == 0:
        summary[S_STATUS] = NO_FIXED_POINT
    else:
        summary[S_STATUS] = roots[0, R_STATUS]
    return n_roots


@jit
def loose_copy(p):
    """``p`` at the scan tolerances (SCAN_*), without the loss integrals and without the
    stance's extrema (``P_NO_EXTREMA``), for the bracketing scan: it needs signs and
    slopes of h' - h only (a third of the time). The extrema change no step and no
    apex; leaving out the deepest compression's location and the peak-force search makes
    each scan stride cheaper, and the scan is most of a gait's strides
    (``benchmarks/bench_first_gait.py`` times a scan stride)."""
    q = p.copy()
    q[P_LOSSES] = 0.0
    q[P_NO_EXTREMA] = 1.0
    q[P_RTOL] = max(p[P_RTOL], SCAN_RTOL)
    q[P_ATOL] = max(p[P_ATOL], SCAN_ATOL)
    q[P_RTOL_LOSS] = max(p[P_RTOL_LOSS], SCAN_LOSS_RTOL)
    q[P_ATOL_LOSS] = max(p[P_ATOL_LOSS], SCAN_LOSS_ATOL)
    return q


@jit
def angle_range(height):
    """Feasible touchdown angles at apex height ``height``: cos(angle) < height, angle < 90 deg."""
    lower = 1e-7
    if height < 1.0:
        lower = math.acos(height) + 1e-9
    return lower, 0.5 * math.pi - 1e-7


@jit
def _illinois(q, mode, a, b, xl, rl, xh, rh, out, traj, tolerance, max_iter):
    """Illinois regula falsi on the cheap stride ``q`` (no sensitivities) until
    |h' - h| < ``tolerance``. Returns (best x, evaluations, shrunken bracket xl, rl, xh, rh)."""
    best_x = xl if abs(rl) < abs(rh) else xh
    best_r = min(abs(rl), abs(rh))
    side = 0
    used = 0
    for _ in range(max_iter):
        if best_r < tolerance or abs(xh - xl) <= 1e-13 * max(1.0, abs(xl)):
            break
        x = illinois_point(xl, xh, rl, rh)
        code, r, _d, _m = evaluate(q, mode, x, a, b, out, traj)
        used += 1
        if code != st.OK:
            break  # a failure inside the bracket: leave it to the safeguarded Newton
        if abs(r) < best_r:
            best_r = abs(r)
            best_x = x
        xl, xh, rl, rh, side = illinois_update(x, r, (r < 0.0) != (rl < 0.0), xl, xh, rl, rh, side)
    return best_x, used, xl, rl, xh, rh


@jit_inline
def _hidden_pair(q, mode, a, b, xs, codes, rs, i, n_scan, out, traj, found):
    """Two close roots inside the grid interval (i, i + 1), where h' - h keeps one sign at
    both ends? The parabola through three neighbouring grid values (i-1, i, i+1 or
    i, i+1, i+2) dipping through zero inside the interval says so; one stride at its
    vertex confirms. Writes 0 or 2 brackets to ``found``; returns (count, strides)."""
    r0 = rs[i]
    r1 = rs[i + 1]
    for j in (i - 1, i):
        if j < 0 or j + 2 >= n_scan:
            continue
        if not (codes[j] == st.OK and codes[j + 1] == st.OK and codes[j + 2] == st.OK):
            continue
        ra = rs[j]
        rb = rs[j + 1]
        rc = rs[j + 2]
        if (ra < 0.0) != (rb < 0.0) or (rb < 0.0) != (rc < 0.0):
            continue
        curvature = ra - 2.0 * rb + rc
        if curvature == 0.0 or (curvature > 0.0) != (rb > 0.0):
            continue
        t = 0.5 * (ra - rc) / curvature  # vertex offset in grid steps from j + 1
        vertex = rb - 0.25 * (ra - rc) * t
        xv = xs[j + 1] + t * (xs[j + 1] - xs[j])
        if not (xs[i] < xv < xs[i + 1]) or (vertex < 0.0) == (rb < 0.0):
            continue
        code, rv, _d, _m = evaluate(q, mode, xv, a, b, out, traj)
        if code == st.OK and (rv < 0.0) != (r0 < 0.0):
            _put(found, 0, xs[i], r0, np.nan, xv, rv, np.nan)
            _put(found, 1, xv, rv, np.nan, xs[i + 1], r1, np.nan)
            return 2, 1
        return 0, 1
    return 0, 0


@jit
def _interval_brackets(q, mode, a, b, xs, codes, rs, i, n_scan, n_boundary, probe, out, traj, found):
    """Brackets (in increasing x) of roots inside grid interval (i, i + 1) on the cheap
    strides ``q``: a sign change; a hidden pair (``_hidden_pair``); or, when ``probe``,
    a root beside a failure boundary (``_probe_boundary``). Returns (count, strides)."""
    ok_left = codes[i] == st.OK
    ok_right = codes[i + 1] == st.OK
    if ok_left and ok_right:
        if (rs[i] < 0.0) != (rs[i + 1] < 0.0):
            _put(found, 0, xs[i], rs[i], np.nan, xs[i + 1], rs[i + 1], np.nan)
            return 1, 0
        return _hidden_pair(q, mode, a, b, xs, codes, rs, i, n_scan, out, traj, found)
    if ok_left == ok_right or not probe:
        return 0, 0
    k_ok = i if ok_left else i + 1
    k_bad = i + 1 if ok_left else i
    x_edge, r_edge, _d_edge, used = _probe_boundary(q, mode, a, b, xs[k_ok], rs[k_ok], np.nan, xs[k_bad],
                                                    n_boundary, np.int64(BOUNDARY_EXTRA), out, traj)
    if x_edge == xs[k_ok] or (r_edge < 0.0) == (rs[k_ok] < 0.0):
        return 0, used
    if xs[k_ok] < x_edge:
        _put(found, 0, xs[k_ok], rs[k_ok], np.nan, x_edge, r_edge, np.nan)
    else:
        _put(found, 0, x_edge, r_edge, np.nan, xs[k_ok], rs[k_ok], np.nan)
    return 1, used
