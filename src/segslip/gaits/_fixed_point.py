"""Fixed points of the apex return map (docs/model.md "Return map and fixed points",
paper eqs. 11-12): the compiled solver, the scipy reference route and the batch solver.

A stride only completes with a forward liftoff speed, so ``next height = height`` with a
completed stride means ``next speed = +speed``: bounce-back roots are never reported
(the speed mismatch is part of the reported residual). The compiled route scans the
unknown's feasible range and runs safeguarded Newton on the exact Jacobian
(``segslip._core.fixedpoint``; the first gait alone, ``fixed_point`` and the batch solver:
``segslip._core.firstgait``); ``backend="scipy"`` is the independent route (scipy
strides, ``scipy.optimize.brentq``, eigenvalue by central differences).
"""

from __future__ import annotations

import dataclasses
import math
import re
from typing import Callable

import numpy as np

from .._core import drivers
from .._core import firstgait as fg
from .._core import fixedpoint as fpc
from .._core import legforce as core
from .._core import stance as st
from ..model import options as model_options
from ..model import physical_codes
from ..model import validate as check
from ..stride_map import (BACKENDS, DEFAULT_TOLERANCES, Tolerances, check_ground, check_leg, core_parameters,
                          cost_of_locomotion, ground_loss, packed_for, stride_reference)
from ._request import GaitRequest, resolve_request
from ._result import (FixedPoint, GaitSearch, _fixed_point_from_out, _no_fixed_point_reason, _options, check_root,
                      with_root)

#: bounds on the work one call may ask for, read at call time (raise one here for more):
#: scan points of a search (a stride each), touchdown angles
#: of a stability-window scan (each a fixed-point search)
#: of a stability-window scan (each a fixed-point search); the scipy backend's scan (each
#: point a solve_ivp stride, about a thousand times a compiled one); family steps per branch;
#: cells of a viability grid (a stride each, ~14 us on one core: 10^7 cells ~ 70 s on 2 cores)
LIMITS = {"scan_points": 20_000, "stability_angles": 20_000, "scan_points_scipy": 200,
          "max_points": check.MAX_FAMILY_POINTS, "viability_cells": 10_000_000}


def check_scan_points(scan_points, backend: str = "compiled") -> int:
    """``scan_points`` of any search (fixed_point, search_fixed_points, fixed_point_batch,
    eigenvalue_map, stability_windows): an integer from 3 (a scan needs two intervals to
    bracket a root) to the backend's limit in ``LIMITS``, or a one-line ValueError.

    Examples
    --------
    >>> check_scan_points(2)
    Traceback (most recent call last):
        ...
    ValueError: scan_points must be an integer in [3, 20000], got 2 (raise segslip.gaits.LIMITS['scan_points'] for more)
    """
    key = "scan_points" if backend == "compiled" else "scan_points_scipy"
    return check.count("scan_points", scan_points, 3, LIMITS[key], f"raise segslip.gaits.LIMITS[{key!r}] for more"
                       + ("; each scipy scan point is a solve_ivp stride" if key == "scan_points_scipy" else ""))

SCAN_POINTS = {"compiled": 181, "scipy": 41}
# the first-gait search of fixed_point and of the sweeps: 16 cheap strides over the
# range, failure boundaries below the first root bisected 10 times; fixed_point,
# fixed_point_grid, fixed_point_batch and the sweeps all use these, so their points agree
# bit for bit
FIRST_SCAN_POINTS = 16
FIRST_BOUNDARY_STEPS = 10
FIRST_SAME_ROOT = 1e-9  # relative distance of two converged unknowns taken as one root
BOUNDARY_STEPS = {"compiled": 40, "scipy": 20}
SCIPY_EIGENVALUE_STEP = 1e-5  # central difference of the 1-D map at fixed energy


# ---------------------------------------------------------------- solvers

