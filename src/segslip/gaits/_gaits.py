"""Running gaits: fixed points of the apex return map, their stability, families, folds.

docs/model.md "Return map and fixed points" (paper eqs. 11-12). A gait is an apex state
(height, speed) and a touchdown angle that the stride maps to itself. The passive map
conserves ``E = speed^2/2 + height``, so one condition ``next height = height`` is solved
for one unknown, in one of the modes:

* ``speed`` and ``height`` given (or either with ``energy``): solve the touchdown angle;
* ``touchdown_angle`` and ``energy``: solve the apex height (speed = sqrt(2 (E - h)));
* ``touchdown_angle`` and ``speed``: solve the apex height;
* ``touchdown_angle`` and ``height``: solve the apex speed.

A stride only completes with a forward liftoff speed, so ``next height = height`` with a
completed stride means ``next speed = +speed``: bounce-back roots are never reported
(the speed mismatch is part of the reported residual). The compiled route scans the
unknown's feasible range and runs safeguarded Newton on the exact Jacobian
(``segslip._core._fixedpoint``); ``backend="scipy"`` is the independent route (scipy
strides, ``scipy.optimize.brentq``, eigenvalue by central differences).

Also here: ``fixed_point_batch`` (compiled, for design sweeps), ``family``
(pseudo-arclength continuation with folds and period doubling, a ``GaitTable``),
``stability_windows`` (Seyfarth et al. 2002) and ``eigenvalue_map``.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..model import validate as check
from .._core import fixedpoint as fpc
from .._core import legforce as core
from .._core import stance as st
from ..model import Ground
from ..model import Status
from ..stride_map import (
    BACKENDS,
    DEFAULT_TOLERANCES,
    STRIDE_KEYS,
    StrideResult,
    Tolerances,
    check_ground,
    check_leg,
    core_parameters,
    public_jacobian,
    result_from_core,
)

MODE_NAMES = {
    fpc.MODE_ANGLE: "touchdown_angle",
    fpc.MODE_HEIGHT_AT_ENERGY: "apex_height",
    fpc.MODE_HEIGHT_AT_SPEED: "apex_height",
    fpc.MODE_SPEED: "apex_speed",
}
HEIGHT_SPAN = 4.0  # scanned apex heights above the touchdown height (mode: angle and speed)
SPEED_MAX = 10.0  # scanned apex speeds (mode: angle and height), in sqrt(g l0)
SCAN_POINTS = {"compiled": 181, "scipy": 41}
BOUNDARY_STEPS = {"compiled": 40, "scipy": 20}
SCIPY_EIGENVALUE_STEP = 1e-5  # central difference of the 1-D map at fixed energy
_EDGE = 1e-9


# ---------------------------------------------------------------- requests

@dataclass(frozen=True)
class GaitRequest:
    """A resolved request: the mode, the two given numbers (a, b) of
    ``_fixedpoint.gait_state`` and the scanned range of the unknown (internal units:
    angles in radians)."""

    mode: int
    a: float
    b: float
    lower: float
    upper: float
    given: dict
    infeasible: str | None = None

    @property
    def unknown(self) -> str:
        return MODE_NAMES[self.mode]

    def state(self, x: float) -> tuple[float, float, float]:
        """(height, speed, touchdown angle [rad]) at unknown x."""
        return fpc.gait_state(self.mode, float(x), self.a, self.b)


def resolve_request(*, speed=None, height=None, touchdown_angle=None, energy=None) -> GaitRequest:
    """Check the gait keywords and pick the docs/model.md mode (see the module docstring).

    Bad combinations raise ValueError; a request that names an impossible gait (e.g. an
    energy below the touchdown height) comes back with ``infeasible`` set."""
    given = {k: v for k, v in dict(speed=speed, height=height, touchdown_angle=touchdown_angle,
                                  energy=energy).items() if v is not None}
    if speed is not None:
        speed = check.non_negative("speed", speed)
    if height is not None:
        height = check.positive("height", height)
    if energy is not None:
        energy = check.positive("energy", energy)
    if touchdown_angle is None:
        others = [k for k in ("speed", "height", "energy") if k in given]
        if len(others) != 2:
            raise ValueError("without touchdown_angle give exactly two of speed, height, energy "
                             f"(the touchdown angle is solved); got {', '.join(others) or 'none'}")
        if energy is not None and speed is not None:
            height = energy - 0.5 * speed * speed
            if height <= 0.0:
                raise ValueError(f"energy must exceed speed^2/2 = {0.5 * speed * speed:g} so that the apex "
                                 f"height is > 0, got energy={energy!r}")
        elif energy is not None:
            if energy < height:
                raise ValueError(f"energy must be >= height = {height:g} (speed^2 >= 0), got energy={energy!r}")
            speed = math.sqrt(2.0 * (energy - height))
        lower, upper = fpc.angle_range(height)
        return GaitRequest(fpc.MODE_ANGLE, height, speed, lower, upper, given)
    angle_deg = check.in_range("touchdown_angle", touchdown_angle, 0.0, 90.0, low_open=False)
    angle = math.radians(angle_deg)
    others = [k for k in ("speed", "height", "energy") if k in given]
    if len(others) != 1:
        raise ValueError("with touchdown_angle give exactly one of speed, height, energy "
                         f"(the other apex coordinate is solved); got {', '.join(others) or 'none'}")
    touchdown_height = math.cos(angle)
    if energy is not None:
        infeasible = None
        if energy <= touchdown_height:
            infeasible = (f"the energy {energy:g} does not exceed the touchdown height cos({angle_deg:g} deg) = "
                          f"{touchdown_height:.6g}: every apex at this energy ends in no_touchdown")
        return GaitRequest(fpc.MODE_HEIGHT_AT_ENERGY, angle, energy, touchdown_height + _EDGE, energy - _EDGE,
                           given, infeasible)
    if speed is not None:
        return GaitRequest(fpc.MODE_HEIGHT_AT_SPEED, angle, speed, touchdown_height + _EDGE,
                           touchdown_height + HEIGHT_SPAN, given)
    return GaitRequest(fpc.MODE_SPEED, angle, height, 1e-6, SPEED_MAX, given,
                       None if height > touchdown_height else
                       f"the apex height {height:g} is not above the touchdown height cos({angle_deg:g} deg) = "
                       f"{touchdown_height:.6g}: every stride ends in no_touchdown")


# ---------------------------------------------------------------- results

@dataclass(frozen=True)
class FixedPoint:
    """One gait (docs/model.md "Return map and fixed points"). Numbers are None when no fixed
    point was found; ``status`` then names why (``no_fixed_point``, ``not_converged``)."""

    status: str
    reason: str
    touchdown_angle_deg: float | None
    apex_height: float | None
    apex_speed: float | None
    energy: float | None
    eigenvalue: float | None
    stable: bool | None
    residual: float | None
    speed_mismatch: float | None
    iterations: int
    n_solutions: int
    stride: StrideResult | None
    inputs: dict
    options: dict
    jacobian: list | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return self.status == Status.OK.value

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every stride key (``segslip.stride_map.STRIDE_KEYS``) at the fixed point,
        then the gait's own keys and the options."""
        stride_data = self.stride.to_dict() if self.stride is not None else {}
        out: dict[str, Any] = {key: stride_data.get(key) for key in STRIDE_KEYS}
        out["status"] = self.status
        out["reason"] = self.reason
        for key in ("touchdown_angle_deg", "apex_height", "apex_speed", "energy", "eigenvalue", "stable",
                    "residual", "speed_mismatch", "iterations", "n_solutions"):
            out[key] = getattr(self, key)
        out["options"] = self.options
        return out


