"""Gait records: one fixed point (``FixedPoint``) and every fixed point of one request
or none and why (``GaitSearch``) (docs/model.md "Return map and fixed points")."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._core import fixedpoint as fpc
from .._core import stance as st
from ..model import Ground, Status, StatusRecord, options
from ..stride_map import STRIDE_KEYS, StrideResult, Tolerances, public_jacobian, result_from_core
from ._request import GaitRequest

# ---------------------------------------------------------------- results

@dataclass(frozen=True)
class FixedPoint(StatusRecord):
    """One gait (docs/model.md "Return map and fixed points", paper eqs. 11-12).

    Numbers are None when no fixed point was found; ``status`` then names why
    (``no_fixed_point``, ``not_converged``) and ``reason`` explains it.

    Attributes
    ----------
    status, reason : str
        ``ok`` or the failure, and the explanation.
    touchdown_angle_deg, apex_height, apex_speed, energy : float or None
        The gait: touchdown angle [deg], apex [l0], [sqrt(g l0)], E = speed^2/2 + height.
    eigenvalue : float or None
        Of the return map on the energy level (docs/model.md "Stability").
    stable : bool or None
        |eigenvalue| < 1.
    residual, speed_mismatch : float or None
        |h' - h| and v' - v at the gait.
    iterations : int
        Strides at the leg's tolerances spent on this root.
    n_solutions : int or None
        Roots the search resolved (``fixed_points`` finds them all); None when they were
        not counted (``fixed_point`` without ``count_solutions=True``).
    stride : StrideResult or None
        The stride at the gait (losses, forces, times).
    inputs, options : dict
        The request as given and the options that produced it.
    jacobian : list or None
        d(next height, next speed)/d(height, speed, angle [rad], stiffness), 2 x 4.
    root : str
        Which of the request's fixed points this is (the ``root`` setting: ``smallest``,
        ``stable`` or ``closest``).
    roots : tuple of dict
        Every fixed point of the request when it has more than one (touchdown angle
        [deg], apex height and speed, eigenvalue, stable), sorted as ``fixed_points``
        sorts them; empty when this is the only one found.

    Examples
    --------
    >>> import segslip
    >>> gait = segslip.fixed_point(segslip.StraightLeg(20.0), speed=1.6, height=1.05)
    >>> gait.ok, gait.stable
    (True, False)
    """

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
    n_solutions: int | None
    stride: StrideResult | None
    inputs: dict
    options: dict
    jacobian: list | None = field(default=None, repr=False)
    root: str = "smallest"
    roots: tuple = ()


    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every stride key (``segslip.stride_map.STRIDE_KEYS``) at the fixed point,
        then the gait's own keys and the options.

        Returns
        -------
        dict
            The CLI's ``fixedpoint --json`` keys.
        """
        stride_data = self.stride.to_dict() if self.stride is not None else {}
        out: dict[str, Any] = {key: stride_data.get(key) for key in STRIDE_KEYS}
        out["status"] = self.status
        out["reason"] = self.reason
        for key in ("touchdown_angle_deg", "apex_height", "apex_speed", "energy", "eigenvalue", "stable",
                    "residual", "speed_mismatch", "iterations", "n_solutions", "root"):
            out[key] = getattr(self, key)
        out["roots"] = [dict(summary) for summary in self.roots]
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
    if status is Status.OK and not stride_result.ok:  # a gait of the apex map whose stride is not physical
        status = Status.from_name(stride_result.status)
        reason = f"fixed point of the apex map, {request.unknown} solved, but {stride_result.reason}"
    elif status is Status.OK:
        counted = "" if n_solutions is None else f" (one of {n_solutions})"
        reason = f"fixed point of the apex map, {request.unknown} solved{counted}"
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
        n_solutions=None if n_solutions is None else int(n_solutions),
        stride=stride_result,
        inputs=dict(request.given),
        options=options,
        jacobian=jacobian,
    )


def root_summary(point: FixedPoint) -> dict:
    """One gait as ``FixedPoint.roots`` lists it."""
    return {"touchdown_angle_deg": point.touchdown_angle_deg, "apex_height": point.apex_height,
            "apex_speed": point.apex_speed, "eigenvalue": point.eigenvalue, "stable": point.stable}