def _solve_compiled(leg, ground, request: GaitRequest, tolerances: Tolerances, scan_points: int,
                    boundary_steps: int, options: dict) -> tuple[list[FixedPoint], str]:
    p = core_parameters(leg, ground, tolerances, sensitivity=True)
    roots = np.empty((fpc.MAX_ROOTS, fpc.N_ROOT_COLS))
    summary = np.empty(fpc.N_SUMMARY)
    first_out = np.empty(st.N_OUT)
    # the scan runs at the scan tolerances (signs and slopes), Newton at the leg's own
    n = fpc.solve(p, fpc.loose_copy(p), request.mode, request.a, request.b, request.lower, request.upper,
                  scan_points, boundary_steps, fpc.MAX_ROOTS, roots, summary, first_out)
    if n == 0:
        counts = summary[fpc.S_COUNTS:fpc.S_COUNTS + fpc.N_STRIDE_CODES]
        return [], _no_fixed_point_reason(request, counts, summary[fpc.S_OK_MIN], summary[fpc.S_OK_MAX])
    points = []
    out = np.empty(st.N_OUT)
    traj = np.empty((0, st.N_TRAJ_COLS))
    for k in range(n):
        x = roots[k, fpc.R_X]
        height, speed, angle = request.state(x)
        # the same deterministic stride the Newton iteration ended on
        st.stride_kernel(p, height, speed, angle, out, traj, 0)
        points.append(_fixed_point_from_out(leg, ground, out, request, x, roots[k, fpc.R_RESIDUAL],
                                            roots[k, fpc.R_SPEED_MISMATCH], int(roots[k, fpc.R_ITERATIONS]), roots[k, fpc.R_EIGENVALUE],
                                            int(roots[k, fpc.R_STATUS]), n, options))
    first = _first_core(leg, ground, request, tolerances, False)
    if first is not None and abs(first[1] - roots[0, fpc.R_X]) <= FIRST_SAME_ROOT * max(1.0, abs(first[1])):
        # the same root as fixed_point's route: report its bits, so that fixed_point() is
        # fixed_points()[0] exactly (the two Newton runs agree only to ~1e-15)
        code, x, residual, mismatch, eigenvalue, strides, _count, out = first
        points[0] = _fixed_point_from_out(leg, ground, out, request, x, residual, mismatch, strides, eigenvalue,
                                          code, n, options)
    return points, ""


def _solve_scipy(leg, ground, request: GaitRequest, scan_points: int, boundary_steps: int,
                 options: dict) -> tuple[list[FixedPoint], str]:
    """The independent route: scipy strides, sign-change brackets, brentq."""
    from scipy.optimize import brentq

    p = core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=False)
    out = np.empty(st.N_OUT)

    def run(height, speed, angle) -> np.ndarray:
        stride_reference(p, height, speed, angle, out, leg=leg)  # its own leg constants
        return out

    def residual(x) -> tuple[int, float]:
        height, speed, angle = request.state(x)
        o = run(height, speed, angle)
        code = int(o[st.O_STATUS])
        return code, (o[st.O_APEX_HEIGHT] - height) if code == st.OK else math.nan

    xs = np.linspace(request.lower, request.upper, scan_points)
    scan = [residual(x) for x in xs]
    counts = np.zeros(fpc.N_STRIDE_CODES)
    for code, _ in scan:
        counts[code] += 1
    ok_values = [r for code, r in scan if code == st.OK]
    brackets = []
    for i in range(scan_points - 1):
        (c0, r0), (c1, r1) = scan[i], scan[i + 1]
        if c0 == st.OK and c1 == st.OK:
            if (r0 < 0) != (r1 < 0):
                brackets.append((xs[i], xs[i + 1]))
        elif (c0 == st.OK) != (c1 == st.OK):
            x_ok, r_ok, x_bad = (xs[i], r0, xs[i + 1]) if c0 == st.OK else (xs[i + 1], r1, xs[i])
            x_edge = x_ok
            for _ in range(boundary_steps):
                xm = 0.5 * (x_edge + x_bad)
                code, rm = residual(xm)
                if code == st.OK:
                    x_edge = xm
                    if (rm < 0) != (r_ok < 0):
                        break
                else:
                    x_bad = xm
            if x_edge != x_ok and (residual(x_edge)[1] < 0) != (r_ok < 0):
                brackets.append((min(x_ok, x_edge), max(x_ok, x_edge)))
    if not brackets:
        return [], _no_fixed_point_reason(request, counts, min(ok_values, default=math.nan),
                                          max(ok_values, default=math.nan))
    points = []
    for lo, hi in brackets:
        def scalar(x):
            code, r = residual(x)
            return r if code == st.OK else math.nan

        x, info = brentq(scalar, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200,
                         full_output=True, disp=False)
        height, speed, angle = request.state(x)
        o = run(height, speed, angle).copy()
        code = st.OK if int(o[st.O_STATUS]) == st.OK else fpc.NOT_CONVERGED
        res = abs(o[st.O_APEX_HEIGHT] - height)
        mismatch = o[st.O_APEX_SPEED] - speed
        if not (res <= fpc.RESIDUAL_TOL and abs(mismatch) <= fpc.SPEED_MISMATCH_TOL):
            code = fpc.NOT_CONVERGED
        energy = 0.5 * speed * speed + height
        eig = _scipy_eigenvalue(run, height, energy, angle)
        points.append((x, o, res, mismatch, info.function_calls, eig, code))
    result = []
    for x, o, res, mismatch, calls, eig, code in points:
        result.append(_fixed_point_from_out(leg, ground, o, request, x, res, mismatch, calls, eig, code, len(points),
                                            options))
    return result, ""