def _finite(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _options(leg, ground: Ground, backend: str, tolerances: Tolerances, request: GaitRequest,
             scan_points: int) -> dict:
    return {
        "leg": leg.to_dict(),
        "ground": ground.to_dict(),
        "backend": backend,
        "tolerances": tolerances.to_dict() if backend == "compiled" else {"rtol": 1e-12, "atol": 1e-12},
        "given": dict(request.given),
        "solved_for": request.unknown,
        "scan_points": scan_points,
    }


def _no_fixed_point_reason(request: GaitRequest, counts: np.ndarray, ok_min: float, ok_max: float) -> str:
    """What the scan saw, in words (the CLI prints it with exit code 3)."""
    if request.infeasible:
        return request.infeasible
    lower, upper = request.lower, request.upper
    if request.mode == fpc.MODE_ANGLE:
        scanned = f"touchdown angles {math.degrees(lower):.4g}-{math.degrees(upper):.4g} deg"
    elif request.mode == fpc.MODE_SPEED:
        scanned = f"apex speeds {lower:.4g}-{upper:.4g}"
    else:
        scanned = f"apex heights {lower:.6g}-{upper:.6g}"
    total = int(counts.sum())
    failures = {Status.from_code(code).value: int(n) for code, n in enumerate(counts) if n and code != st.OK}
    n_ok = int(counts[st.OK])
    if n_ok == 0:
        if len(failures) == 1:
            return f"every stride in the range ({scanned}) ends in {next(iter(failures))}"
        listed = ", ".join(f"{n} {name}" for name, n in failures.items())
        return f"no stride in the range ({scanned}) completes: {listed} of {total}"
    failed = "; the others end in " + ", ".join(f"{n} {name}" for name, n in failures.items()) if failures else ""
    return (f"next apex height minus apex height stays between {ok_min:.4g} and {ok_max:.4g} (never zero) "
            f"over the {n_ok} of {total} strides that complete in the range ({scanned}){failed}")


def _fixed_point_from_out(leg, ground, out: np.ndarray, request: GaitRequest, x: float, residual: float,
                          speed_mismatch: float, iterations: int, eigenvalue: float, code: int, n_solutions: int,
                          options: dict) -> FixedPoint:
    height, speed, angle = request.state(x)
    inputs = {"height": height, "speed": speed, "touchdown_angle_deg": math.degrees(angle)}
    stride_result = result_from_core(out, leg, ground, inputs, {**options, "jacobian": False})
    status = Status.from_code(int(code))
    eig = _finite(eigenvalue)
    if status is Status.OK:
        reason = f"fixed point of the apex map, {request.unknown} solved (one of {n_solutions})"
    else:
        reason = (f"{status.message}: residual {residual:.3g} (bound {fpc.RESIDUAL_TOL:g}), speed mismatch "
                  f"{speed_mismatch:.3g} (bound {fpc.SPEED_MISMATCH_TOL:g}) after {iterations} strides")
    jacobian = public_jacobian(out, leg)
    return FixedPoint(
        status=status.value,
        reason=reason,
        touchdown_angle_deg=math.degrees(angle),
        apex_height=height,
        apex_speed=speed,
        energy=0.5 * speed * speed + height,
        eigenvalue=eig,
        stable=None if eig is None else abs(eig) < 1.0,
        residual=_finite(residual),
        speed_mismatch=_finite(speed_mismatch),
        iterations=int(iterations),
        n_solutions=int(n_solutions),
        stride=stride_result,
        inputs=dict(request.given),
        options=options,
        jacobian=jacobian,
    )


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
    return points, ""


def _solve_scipy(leg, ground, request: GaitRequest, scan_points: int, boundary_steps: int,
                 options: dict) -> tuple[list[FixedPoint], str]:
    """The independent route: scipy strides, sign-change brackets, brentq."""
    from scipy.optimize import brentq

    from ..stride_map import stride_reference

    p = core_parameters(leg, ground, DEFAULT_TOLERANCES, sensitivity=False)
    out = np.empty(st.N_OUT)

    def run(height, speed, angle) -> np.ndarray:
        stride_reference(p, height, speed, angle, out)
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
    if isinstance(scan_points, bool) or not isinstance(scan_points, (int, np.integer)) or not 3 <= scan_points <= 100_000:
        raise ValueError(f"scan_points must be an integer in [3, 100000], got {scan_points!r}")
    return ground, tolerances, int(scan_points)


@dataclass(frozen=True)
class GaitSearch:
    """Every fixed point one request has, or none and why.

    Attributes
    ----------
    points : list of FixedPoint
        Distinct gaits, sorted by touchdown angle (or by the solved apex coordinate).
    reason : str
        Empty when ``points`` is not; otherwise what the scan saw.
    request : GaitRequest
        The resolved request (mode, given values).
    options : dict
        The options that produced the search (recorded in every point too).
    """

    points: list
    reason: str
    request: GaitRequest
    options: dict

    @property
    def found(self) -> bool:
        """True when at least one gait exists."""
        return bool(self.points)

    @property
    def best(self) -> FixedPoint:
        """The gait with the smallest touchdown angle (then the lowest apex, then the
        slowest), or a ``no_fixed_point`` result carrying the reason."""
        if self.points:
            return self.points[0]
        return FixedPoint(status=Status.NO_FIXED_POINT.value,
                          reason=f"{Status.NO_FIXED_POINT.message}: {self.reason}",
                          touchdown_angle_deg=None, apex_height=None, apex_speed=None, energy=None,
                          eigenvalue=None, stable=None, residual=None, speed_mismatch=None, iterations=0,
                          n_solutions=0, stride=None, inputs=dict(self.request.given), options=self.options)


def search_fixed_points(leg, *, speed=None, height=None, touchdown_angle=None, energy=None, ground=None,
                        backend: str = "compiled", tolerances: Tolerances | None = None,
                        scan_points: int | None = None) -> GaitSearch:
    """Search one request's whole feasible range for gaits (docs/model.md "Return map and
    fixed points").

    Same keywords as ``fixed_point``. Returns a ``GaitSearch``: the gaits found, or none
    and the reason. Bad keywords: ValueError.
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
    """Every fixed point in the feasible range of the free unknown, distinct and sorted
    (by touchdown angle, or by the solved apex coordinate); an empty list when none.

    Same keywords as ``fixed_point``; ``scan_points`` sets the scan grid (default 181
    compiled, 41 scipy): two roots closer than a grid step are still separated when the
    residual's valley between them dips below zero (found from the exact derivative)."""
    return search_fixed_points(leg, speed=speed, height=height, touchdown_angle=touchdown_angle, energy=energy,
                               ground=ground, backend=backend, tolerances=tolerances,
                               scan_points=scan_points).points


def fixed_point(leg, *, speed=None, height=None, touchdown_angle=None, energy=None, ground=None,
                backend: str = "compiled", tolerances: Tolerances | None = None,
                scan_points: int | None = None) -> FixedPoint:
    """The gait for one request (docs/model.md "Return map and fixed points").

    Give ``speed`` and ``height`` (or one of them with ``energy``) to solve the touchdown
    angle [deg]; or ``touchdown_angle`` [deg] with one of ``energy``, ``speed``,
    ``height`` to solve the other apex coordinate. Where several gaits qualify the one
    with the smallest touchdown angle (then the lowest apex, then the slowest) is
    returned and ``n_solutions`` says how many exist. None found: status
    ``no_fixed_point`` and a reason saying what the scan saw. Bad keywords: ValueError.
    """
    return search_fixed_points(leg, speed=speed, height=height, touchdown_angle=touchdown_angle, energy=energy,
                               ground=ground, backend=backend, tolerances=tolerances,
                               scan_points=scan_points).best


def fixed_point_batch(params, speeds, heights, *, parallel: bool = True, scan_points: int = 16,
                      boundary_steps: int = 10) -> dict[str, np.ndarray]:
    """Touchdown angle of the gait at each row's apex speed and height, compiled.

    ``params`` is an (N, N_PARAMS) array of packed legs (``core_parameters(...,
    sensitivity=True)``). Each row is solved on its own (``_fixedpoint.solve_first``: a
    coarse scan of ``scan_points`` angles with cheap strides, brackets from sign changes,
    hidden pairs and failure boundaries bisected ``boundary_steps`` times where the
    residual heads for zero; Illinois on cheap strides, then Newton on the exact
    Jacobian at the leg's tolerances), so its result depends only on that row:
    identical bit for bit whatever the batch size, chunking or threading. The first
    (smallest) touchdown angle is reported; ``n_solutions`` counts the roots the coarse
    scan resolved (``fixed_points`` finds them all). Returns arrays ``status`` (codes
    of ``segslip.status``), ``touchdown_angle`` [rad], ``eigenvalue``, ``residual``
    (|h' - h|), ``iterations`` (full-accuracy strides), ``evaluations`` (all strides of
    the row), ``n_solutions``, ``stride_out`` (N, N_OUT, the stride at the fixed
    point). Numbers of rows without a fixed point are NaN; their status says why.
    """
    params = np.ascontiguousarray(params, dtype=float)
    speeds = np.ascontiguousarray(speeds, dtype=float).ravel()
    heights = np.ascontiguousarray(heights, dtype=float).ravel()
    if params.ndim != 2 or params.shape[1] != core.N_PARAMS:
        raise ValueError(f"params must have shape (N, {core.N_PARAMS}), got {params.shape}")
    n = params.shape[0]
    if speeds.shape[0] != n or heights.shape[0] != n:
        raise ValueError(f"speeds and heights must have {n} entries (one per params row), "
                         f"got {speeds.shape[0]} and {heights.shape[0]}")
    if not np.all(params[:, core.P_SENSITIVITY] > 0.0):
        raise ValueError("params rows must request the Jacobian: core_parameters(..., sensitivity=True)")
    if not 3 <= int(scan_points) <= 100_000:
        raise ValueError(f"scan_points must be in [3, 100000], got {scan_points!r}")
    if not 0 <= int(boundary_steps) <= 60:
        raise ValueError(f"boundary_steps must be in [0, 60], got {boundary_steps!r}")
    status = np.empty(n, dtype=np.int64)
    angle = np.full(n, np.nan)
    eigenvalue = np.full(n, np.nan)
    residual = np.full(n, np.nan)
    iterations = np.zeros(n, dtype=np.int64)
    evaluations = np.zeros(n, dtype=np.int64)
    n_solutions = np.zeros(n, dtype=np.int64)
    stride_out = np.empty((n, st.N_OUT))
    kernel = fpc.fixed_point_batch_parallel if parallel else fpc.fixed_point_batch_serial
    kernel(params, speeds, heights, int(scan_points), int(boundary_steps), status, angle, eigenvalue, residual,
           iterations, n_solutions, evaluations, stride_out)
    return {"status": status, "touchdown_angle": angle, "eigenvalue": eigenvalue, "residual": residual,
            "iterations": iterations, "evaluations": evaluations, "n_solutions": n_solutions,
            "stride_out": stride_out}


# ---------------------------------------------------------------- tables

@dataclass(frozen=True)
class GaitTable:
    """Rows of gait data (families, stability scans) with fixed columns."""

    columns: tuple[str, ...]
    rows: tuple[dict, ...]
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.rows)

    def to_rows(self) -> list[dict]:
        """The rows as a list of dicts (keys: ``columns``)."""
        return [dict(row) for row in self.rows]

    def column(self, name: str) -> np.ndarray:
        """One column as a float array (None -> NaN)."""
        if name not in self.columns:
            raise ValueError(f"column must be one of {', '.join(self.columns)}; got {name!r}")
        return np.array([np.nan if row[name] is None else row[name] for row in self.rows], dtype=float)

    def where(self, column: str, value) -> list[dict]:
        return [dict(row) for row in self.rows if row.get(column) == value]

    @property
    def folds(self) -> list[dict]:
        """Located folds (two branches meet; the continuation parameter turns)."""
        return self.where("point", "fold")

    @property
    def period_doublings(self) -> list[dict]:
        """Located period-doubling points (eigenvalue -1)."""
        return self.where("point", "period_doubling")

    def to_csv(self, path) -> None:
        """Write the rows as CSV (empty cells for None); ``meta`` is not written."""
        with open(path, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(self.columns))
            writer.writeheader()
            for row in self.rows:
                writer.writerow({k: ("" if row[k] is None else row[k]) for k in self.columns})

    def to_dict(self) -> dict:
        return {"columns": list(self.columns), "rows": self.to_rows(), "meta": self.meta}

    def to_json(self, path) -> None:
        """Write ``{"columns", "rows", "meta"}`` as JSON."""
        with open(path, "w") as handle:
            json.dump(_jsonable(self.to_dict()), handle, indent=1)


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