def check_root(root: str, root_near, angle_given: bool = False) -> tuple[str, float | None]:
    """The ``root`` and ``root_near`` settings checked together (``closest`` picks by
    touchdown angle, so it needs ``root_near`` and a request that solves the angle)."""
    root = options.check("root", root)
    if root != "closest":
        if root_near is not None:
            raise ValueError(f"root_near applies only with root='closest' (root is {root!r})")
        return root, None
    if root_near is None:
        raise ValueError("root='closest' needs root_near, the touchdown angle [deg] to pick the fixed point nearest to")
    if angle_given:
        raise ValueError("root='closest' picks by touchdown angle, which is given here: every gait of this request "
                         "has it (use root='smallest' or 'stable')")
    return root, options.check("root_near", root_near)


def with_root(point: FixedPoint, root: str, near: float | None) -> FixedPoint:
    """The point with the root choice recorded among its options."""
    chosen = {"root": root, **({"root_near": near} if near is not None else {})}
    return dataclasses.replace(point, root=root, options={**point.options, **chosen})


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
        """True when at least one gait exists.

        Returns
        -------
        bool
        """
        return bool(self.points)

    @property
    def best(self) -> FixedPoint:
        """The gait with the smallest touchdown angle (then the lowest apex, then the slowest).

        Returns
        -------
        FixedPoint
            The first gait, or a ``no_fixed_point`` result carrying the reason.
        """
        if self.points:
            return self.points[0]
        return self._no_gait(f"{Status.NO_FIXED_POINT.message}: {self.reason}")

    def _no_gait(self, reason: str, roots: tuple = ()) -> FixedPoint:
        """A ``no_fixed_point`` record of this request, naming the roots it passed over."""
        return FixedPoint(status=Status.NO_FIXED_POINT.value, reason=reason, touchdown_angle_deg=None,
                          apex_height=None, apex_speed=None, energy=None, eigenvalue=None, stable=None,
                          residual=None, speed_mismatch=None, iterations=0, n_solutions=len(roots), stride=None,
                          inputs=dict(self.request.given), options=self.options, roots=roots)

    @property
    def roots(self) -> tuple:
        """Every gait as ``FixedPoint.roots`` lists it, when there are several; else empty.

        Returns
        -------
        tuple of dict
        """
        return tuple(root_summary(point) for point in self.points) if len(self.points) > 1 else ()

    def pick(self, root: str = "smallest", root_near: float | None = None) -> FixedPoint:
        """The gait the ``root`` setting picks (docs/model.md "Return map and fixed
        points"), with every gait listed in ``roots`` when there are several, and the
        choice recorded in its options.

        Parameters
        ----------
        root : {"smallest", "stable", "closest"}
            The smallest touchdown angle (``best``), the first self-stable one, or the one
            nearest ``root_near``.
        root_near : float, optional
            With ``closest``: a touchdown angle [deg].

        Returns
        -------
        FixedPoint
            ``no_fixed_point`` when there is none, or (``stable``) none is self-stable,
            naming every root found.
        """
        root, near = check_root(root, root_near, self.request.mode != fpc.MODE_ANGLE)
        return with_root(self._picked(root, near), root, near)

    def _picked(self, root: str, near: float | None) -> FixedPoint:
        points = self.points
        if not points:
            return self.best
        roots = self.roots
        if root == "smallest":
            return dataclasses.replace(points[0], roots=roots)
        if root == "closest":
            pick = min(range(len(points)), key=lambda k: abs(points[k].touchdown_angle_deg - near))
            how = f"the closest to {near:g} deg"
        else:
            stable = [k for k, point in enumerate(points) if point.stable]
            if not stable:
                listed = ", ".join(f"{p.touchdown_angle_deg:.4f} deg (eigenvalue {p.eigenvalue:.4g})" for p in points)
                return self._no_gait(f"no self-stable periodic gait for this request (root='stable'); the "
                                     f"{len(points)} found: {listed}",
                                     tuple(root_summary(point) for point in points))  # a lone root is named too
            pick = stable[0]
            how = "the first self-stable one"
        point = points[pick]
        return dataclasses.replace(point, roots=roots,
                                   reason=f"{point.reason}; root={root!r}: {how} (root {pick + 1} by touchdown angle)")