def _scipy_eigenvalue(run: Callable, height: float, energy: float, angle: float) -> float:
    """d h'/d h of the 1-D map on the energy level, by central differences (docs/model.md);
    one-sided (second order) next to a failure boundary."""
    step = SCIPY_EIGENVALUE_STEP

    def mapped(h):
        o = run(h, math.sqrt(max(2.0 * (energy - h), 0.0)), angle)
        return o[st.O_APEX_HEIGHT] if int(o[st.O_STATUS]) == st.OK else math.nan

    plus, minus = mapped(height + step), mapped(height - step)
    if math.isfinite(plus) and math.isfinite(minus):
        return (plus - minus) / (2.0 * step)
    centre = mapped(height)
    side = 1.0 if math.isfinite(plus) else -1.0
    far = mapped(height + 2.0 * side * step)
    near = plus if side > 0 else minus
    return side * (-3.0 * centre + 4.0 * near - far) / (2.0 * step)


def _prepare(leg, ground, backend, tolerances, scan_points):
    check_leg(leg)
    ground = check_ground(ground)
    check.choice("backend", backend, BACKENDS)
    tolerances = DEFAULT_TOLERANCES if tolerances is None else tolerances
    if not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances, got {tolerances!r}")
    if scan_points is None:
        scan_points = SCAN_POINTS[backend]
    return ground, tolerances, check_scan_points(scan_points, backend)