# ---------------------------------------------------------------- families

GAIT_PARAMETERS = ("touchdown_angle", "speed", "height", "energy")
LEG_PARAMETERS = ("stiffness", "knee_angle", "segment_ratio")
VARY = GAIT_PARAMETERS + LEG_PARAMETERS
FAMILY_COLUMNS = ("branch", "point", "parameter", "value", "touchdown_angle_deg", "apex_height", "apex_speed",
                  "energy", "eigenvalue", "stable", "residual", "stance_time", "stride_time", "stride_length",
                  "mean_speed", "peak_force", "min_knee_angle_deg", "cost_of_locomotion")
_CORRECTOR_TOL = 1e-13
_CORRECTOR_STEPS = 10
_GEOMETRY_STEP = 1e-6  # relative central-difference step for knee angle and segment ratio


class _Branch:
    """G(x, mu) = next height - height along one parameter mu, with its partials.

    dG/dx is exact (variational equations); dG/dmu is exact for stiffness (the core's
    d/d ln k) and for the gait parameters (exact Jacobian times the closed-form
    derivative of the apex state, itself by central differences of a closed form);
    knee angle and segment ratio use central differences of the stride."""

    def __init__(self, leg, ground, tolerances, vary, given):
        self.leg = leg
        self.ground = ground
        self.tolerances = tolerances
        self.vary = vary
        self.given = given
        self._packed: dict[float, tuple] = {}
        self.out = np.empty(st.N_OUT)
        self.traj = np.empty((0, st.N_TRAJ_COLS))

    def leg_at(self, mu: float):
        if self.vary in LEG_PARAMETERS:
            return dataclasses.replace(self.leg, **{self.vary: float(mu)})
        return self.leg

    def request(self, mu: float) -> GaitRequest:
        given = dict(self.given)
        if self.vary in GAIT_PARAMETERS:
            given[self.vary] = float(mu)
        return resolve_request(**given)

    def packed(self, mu: float):
        key = float(mu) if self.vary in LEG_PARAMETERS else 0.0
        if key not in self._packed:
            leg = self.leg_at(mu)
            self._packed = {key: (leg, core_parameters(leg, self.ground, self.tolerances, sensitivity=True))}
        return self._packed[key]

    def residual(self, x: float, mu: float):
        """(status, G, dG/dx) and the stride in ``self.out``."""
        leg, p = self.packed(mu)
        request = self.request(mu)
        code, r, dr, _ = fpc.evaluate(p, request.mode, float(x), request.a, request.b, self.out, self.traj)
        return code, r, dr, request

    def evaluate(self, x: float, mu: float):
        """(status, G, dG/dx, dG/dmu, eigenvalue, out copy)."""
        code, r, dr, request = self.residual(x, mu)
        if code != st.OK:
            return code, math.nan, math.nan, math.nan, math.nan, None
        out = self.out.copy()
        jac = out[st.O_JACOBIAN:st.O_JACOBIAN + 4]
        height, speed, _ = request.state(x)
        eig = float(fpc.energy_eigenvalue(out, speed))
        if self.vary == "stiffness":
            g_mu = jac[3] / mu
        elif self.vary in GAIT_PARAMETERS:
            delta = 1e-6 * max(1.0, abs(mu))
            plus = np.array(self.request(mu + delta).state(x))
            minus = np.array(self.request(mu - delta).state(x))
            ds = (plus - minus) / (2.0 * delta)
            g_mu = jac[0] * ds[0] + jac[1] * ds[1] + jac[2] * ds[2] - ds[0]
        else:
            delta = _GEOMETRY_STEP * max(1.0, abs(mu))
            values = []
            for m in (mu + delta, mu - delta):
                c, rm, _, _ = self.residual(x, m)
                values.append(rm if c == st.OK else math.nan)
            g_mu = (values[0] - values[1]) / (2.0 * delta)
            self.packed(mu)
        if not math.isfinite(g_mu):
            return fpc.NOT_CONVERGED, r, dr, math.nan, eig, out
        return code, r, dr, g_mu, eig, out


