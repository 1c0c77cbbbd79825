"""Families of gaits: pseudo-arclength continuation of fixed points along one parameter,
with folds and period doubling located on the way (docs/model.md "Return map and fixed
points", "Stability")."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._core import fixedpoint as fpc
from .._core import stance as st
from ..model import Status
from ..model import validate as check
from ..stride_map import DEFAULT_TOLERANCES, Tolerances, check_ground, check_leg, core_parameters, result_from_core
from ._fixed_point import LIMITS, fixed_point, fixed_points
from ._request import GaitRequest, resolve_request
from ._result import FixedPoint, _finite
from ._table import GaitTable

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

    Every fixed point at ``start`` seeds a branch; pseudo-arclength continuation (predictor
    along the tangent of G(x, mu) = 0, Newton corrector on the exact Jacobian) follows it
    through folds until mu leaves [start, stop] or no stride completes. Folds (the parameter
    turns: two gaits meet) and period-doubling points (eigenvalue -1) are located between
    continuation points by brentq on the chord and inserted as rows with ``point`` =
    "fold" / "period_doubling".

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg (a knee leg to vary knee_angle or segment_ratio).
    vary : str
        One of touchdown_angle [deg], speed, height, energy, stiffness, knee_angle [deg],
        segment_ratio (``VARY``).
    start, stop : float
        The parameter's range.
    speed, height, touchdown_angle, energy : float, optional
        The rest of the request, exactly as in ``fixed_point`` (e.g. ``vary="touchdown_angle",
        energy=2.3`` follows the apex height at fixed energy).
    ground : Ground, optional
        The compliant ground.
    tolerances : Tolerances, optional
        Error control of the compiled strides.
    max_points : int
        Continuation steps per branch.
    max_step : float
        Largest arclength step in scaled units (the parameter scaled by |stop - start|).

    Returns
    -------
    GaitTable
        Rows ``FAMILY_COLUMNS``; ``meta`` says how each branch ended.

    Examples
    --------
    >>> import segslip
    >>> table = segslip.family(segslip.StraightLeg(20.0), "stiffness", 20.0, 20.5, touchdown_angle=27.0,
    ...                        energy=2.33)
    >>> len(table.folds)
    1
    """
    check_leg(leg)
    ground = check_ground(ground)
    tolerances = DEFAULT_TOLERANCES if tolerances is None else tolerances
    given = {k: v for k, v in dict(speed=speed, height=height, touchdown_angle=touchdown_angle,
                                  energy=energy).items() if v is not None}
    start, stop = _check_vary(leg, vary, start, stop, given)
    check.in_range("max_step", max_step, 0.0, 1.0, high_open=False)
    max_points = check.count("max_points", max_points, 2, LIMITS["max_points"],
                             "raise segslip.gaits.LIMITS['max_points'] for more")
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