def search_fixed_points(leg, *, speed=None, height=None, touchdown_angle=None, energy=None, ground=None,
                        backend: str = "compiled", tolerances: Tolerances | None = None,
                        scan_points: int | None = None) -> GaitSearch:
    """Search one request's whole feasible range for gaits (docs/model.md "Return map and
    fixed points", paper eqs. 11-12): the thorough route.

    A scan of ``scan_points`` strides, brackets from sign changes, valleys of the residual
    (from its exact derivative) and failure boundaries (bisected 40 times), safeguarded Newton
    in each (``segslip._core.fixedpoint.solve``); the scipy backend uses scipy strides and
    brentq. Where its first root is the one ``fixed_point`` finds, that gait is reported
    bit for bit as ``fixed_point`` reports it.

    Parameters
    ----------
    leg, speed, height, touchdown_angle, energy, ground, backend, tolerances
        As ``fixed_point``.
    scan_points : int, optional
        The scan grid (default 181 compiled, 41 scipy).

    Returns
    -------
    GaitSearch
        The gaits found, sorted, or none and the reason. Bad keywords: ValueError.

    Examples
    --------
    >>> import segslip
    >>> search = segslip.search_fixed_points(segslip.StraightLeg(20.0), touchdown_angle=24.0, energy=2.33)
    >>> search.found, len(search.points)
    (True, 2)
    """
    ground, tolerances, scan_points = _prepare(leg, ground, backend, tolerances, scan_points)
    request = resolve_request(speed=speed, height=height, touchdown_angle=touchdown_angle, energy=energy)
    options = _options(leg, ground, backend, tolerances, request, scan_points)
    if request.infeasible:
        return GaitSearch([], request.infeasible, request, options)
    if backend == "compiled":
        points, reason = _solve_compiled(leg, ground, request, tolerances, scan_points,
                                         BOUNDARY_STEPS[backend], options)
    else:
        points, reason = _solve_scipy(leg, ground, request, scan_points, BOUNDARY_STEPS[backend], options)
    return GaitSearch(points, reason, request, options)


def fixed_points(leg, *, speed=None, height=None, touchdown_angle=None, energy=None, ground=None,
                 backend: str = "compiled", tolerances: Tolerances | None = None,
                 scan_points: int | None = None) -> list[FixedPoint]:
    """Every fixed point in the feasible range of the free unknown, distinct and sorted (by
    touchdown angle, or by the solved apex coordinate) (docs/model.md "Return map and fixed
    points").

    Two roots closer than a grid step are still separated when the residual's valley
    between them dips below zero (found from the exact derivative).

    Parameters
    ----------
    leg, speed, height, touchdown_angle, energy, ground, backend, tolerances, scan_points
        As ``search_fixed_points``.

    Returns
    -------
    list of FixedPoint
        Empty when there is none.

    Examples
    --------
    >>> import segslip
    >>> points = segslip.fixed_points(segslip.StraightLeg(20.0), touchdown_angle=24.0, energy=2.33)
    >>> [round(p.apex_height, 4) for p in points]
    [0.9185, 1.4488]
    """
    return search_fixed_points(leg, speed=speed, height=height, touchdown_angle=touchdown_angle, energy=energy,
                               ground=ground, backend=backend, tolerances=tolerances,
                               scan_points=scan_points).points