def _check_vary(leg, vary, start, stop, given):
    check.choice("vary", vary, VARY)
    start = check.real("start", start)
    stop = check.real("stop", stop)
    if start == stop:
        raise ValueError(f"start and stop must differ, got {start!r} twice")
    if vary in GAIT_PARAMETERS and given.get(vary) is not None:
        raise ValueError(f"{vary} is the varied parameter: give it as start/stop, not as a keyword")
    if vary in LEG_PARAMETERS and not hasattr(leg, vary):
        raise ValueError(f"vary={vary!r} needs a knee leg; a {leg.kind} leg has no {vary}")
    if vary in LEG_PARAMETERS:
        for value in (start, stop):
            dataclasses.replace(leg, **{vary: value})  # validates the range (ValueError)
    return start, stop


def family(leg, vary: str, start: float, stop: float, *, speed=None, height=None, touchdown_angle=None,
           energy=None, ground=None, tolerances: Tolerances | None = None, max_points: int = 400,
           max_step: float = 0.05) -> GaitTable:
    """Fixed points continued along one parameter (docs/model.md "Return map and fixed points").

    ``vary`` is one of touchdown_angle [deg], speed, height, energy, stiffness,
    knee_angle [deg], segment_ratio; the other gait keywords fix the rest of the request
    exactly as in ``fixed_point`` (e.g. ``vary="touchdown_angle", energy=2.3`` follows
    the apex height at fixed energy). Every fixed point at ``start`` seeds a branch;
    pseudo-arclength continuation (predictor along the tangent of G(x, mu) = 0, Newton
    corrector on the exact Jacobian) follows it through folds until mu leaves
    [start, stop] or no stride completes. Folds (the parameter turns: two gaits meet) and
    period-doubling points (eigenvalue -1) are located between continuation points by
    brentq on the chord and inserted as rows with ``point`` = "fold" /
    "period_doubling". ``max_step`` is the largest arclength step in scaled units
    (the parameter scaled by |stop - start|)."""
    check_leg(leg)
    ground = check_ground(ground)
    tolerances = DEFAULT_TOLERANCES if tolerances is None else tolerances
    given = {k: v for k, v in dict(speed=speed, height=height, touchdown_angle=touchdown_angle,
                                  energy=energy).items() if v is not None}
    start, stop = _check_vary(leg, vary, start, stop, given)
    check.in_range("max_step", max_step, 0.0, 1.0, high_open=False)
    if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 2:
        raise ValueError(f"max_points must be an integer >= 2, got {max_points!r}")
    branch = _Branch(leg, ground, tolerances, vary, given)
    branch.request(start)  # validates the gait keywords for this parameter
    seeds = fixed_points(branch.leg_at(start), ground=ground, tolerances=tolerances,
                         **{**given, **({vary: start} if vary in GAIT_PARAMETERS else {})})
    meta = {"vary": vary, "start": start, "stop": stop, "given": given, "leg": leg.to_dict(),
            "ground": ground.to_dict(), "branches": [], "solved_for": branch.request(start).unknown}
    rows: list[dict] = []
    scale_mu = abs(stop - start)
    low, high = min(start, stop), max(start, stop)
    for seed in seeds:
        if seed.status != Status.OK.value:
            continue
        x0 = _unknown_of(seed, branch.request(start))
        if _on_traced(rows, x0, start):
            continue  # this seed lies on a branch traced already
        index = len(meta["branches"])
        end = _trace(branch, index, x0, start, stop, scale_mu, low, high, max_points, max_step, rows)
        meta["branches"].append({"branch": index, "seed_value": start, "end": end})
    if not seeds:
        meta["reason"] = fixed_point(branch.leg_at(start), ground=ground, tolerances=tolerances,
                                     **{**given, **({vary: start} if vary in GAIT_PARAMETERS else {})}).reason
    table_rows = tuple({k: row.get(k) for k in FAMILY_COLUMNS} for row in rows)
    return GaitTable(FAMILY_COLUMNS, table_rows, meta)