def fixed_point(leg, *, speed=None, height=None, touchdown_angle=None, energy=None, ground=None,
                backend: str = "compiled", tolerances: Tolerances | None = None,
                scan_points: int | None = None, root: str = "smallest", root_near: float | None = None,
                count_solutions: bool = False) -> FixedPoint:
    """The gait for one request (docs/model.md "Return map and fixed points", paper eqs. 11-12).

    Give ``speed`` and ``height`` (or one of them with ``energy``) to solve the touchdown
    angle [deg]; or ``touchdown_angle`` [deg] with one of ``energy``, ``speed``,
    ``height`` to solve the other apex coordinate. Where several gaits qualify the one
    with the smallest touchdown angle (then the lowest apex, then the slowest) is
    returned.

    The compiled route without ``scan_points`` looks for that first gait only
    (``segslip._core.firstgait.solve_first_on_demand``, as the design sweeps do): a coarse
    scan of FIRST_SCAN_POINTS cheap strides, refined where the residual changes sign,
    where its parabola dips through zero between grid points, and beside failure
    boundaries below the first root; then Newton on the exact Jacobian (its second
    full-accuracy stride without the variational equations), and stops once that gait is
    proven: no interval below it holds a root. With ``count_solutions=True`` the scan goes
    on to its end and ``n_solutions`` counts the roots it resolved (the same gait, bit for
    bit); without it ``n_solutions`` is None (not counted), whatever route answered. When
    the first-gait search finds none, the thorough search of ``search_fixed_points`` runs
    (every root, or the reason there is none). With ``scan_points`` given, or
    ``backend="scipy"``, the thorough search answers.

    ``root`` chooses among several gaits (docs/model.md "Return map and fixed points"):
    ``"smallest"`` (the default, as above), ``"stable"`` (the first self-stable one, by
    touchdown angle; ``no_fixed_point`` naming every root when none is) or
    ``"closest"`` (the one whose touchdown angle is nearest ``root_near``). Either of
    the last two runs the thorough search. With ``count_solutions=True``, when the request
    has several gaits, ``roots`` lists them all with their eigenvalues (the thorough search
    is run to list them); without it ``roots`` lists them only where the thorough search
    answered (it finds them all anyway).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    speed, height, touchdown_angle, energy : float, optional
        Two of them (see above): apex speed [sqrt(g l0)], apex height [l0], touchdown
        angle [deg], energy E = speed^2/2 + height [m g l0].
    root : {"smallest", "stable", "closest"}
        Which gait to return when there are several.
    root_near : float, optional
        With ``root="closest"``: the touchdown angle [deg] to be nearest to.
    ground : Ground, optional
        The compliant ground (default ``Ground()``).
    backend : {"compiled", "scipy"}
        The numba solver or the independent scipy route (scipy strides, brentq).
    tolerances : Tolerances, optional
        Error control of the compiled strides.
    scan_points : int, optional
        Grid of the thorough search (default 181 compiled, 41 scipy).
    count_solutions : bool
        Count every gait of the request (``n_solutions``, and ``roots`` when there are
        several); default False: the search stops at the first gait.

    Returns
    -------
    FixedPoint
        The gait; status ``no_fixed_point`` and a reason saying what the scan saw when
        none exists. Bad keywords: ValueError.

    Examples
    --------
    >>> import segslip
    >>> gait = segslip.fixed_point(segslip.StraightLeg(20.0), speed=1.6, height=1.05)
    >>> gait.status, round(gait.touchdown_angle_deg, 4), gait.n_solutions
    ('ok', 27.0803, None)
    >>> segslip.fixed_point(segslip.StraightLeg(20.0), touchdown_angle=24.0, energy=2.33,
    ...                     count_solutions=True).n_solutions
    2
    """
    root, near = check_root(root, root_near, touchdown_angle is not None)
    count = model_options.check("count_solutions", count_solutions)
    point = _fixed_point(leg, speed, height, touchdown_angle, energy, ground, backend, tolerances, scan_points,
                         root, near, count)
    if count:
        return dataclasses.replace(point, options={**point.options, "count_solutions": True})
    return dataclasses.replace(point, n_solutions=None, reason=_uncounted_reason(point),
                               options={**point.options, "count_solutions": False})


def _uncounted_reason(point: FixedPoint) -> str:
    """The reason without the count of the gaits (``count_solutions=False``)."""
    return re.sub(r" \(one of \d+\)", "", point.reason, count=1)


def _fixed_point(leg, speed, height, touchdown_angle, energy, ground, backend, tolerances, scan_points, root,
                 near, count: bool) -> FixedPoint:
    """``fixed_point`` before its ``count_solutions`` is recorded (see there)."""
    if backend == "compiled" and scan_points is None and root == "smallest":
        check_leg(leg)
        ground = check_ground(ground)
        if tolerances is None:
            tolerances = DEFAULT_TOLERANCES
        elif not isinstance(tolerances, Tolerances):
            raise ValueError(f"tolerances must be a segslip.Tolerances, got {tolerances!r}")
        request = resolve_request(speed=speed, height=height, touchdown_angle=touchdown_angle, energy=energy)
        if not request.infeasible:
            found = _first_compiled(leg, ground, request, tolerances, count)
            if found is not None and (not count or found.n_solutions <= 1):
                return with_root(found, root, near)
            if found is not None:  # the others listed by the thorough search; the gait stays the fast route's
                others = search_fixed_points(leg, speed=speed, height=height, touchdown_angle=touchdown_angle,
                                             energy=energy, ground=ground, tolerances=tolerances)
                return with_root(dataclasses.replace(found, roots=others.roots), root, near)
    search = search_fixed_points(leg, speed=speed, height=height, touchdown_angle=touchdown_angle, energy=energy,
                                 ground=ground, backend=backend, tolerances=tolerances, scan_points=scan_points)
    return search.pick(root, near)


def _first_core(leg, ground, request: GaitRequest, tolerances: Tolerances, count: bool):
    """The first-gait search (``firstgait.solve_first_on_demand``) on one request: (status,
    x, residual, speed mismatch, eigenvalue, strides, roots the scan resolved (-1 when not
    ``count``), stride at x), or None when it converged on none."""
    p = packed_for(leg, ground, tolerances, sensitivity=True)
    summary = np.empty(fpc.N_SUMMARY)
    out = np.empty(st.N_OUT)
    code, x, residual, mismatch, eigenvalue, strides = fg.solve_first_on_demand(
        p, request.mode, request.a, request.b, request.lower, request.upper, FIRST_SCAN_POINTS,
        FIRST_BOUNDARY_STEPS, bool(count), summary, out)
    if code != st.OK:
        return None
    return code, x, residual, mismatch, eigenvalue, strides, int(summary[fpc.S_N_BRACKETS]), out


def _first_compiled(leg, ground, request: GaitRequest, tolerances: Tolerances, count: bool) -> FixedPoint | None:
    """The first gait by the first-gait search (``_first_core``); None when it converged on none."""
    first = _first_core(leg, ground, request, tolerances, count)
    if first is None:
        return None
    code, x, residual, mismatch, eigenvalue, strides, n, out = first
    recorded = _options(leg, ground, "compiled", tolerances, request, FIRST_SCAN_POINTS)
    recorded["search"] = "first"
    return _fixed_point_from_out(leg, ground, out, request, x, residual, mismatch, strides, eigenvalue, code,
                                 n if count else None, recorded)