def _on_traced(rows: list[dict], x0: float, mu0: float, tolerance: float = 2e-3) -> bool:
    """Whether a traced branch passes through (x0, mu0): linear interpolation between
    consecutive rows of one branch that straddle mu0 (steps are short: the chord error
    is far below ``tolerance`` while distinct gaits differ by more)."""
    for a, b in zip(rows, rows[1:]):
        if a["branch"] != b["branch"]:
            continue
        da, db = a["value"] - mu0, b["value"] - mu0
        if da * db > 0.0:
            continue
        weight = 0.0 if da == db else da / (da - db)
        if abs(a["_x"] + weight * (b["_x"] - a["_x"]) - x0) < tolerance:
            return True
    return False


def _unknown_of(point: FixedPoint, request: GaitRequest) -> float:
    if request.mode == fpc.MODE_ANGLE:
        return math.radians(point.touchdown_angle_deg)
    if request.mode == fpc.MODE_SPEED:
        return point.apex_speed
    return point.apex_height


def _row(branch: _Branch, index: int, kind: str, x: float, mu: float, residual: float, eig: float,
         out: np.ndarray) -> dict:
    request = branch.request(mu)
    height, speed, angle = request.state(x)
    inputs = {"height": height, "speed": speed, "touchdown_angle_deg": math.degrees(angle)}
    stride_data = result_from_core(out, branch.leg_at(mu), branch.ground, inputs, {"jacobian": False}).to_dict()
    row = {"branch": index, "point": kind, "parameter": branch.vary, "value": float(mu),
           "touchdown_angle_deg": math.degrees(angle), "apex_height": height, "apex_speed": speed,
           "energy": 0.5 * speed * speed + height, "eigenvalue": _finite(eig),
           "stable": bool(abs(eig) < 1.0) if math.isfinite(eig) else None, "residual": _finite(abs(residual)),
           "_x": x}
    for key in ("stance_time", "stride_time", "stride_length", "mean_speed", "peak_force", "min_knee_angle_deg",
                "cost_of_locomotion"):
        row[key] = _finite(stride_data[key]) if stride_data[key] is not None else None
    return row