def fixed_point_batch(params, speeds, heights, *, parallel: bool = True, scan_points: int = 16,
                      boundary_steps: int = 10, fallback: bool = True,
                      storage_lost=True, count_solutions: bool = False) -> dict[str, np.ndarray]:
    """Touchdown angle of the gait at each row's apex speed and height, compiled (docs/model.md
    "Return map and fixed points"); the design sweeps' kernel.

    Each row is solved on its own by the first-gait search of ``fixed_point``
    (``segslip._core.firstgait.solve_first_on_demand``, the same settings, so a row equals
    the ``fixed_point`` call at its speed and height), so its result depends only on that row:
    identical bit for bit whatever the batch size, chunking or threading. A row on which that
    search converges on no gait gets ``fixed_point``'s fallback (``_thorough_rows``): the
    thorough search of ``search_fixed_points`` (181 scan points, every root) with the same
    arguments, its first root and the stride there as ``fixed_point`` reports them. Rows
    without a fixed point have NaN numbers and a status saying why.

    Parameters
    ----------
    params : numpy.ndarray
        (N, N_PARAMS) packed legs (``core_parameters(..., sensitivity=True)``).
    speeds, heights : numpy.ndarray
        N apex speeds and heights.
    parallel : bool
        Rows on all cores or on one.
    scan_points : int
        Coarse scan of the touchdown angle (cheap strides).
    boundary_steps : int
        Bisections of each failure boundary below the first root.
    fallback : bool
        The thorough search on the rows the first-gait search converged on none, as
        ``fixed_point`` does (False: those rows keep the first-gait search's answer; for
        benchmarks and tests of the first-gait search alone).
    storage_lost : bool or array of bool
        Per row (or for all), the ground's storage rule is ``lost`` (eq. 15 counts the
        energy stored at liftoff in the ground loss, the ``Ground()`` default). It decides
        the losses a row's gait is checked with: a gait whose losses exceed its energy gets
        ``losses_exceed_energy``, one with a number that is not finite ``non_finite``
        (``segslip.model.physical_codes``), as ``fixed_point`` reports them.
    count_solutions : bool
        Scan on past each row's first gait to count its roots (``n_solutions``, as
        ``fixed_point(..., count_solutions=True)`` counts them); default False: each row's
        search stops at its first gait and ``n_solutions`` is not returned. The gaits are
        the same bits either way.

    Returns
    -------
    dict of str to numpy.ndarray
        ``status`` (codes of ``segslip.Status``), ``touchdown_angle`` [rad], ``eigenvalue``,
        ``residual`` (|h' - h|), ``iterations`` (full-accuracy strides: of the first-gait
        search, or on a fallback row the thorough search's strides on the reported root,
        ``FixedPoint.iterations`` either way), ``evaluations`` (all strides of the row,
        both searches and the stride at the root on a fallback row), ``n_solutions``
        (with ``count_solutions`` only: roots the search resolved,
        ``FixedPoint.n_solutions``), ``stride_out`` (N, N_OUT:
        the stride at the fixed point), ``fallback`` (bool: the thorough search answered).

    Examples
    --------
    >>> import numpy as np
    >>> import segslip
    >>> from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters
    >>> p = core_parameters(segslip.StraightLeg(20.0), segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
    >>> out = segslip.fixed_point_batch(p[None, :], np.array([1.6]), np.array([1.05]))
    >>> round(float(np.degrees(out["touchdown_angle"][0])), 4)
    27.0803
    """
    params = np.ascontiguousarray(check.floats("params", params))
    speeds = np.ascontiguousarray(check.floats("speeds", speeds)).ravel()
    heights = np.ascontiguousarray(check.floats("heights", heights)).ravel()
    if params.ndim != 2 or params.shape[1] != core.N_PARAMS:
        raise ValueError(f"params must have shape (N, {core.N_PARAMS}), got {params.shape}")
    n = params.shape[0]
    if speeds.shape[0] != n or heights.shape[0] != n:
        raise ValueError(f"speeds and heights must have {n} entries (one per params row), "
                         f"got {speeds.shape[0]} and {heights.shape[0]}")
    if not np.all(params[:, core.P_SENSITIVITY] > 0.0):
        raise ValueError("params rows must request the Jacobian: core_parameters(..., sensitivity=True)")
    scan_points = check_scan_points(scan_points)
    boundary_steps = check.count("boundary_steps", boundary_steps, 0, 60)
    count = model_options.check("count_solutions", count_solutions)
    status = np.empty(n, dtype=np.int64)
    angle = np.full(n, np.nan)
    eigenvalue = np.full(n, np.nan)
    residual = np.full(n, np.nan)
    iterations = np.zeros(n, dtype=np.int64)
    evaluations = np.zeros(n, dtype=np.int64)
    n_solutions = np.zeros(n, dtype=np.int64)
    stride_out = np.empty((n, st.N_OUT))
    kernel = fg.batch_parallel if parallel else fg.batch_serial
    kernel(params, speeds, heights, int(scan_points), int(boundary_steps), count, status,
           angle, eigenvalue, residual, iterations, n_solutions, evaluations, stride_out)
    result = {"status": status, "touchdown_angle": angle, "eigenvalue": eigenvalue, "residual": residual,
              "iterations": iterations, "evaluations": evaluations, "n_solutions": n_solutions,
              "stride_out": stride_out, "fallback": np.zeros(n, dtype=bool)}
    if fallback:
        # fixed_point falls back on every first-gait answer but ok (no gait, not converged);
        # an infeasible row (height <= 0, speed < 0) is refused by fixed_point: left as it is
        rows = np.flatnonzero((status != st.OK) & (heights > 0.0) & (speeds >= 0.0))
        if rows.size:
            _thorough_rows(params, speeds, heights, rows, parallel, result)
    out = result["stride_out"]
    ground = ground_loss(out[:, st.O_GROUND_DAMPING_LOSS], out[:, st.O_GROUND_STORED], storage_lost)  # eq. 15
    with np.errstate(over="ignore"):
        cost = cost_of_locomotion(out[:, st.O_LEG_LOSS], ground, out[:, st.O_STRIDE_LENGTH])  # eq. 17
    if not count:
        del result["n_solutions"]  # not counted: absent, not a guess
    result["status"] = physical_codes(result["status"], out[:, st.O_LEG_LOSS], ground,
                                      0.5 * speeds ** 2 + heights, cost, out[:, st.O_APEX_HEIGHT],
                                      out[:, st.O_APEX_SPEED])
    return result


def _thorough_rows(params, speeds, heights, rows: np.ndarray, parallel: bool, result: dict) -> None:
    """``fixed_point``'s fallback on the batch rows ``rows``, in place: the thorough search
    (``fpc.solve`` with ``_solve_compiled``'s arguments: the leg's own packed row, its
    ``loose_copy`` for the scan, SCAN_POINTS and BOUNDARY_STEPS of the compiled backend,
    every root), then its first root's stride recomputed as ``_solve_compiled`` does. Each
    row depends only on its own inputs (the parallel and the serial loop agree bit for bit)."""
    m = rows.size
    sub_params = np.ascontiguousarray(params[rows])
    sub_heights, sub_speeds = heights[rows], speeds[rows]
    ranges = [fpc.angle_range(float(h)) for h in sub_heights.tolist()]  # as resolve_request
    lowers = np.array([r[0] for r in ranges])
    uppers = np.array([r[1] for r in ranges])
    roots = np.full((m, fpc.MAX_ROOTS, fpc.N_ROOT_COLS), np.nan)
    summaries = np.empty((m, fpc.N_SUMMARY))
    first_outs = np.empty((m, st.N_OUT))
    scan_points, boundary_steps = SCAN_POINTS["compiled"], BOUNDARY_STEPS["compiled"]
    if parallel:
        drivers.solve_batch(sub_params, np.full(m, fpc.MODE_ANGLE, dtype=np.int64), sub_heights, sub_speeds, lowers,
                        uppers, scan_points, boundary_steps, roots, summaries, first_outs)
    else:
        for k in range(m):
            fpc.solve(sub_params[k], fpc.loose_copy(sub_params[k]), fpc.MODE_ANGLE, sub_heights[k], sub_speeds[k],
                      lowers[k], uppers[k], scan_points, boundary_steps, fpc.MAX_ROOTS, roots[k], summaries[k],
                      first_outs[k])
    n_roots = summaries[:, fpc.S_N_ROOTS].astype(np.int64)
    found = n_roots > 0
    first = roots[:, 0, :]
    outs = np.full((m, st.N_OUT), np.nan)
    if np.any(found):
        # the stride at the first root, as _solve_compiled recomputes it (stride_kernel, no trajectory)
        stride_rows = drivers.stride_rows_parallel if parallel else drivers.stride_rows_serial
        done = np.empty((int(found.sum()), st.N_OUT))
        stride_rows(np.ascontiguousarray(sub_params[found]), sub_heights[found], sub_speeds[found],
                    np.ascontiguousarray(first[found, fpc.R_X]), done)
        outs[found] = done
    nan = np.full(m, np.nan)
    result["status"][rows] = np.where(found, first[:, fpc.R_STATUS], fpc.NO_FIXED_POINT).astype(np.int64)
    result["touchdown_angle"][rows] = np.where(found, first[:, fpc.R_X], nan)
    result["eigenvalue"][rows] = np.where(found, first[:, fpc.R_EIGENVALUE], nan)
    result["residual"][rows] = np.where(found, first[:, fpc.R_RESIDUAL], nan)
    result["iterations"][rows] = np.where(found, first[:, fpc.R_ITERATIONS], 0).astype(np.int64)
    result["n_solutions"][rows] = n_roots
    result["evaluations"][rows] += summaries[:, fpc.S_EVALUATIONS].astype(np.int64) + found
    result["stride_out"][rows] = outs
    result["fallback"][rows] = True