def _tangent(g_x: float, g_mu: float, scale_mu: float) -> np.ndarray:
    # scaled coordinates (x, mu / scale_mu): the gradient is (g_x, g_mu * scale_mu)
    t = np.array([-g_mu * scale_mu, g_x])
    return t / np.hypot(*t)


def _correct(branch: _Branch, w: np.ndarray, tangent: np.ndarray, predicted: np.ndarray, scale_mu: float):
    """Newton on [G = 0, tangent . (w - predicted) = 0] in scaled coordinates."""
    for iteration in range(1, _CORRECTOR_STEPS + 1):
        x, mu = w[0], w[1] * scale_mu
        code, g, g_x, g_mu, eig, out = branch.evaluate(x, mu)
        if code != st.OK:
            return None, code, iteration
        matrix = np.array([[g_x, g_mu * scale_mu], tangent])
        rhs = np.array([g, float(tangent @ (w - predicted))])
        try:
            delta = np.linalg.solve(matrix, rhs)
        except np.linalg.LinAlgError:
            return None, fpc.NOT_CONVERGED, iteration
        if abs(g) <= _CORRECTOR_TOL and np.max(np.abs(delta)) < 1e-10:
            return (w.copy(), g, g_x, g_mu, eig, out), st.OK, iteration
        w = w - delta
    return None, fpc.NOT_CONVERGED, _CORRECTOR_STEPS


def _on_branch(branch: _Branch, c: np.ndarray, normal: np.ndarray, scale_mu: float):
    """The branch point on the line c + tau normal (Newton in tau)."""
    tau = 0.0
    for _ in range(_CORRECTOR_STEPS + 5):
        w = c + tau * normal
        code, g, g_x, g_mu, eig, out = branch.evaluate(w[0], w[1] * scale_mu)
        if code != st.OK:
            return None
        slope = g_x * normal[0] + g_mu * scale_mu * normal[1]
        step = g / slope
        if abs(g) <= _CORRECTOR_TOL or abs(step) < 1e-15:
            return w, g, g_x, g_mu, eig, out
        tau -= step
    return None


def _locate(branch: _Branch, w0, w1, indicator, scale_mu: float):
    """Zero of ``indicator(point)`` on the branch between scaled points w0 and w1."""
    from scipy.optimize import brentq

    chord = w1 - w0
    normal = np.array([-chord[1], chord[0]]) / np.hypot(*chord)
    cache = {}

    def f(s):
        point = _on_branch(branch, w0 + s * chord, normal, scale_mu)
        if point is None:
            return math.nan
        cache[s] = point
        return indicator(point)

    try:
        f0, f1 = f(0.0), f(1.0)
        if not (math.isfinite(f0) and math.isfinite(f1)) or (f0 < 0) == (f1 < 0):
            return None
        s = brentq(f, 0.0, 1.0, xtol=1e-13, maxiter=100)
    except (ValueError, RuntimeError):
        return None
    if s not in cache:
        f(s)
    return cache.get(s)


def _trace(branch, index, x0, start, stop, scale_mu, low, high, max_points, max_step, rows) -> str:
    """Follow one branch from (x0, start); appends rows; returns why it ended."""
    direction = 1.0 if stop > start else -1.0
    code, g, g_x, g_mu, eig, out = branch.evaluate(x0, start)
    if code != st.OK:
        return f"the seed stride failed: {Status.from_code(code).value}"
    w = np.array([x0, start / scale_mu])
    tangent = _tangent(g_x, g_mu, scale_mu)
    if tangent[1] * direction < 0 or (tangent[1] == 0.0 and tangent[0] < 0):
        tangent = -tangent
    rows.append(_row(branch, index, "start", x0, start, g, eig, out))
    step = 0.2 * max_step
    previous = (w, g, g_x, g_mu, eig, out)
    for _ in range(max_points):
        predicted = w + step * tangent
        result, code, used = _correct(branch, predicted.copy(), tangent, predicted, scale_mu)
        if result is None:
            step *= 0.5
            if step < 1e-8:
                return (f"the continuation stopped at {branch.vary} = {w[1] * scale_mu:.8g}: "
                        f"{Status.from_code(code).value} ahead")
            continue
        w_new, g, g_x, g_mu, eig, out = result
        new_tangent = _tangent(g_x, g_mu, scale_mu)
        if new_tangent @ tangent < 0:
            new_tangent = -new_tangent
        # special points between the previous and the new point
        specials = []
        if (tangent[1] > 0) != (new_tangent[1] > 0):
            # the tangent's parameter component is proportional to dG/dx
            point = _locate(branch, w, w_new, lambda pt: pt[2], scale_mu)
            if point is not None:
                specials.append(("fold", point))
        eig_old = previous[4]
        if math.isfinite(eig_old) and math.isfinite(eig) and (eig_old + 1.0 < 0) != (eig + 1.0 < 0):
            point = _locate(branch, w, w_new, lambda pt: pt[4] + 1.0, scale_mu)
            if point is not None:
                specials.append(("period_doubling", point))
        specials.sort(key=lambda item: float((item[1][0] - w) @ tangent))
        for kind, (wp, gp, _gx, _gm, eigp, outp) in specials:
            rows.append(_row(branch, index, kind, wp[0], wp[1] * scale_mu, gp, eigp, outp))
        mu_new = w_new[1] * scale_mu
        if not (low - 1e-12 * scale_mu <= mu_new <= high + 1e-12 * scale_mu):
            # close the branch exactly on the bound it crossed (Newton in x at fixed mu)
            bound = high if mu_new > high else low
            weight = (bound / scale_mu - w[1]) / (w_new[1] - w[1])
            c = w + weight * (w_new - w)
            c[1] = bound / scale_mu
            point = _on_branch(branch, c, np.array([1.0, 0.0]), scale_mu)
            if point is not None:
                wp, gp, _gx, _gm, eigp, outp = point
                rows.append(_row(branch, index, "end", wp[0], bound, gp, eigp, outp))
            return f"{branch.vary} left [{low:g}, {high:g}]"
        rows.append(_row(branch, index, "regular", w_new[0], mu_new, g, eig, out))
        w, tangent, previous = w_new, new_tangent, result
        step = min(step * 1.5, max_step) if used <= 3 else (step * 0.5 if used >= 6 else step)
    return f"max_points = {max_points} reached"


# ---------------------------------------------------------------- stability

STABILITY_COLUMNS = ("touchdown_angle_deg", "apex_height", "apex_speed", "energy", "eigenvalue", "stable",
                     "residual", "status")
_EDGE_BISECTIONS = 14


def _solve_many(p: np.ndarray, modes, a_values, b_values, lowers, uppers, scan_points: int):
    n = len(a_values)
    params = np.ascontiguousarray(np.broadcast_to(p, (n, p.size)))
    roots = np.full((n, fpc.MAX_ROOTS, fpc.N_ROOT_COLS), np.nan)
    summaries = np.empty((n, fpc.N_SUMMARY))
    first = np.empty((n, st.N_OUT))
    fpc.solve_batch(params, np.asarray(modes, dtype=np.int64), np.asarray(a_values, dtype=float),
                    np.asarray(b_values, dtype=float), np.asarray(lowers, dtype=float),
                    np.asarray(uppers, dtype=float), int(scan_points), 30, roots, summaries, first)
    return roots, summaries


@dataclass(frozen=True)
class StabilityWindows:
    """Touchdown angles [deg] at which a self-stable gait (|eig| < 1) exists at one
    energy (Seyfarth et al. 2002; Rummel & Seyfarth 2008 for segmented legs)."""

    energy: float
    windows: tuple[tuple[float, float], ...]
    table: GaitTable
    options: dict

    def to_dict(self) -> dict:
        return {"energy": self.energy,
                "windows": [{"from_deg": lo, "to_deg": hi} for lo, hi in self.windows],
                "options": self.options}


def stability_windows(leg, *, energy=None, speed=None, height=None, angles=(1.0, 89.0), step: float = 0.5,
                      ground=None, tolerances: Tolerances | None = None, scan_points: int = 121) -> StabilityWindows:
    """The self-stable touchdown-angle windows at gait energy ``energy`` (or that of the
    apex ``speed`` and ``height``). Every fixed point at each angle of the grid
    (``angles`` [deg] every ``step`` deg, apex height solved at the energy) is found;
    an angle is in a window when one of its gaits has |eig| < 1; window edges are
    refined by bisection in the angle to ~step/2^14."""
    check_leg(leg)
    ground = check_ground(ground)
    tolerances = DEFAULT_TOLERANCES if tolerances is None else tolerances
    if energy is None:
        if speed is None or height is None:
            raise ValueError("give energy, or both speed and height (the gait energy)")
        energy = 0.5 * check.non_negative("speed", speed) ** 2 + check.positive("height", height)
    elif speed is not None or height is not None:
        raise ValueError("give energy, or speed and height, not both")
    energy = check.positive("energy", energy)
    lo_deg = check.in_range("angles[0]", angles[0], 0.0, 90.0, low_open=False)
    hi_deg = check.in_range("angles[1]", angles[1], 0.0, 90.0, low_open=False)
    if not lo_deg < hi_deg:
        raise ValueError(f"angles must be increasing (from, to), got {angles!r}")
    step = check.in_range("step", step, 0.0, hi_deg - lo_deg, high_open=False)
    grid = np.linspace(lo_deg, hi_deg, int(round((hi_deg - lo_deg) / step)) + 1)
    p = core_parameters(leg, ground, tolerances, sensitivity=True)

    def scan(angle_values):
        radians = np.radians(angle_values)
        cos_td = np.cos(radians)
        roots, summaries = _solve_many(p, np.full(len(radians), fpc.MODE_HEIGHT_AT_ENERGY), radians,
                                       np.full(len(radians), energy), cos_td + _EDGE,
                                       np.full(len(radians), energy - _EDGE), scan_points)
        stable = np.zeros(len(radians), dtype=bool)
        for i in range(len(radians)):
            n = int(summaries[i, fpc.S_N_ROOTS])
            ok = roots[i, :n, fpc.R_STATUS] == st.OK
            stable[i] = bool(np.any(ok & (np.abs(roots[i, :n, fpc.R_EIGENVALUE]) < 1.0)))
        return roots, summaries, stable

    roots, summaries, stable = scan(grid)
    rows = []
    for i, angle in enumerate(grid):
        for k in range(int(summaries[i, fpc.S_N_ROOTS])):
            eig = roots[i, k, fpc.R_EIGENVALUE]
            rows.append({"touchdown_angle_deg": float(angle), "apex_height": float(roots[i, k, fpc.R_HEIGHT]),
                         "apex_speed": float(roots[i, k, fpc.R_SPEED]), "energy": energy, "eigenvalue": _finite(eig),
                         "stable": bool(abs(eig) < 1.0) if math.isfinite(eig) else None,
                         "residual": float(roots[i, k, fpc.R_RESIDUAL]),
                         "status": Status.from_code(int(roots[i, k, fpc.R_STATUS])).value})

    def edge(inside: float, outside: float) -> float:
        for _ in range(_EDGE_BISECTIONS):
            middle = 0.5 * (inside + outside)
            if scan(np.array([middle]))[2][0]:
                inside = middle
            else:
                outside = middle
        return inside

    windows = []
    i = 0
    while i < len(grid):
        if not stable[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(grid) and stable[j + 1]:
            j += 1
        lower = edge(grid[i], grid[i - 1]) if i > 0 else float(grid[i])
        upper = edge(grid[j], grid[j + 1]) if j + 1 < len(grid) else float(grid[j])
        windows.append((float(lower), float(upper)))
        i = j + 1
    options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "angles": [lo_deg, hi_deg], "step": step,
               "scan_points": scan_points}
    table = GaitTable(STABILITY_COLUMNS, tuple(rows), {"energy": energy, **options})
    return StabilityWindows(energy, tuple(windows), table, options)


def eigenvalue_map(leg, touchdown_angles, speeds, *, ground=None, tolerances: Tolerances | None = None,
                   scan_points: int = 61):
    """The energy-level eigenvalue over touchdown angle [deg] x apex speed, the apex
    height solved at each cell (mode: angle and speed). Returns an ``xarray.Dataset``
    with ``eigenvalue`` and ``apex_height`` of the lowest gait of each cell,
    ``n_solutions``, ``stable`` (any gait of the cell has |eig| < 1) and ``status``
    (codes of ``segslip.status``); NaN where no gait exists."""
    import xarray as xr

    check_leg(leg)
    ground = check_ground(ground)
    tolerances = DEFAULT_TOLERANCES if tolerances is None else tolerances
    angles = np.atleast_1d(np.asarray(touchdown_angles, dtype=float))
    speed_values = np.atleast_1d(np.asarray(speeds, dtype=float))
    if angles.ndim != 1 or not np.all((angles >= 0.0) & (angles < 90.0)):
        raise ValueError(f"touchdown_angles must be a 1-D array in [0, 90) deg, got {touchdown_angles!r}")
    if speed_values.ndim != 1 or not np.all(speed_values >= 0.0) or not np.all(np.isfinite(speed_values)):
        raise ValueError(f"speeds must be a 1-D array of finite values >= 0, got {speeds!r}")
    p = core_parameters(leg, ground, tolerances, sensitivity=True)
    grid_angle, grid_speed = np.meshgrid(np.radians(angles), speed_values, indexing="ij")
    a = grid_angle.ravel()
    b = grid_speed.ravel()
    cos_td = np.cos(a)
    roots, summaries = _solve_many(p, np.full(a.size, fpc.MODE_HEIGHT_AT_SPEED), a, b, cos_td + _EDGE,
                                   cos_td + HEIGHT_SPAN, scan_points)
    shape = grid_angle.shape
    n_solutions = summaries[:, fpc.S_N_ROOTS].astype(int)
    first_ok = roots[:, 0, fpc.R_STATUS] == st.OK
    eigenvalue = np.where(first_ok, roots[:, 0, fpc.R_EIGENVALUE], np.nan)
    height = np.where(first_ok, roots[:, 0, fpc.R_HEIGHT], np.nan)
    stable = np.zeros(a.size, dtype=bool)
    for i in range(a.size):
        n = n_solutions[i]
        ok = roots[i, :n, fpc.R_STATUS] == st.OK
        stable[i] = bool(np.any(ok & (np.abs(roots[i, :n, fpc.R_EIGENVALUE]) < 1.0)))
    dims = ("touchdown_angle_deg", "speed")
    return xr.Dataset(
        {"eigenvalue": (dims, eigenvalue.reshape(shape)), "apex_height": (dims, height.reshape(shape)),
         "n_solutions": (dims, n_solutions.reshape(shape)), "stable": (dims, stable.reshape(shape)),
         "status": (dims, summaries[:, fpc.S_STATUS].astype(int).reshape(shape))},
        coords={"touchdown_angle_deg": angles, "speed": speed_values},
        attrs={"leg": json.dumps(leg.to_dict()), "ground": json.dumps(ground.to_dict()),
               "solved_for": "apex_height", "scan_points": scan_points},
    )
