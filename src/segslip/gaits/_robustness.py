"""Robustness of one gait (docs/model.md "Robustness of one gait"): the largest single
step down and up of the ground it survives open loop, its viability measure, and the
strides it takes to recover from a small disturbance.

Every stride is the lossless apex map, ``stride(..., losses=False)``: the compiled
kernel called directly with the same packed vector, stride by stride, each from the apex
the one before reached. The passive map conserves the energy above the ground it runs
on, so a step down by ``d`` met at the next touchdown is the same runner at an apex
``d`` higher above the new ground with its speed unchanged (and a step up by ``u`` one
``u`` lower).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._core import stance as st
from ..model import Status, StatusRecord
from ..model import validate as check
from ..stride_map import check_ground, check_leg, check_tolerances, packed_for
from ._fixed_point import fixed_point

#: default strides the runner must complete after the step
STRIDES = 50
#: the bisection's resolution of a step [l0]
STEP_TOLERANCE = 1e-4
#: the largest step down searched [l0] (a gait that survives it reports it, at_limit)
STEP_DOWN_LIMIT = 5.0
#: the first step tried [l0]; grown by GROWTH until the runner fails, then bisected
FIRST_STEP = 1e-3
#: a factor of 4, not 2: each survived step costs all the strides, a failed one mostly a
#: few, so fewer survived steps on the way up pay for the wider bracket they leave
GROWTH = 4.0
#: the apex-height disturbance of steps_to_recover, relative to the gait's height
DISTURBANCE = 0.01
#: back at the gait: |apex height - the gait's| at most this [l0]
RECOVERED = 1e-6
#: strides followed before a stable gait that has not recovered is reported as not recovering
RECOVER_LIMIT = 100_000
#: the largest ``strides`` accepted (work is strides x the bisection's evaluations)
MAX_STRIDES = 100_000

_NO_TRAJECTORY = np.empty((0, st.N_TRAJ_COLS))


@dataclass(frozen=True)
class Robustness(StatusRecord):
    """How much the gait survives (docs/model.md "Robustness of one gait").

    Numbers are None when the request has no gait; ``status`` then names why
    (``no_fixed_point``, ``not_converged``) and ``reason`` explains it.

    Attributes
    ----------
    status, reason : str
        ``ok`` or why there is no gait.
    touchdown_angle_deg, apex_height, apex_speed, energy, eigenvalue, stable
        The gait (as ``FixedPoint``).
    strides : int
        Strides the runner must complete after a step.
    max_step_down, max_step_up : float or None
        The largest step [l0] after which all ``strides`` strides complete (the lower end
        of the bisection's bracket, which it survived).
    step_down_bracket, step_up_bracket : tuple or None
        (survived, failed) steps [l0], at most ``step_tolerance`` apart; failed is None
        when the runner survived the search range's end.
    step_down_failure, step_up_failure : str or None
        The status that ended the run from the failed end of the bracket.
    step_down_at_limit, step_up_at_limit : bool or None
        The runner survived the end of the search range (``step_down_limit``; for a step
        up, the height at which the foot is below the new ground at the apex).
    max_step_down_m, max_step_up_m : float or None
        In metres, with a robot.
    measure : float or None
        The viability measure at the gait's apex height (linear between the two grid
        heights around it).
    viable_fraction : float or None
        The kernel's share of the (height, touchdown angle) grid at the gait's energy.
    steps_to_recover : float or None
        Strides after a 1 % higher apex (same energy) until the apex is within 1e-6 of
        the gait's; ``math.inf`` where the gait is unstable, the runner fails or does
        not come back within ``RECOVER_LIMIT`` strides.
    recover_note : str
        Why ``steps_to_recover`` is infinite (empty when it is finite).
    gait : FixedPoint or None
        The gait itself.
    options : dict
        The settings that produced the record.
    """

    status: str
    reason: str
    touchdown_angle_deg: float | None = None
    apex_height: float | None = None
    apex_speed: float | None = None
    energy: float | None = None
    eigenvalue: float | None = None
    stable: bool | None = None
    strides: int = STRIDES
    max_step_down: float | None = None
    max_step_up: float | None = None
    step_down_bracket: tuple | None = None
    step_up_bracket: tuple | None = None
    step_down_failure: str | None = None
    step_up_failure: str | None = None
    step_down_at_limit: bool | None = None
    step_up_at_limit: bool | None = None
    max_step_down_m: float | None = None
    max_step_up_m: float | None = None
    measure: float | None = None
    viable_fraction: float | None = None
    steps_to_recover: float | None = None
    recover_note: str = ""
    gait: Any = field(default=None, repr=False)
    options: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every field but ``gait``; an infinite ``steps_to_recover`` is the
        string ``"inf"`` (JSON has no infinity, and null would read as "not computed").

        Returns
        -------
        dict
            The CLI's ``robustness --json`` keys.
        """
        out: dict[str, Any] = {}
        for name in self.__dataclass_fields__:
            if name == "gait":
                continue
            value = getattr(self, name)
            if isinstance(value, tuple):
                value = list(value)
            out[name] = value
        if self.steps_to_recover is not None:
            out["steps_to_recover"] = (int(self.steps_to_recover) if math.isfinite(self.steps_to_recover)
                                       else "inf")
        return out


def run_strides(p: np.ndarray, height: float, speed: float, angle: float, strides: int,
                out: np.ndarray | None = None) -> tuple[int, int, float, float]:
    """Strides of the apex map from one apex, each from the apex the one before reached.

    Parameters
    ----------
    p : numpy.ndarray
        The packed vector (``packed_for(..., losses=False)``).
    height, speed : float
        The first apex [l0], [sqrt(g l0)].
    angle : float
        Touchdown angle [rad], the same every stride.
    strides : int
        Strides to run at most.
    out : numpy.ndarray, optional
        A buffer of ``N_OUT`` floats.

    Returns
    -------
    tuple
        (strides completed, status code of the one that failed or ``OK``, last apex
        height, last apex speed).
    """
    out = np.empty(st.N_OUT) if out is None else out
    for k in range(strides):
        st.stride_kernel(p, height, speed, angle, out, _NO_TRAJECTORY, 0)
        code = int(out[st.O_STATUS])
        if code != st.OK:
            return k, code, height, speed
        height, speed = float(out[st.O_APEX_HEIGHT]), float(out[st.O_APEX_SPEED])
        if not (math.isfinite(height) and math.isfinite(speed)):
            return k, Status.NON_FINITE.code, height, speed
    return strides, st.OK, height, speed


def _largest_step(survives, limit: float, tolerance: float) -> tuple[float, float | None, int | None]:
    """The largest step in [0, limit] that ``survives`` (returns the failing code or
    None): grown by GROWTH from FIRST_STEP until it fails, then bisected between the last
    survived and the first failed step. Returns (survived, failed or None, code)."""
    low, high, high_code = 0.0, None, None
    step = min(FIRST_STEP, limit)
    while True:
        code = survives(step)
        if code is not None:
            high, high_code = step, code
            break
        low = step
        if step >= limit:
            return low, None, None
        step = min(GROWTH * step, limit)
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        code = survives(middle)
        if code is None:
            low = middle
        else:
            high, high_code = middle, code
    if low == 0.0:
        # the bisection never survived a step: the gait itself must last the strides, or
        # the bound is 0 with the gait's own failure (a strongly unstable gait)
        code = survives(0.0)
        if code is not None:
            return 0.0, 0.0, code
    return low, high, high_code


def largest_step(p: np.ndarray, height: float, speed: float, angle: float, strides: int, direction: str,
                 limit: float, tolerance: float) -> tuple[float, float | None, int | None]:
    """The largest step of the ground, met at the next touchdown, after which the runner
    completes ``strides`` strides of the apex map (``robustness``'s max_step_down / up).

    Parameters
    ----------
    p : numpy.ndarray
        The packed vector (``packed_for(..., losses=False)``).
    height, speed, angle : float
        The gait's apex [l0], [sqrt(g l0)] and touchdown angle [rad].
    strides : int
        Strides to complete.
    direction : {"down", "up"}
        A step down starts the runner at ``height + d`` above the new ground, up at ``height - d``.
    limit, tolerance : float
        The end of the search range and the bracket's width [l0].

    Returns
    -------
    tuple
        (survived step, failed step or None when ``limit`` is survived, the failed run's status code or None).
    """
    sign = 1.0 if direction == "down" else -1.0
    out = np.empty(st.N_OUT)

    def survives(step: float):
        done, code, _, _ = run_strides(p, height + sign * step, speed, angle, strides, out)
        return None if done == strides else code

    return _largest_step(survives, limit, tolerance)


def _steps_to_recover(p, gait, angle: float) -> tuple[float, str]:
    if not gait.stable:
        return math.inf, f"unstable gait (|eigenvalue| = {abs(gait.eigenvalue):.6g} >= 1)"
    height = gait.apex_height * (1.0 + DISTURBANCE)
    if height >= gait.energy:
        return math.inf, "a 1 % higher apex exceeds the gait's energy"
    speed = math.sqrt(2.0 * (gait.energy - height))
    out = np.empty(st.N_OUT)
    for k in range(1, RECOVER_LIMIT + 1):
        st.stride_kernel(p, height, speed, angle, out, _NO_TRAJECTORY, 0)
        code = int(out[st.O_STATUS])
        if code != st.OK:
            return math.inf, f"the disturbed runner fails at stride {k}: {Status.from_code(code).value}"
        height, speed = float(out[st.O_APEX_HEIGHT]), float(out[st.O_APEX_SPEED])
        if not math.isfinite(height):
            return math.inf, f"the disturbed runner's apex is not finite at stride {k}"
        if abs(height - gait.apex_height) <= RECOVERED:
            return float(k), ""
    return math.inf, f"not back within {RECOVERED:g} after {RECOVER_LIMIT:,} strides"


def viability_at(leg, energy: float, apex_height: float, ground, tolerances, heights=None, touchdown_angles=None,
                 parallel: bool = True) -> tuple[float, float]:
    """(measure at ``apex_height``, the kernel's share of the grid) of the viability
    kernel at ``energy`` (``segslip.viability``'s route): the measure linear between the
    two grid heights around ``apex_height``.

    Examples
    --------
    >>> import segslip
    >>> from segslip.stride_map import check_ground, check_tolerances
    >>> measure, share = viability_at(segslip.StraightLeg(20.0), 2.33, 1.05, check_ground(None),
    ...                               check_tolerances(None), 20, 17)
    >>> 0.0 <= measure <= 1.0 and 0.0 <= share <= 1.0
    True
    """
    from ._viability import kernel_on_grid

    grid, angles, _, _, _, viable, _ = kernel_on_grid(leg, energy, heights, touchdown_angles, ground, tolerances,
                                                      parallel)
    measure = float(np.interp(apex_height, grid, viable.sum(axis=1) / angles.size))
    return measure, float(viable.mean())


def gait_steps(leg, ground, tolerances, height: float, speed: float, touchdown_angle_deg: float,
               strides: int = STRIDES, step_tolerance: float = STEP_TOLERANCE,
               step_down_limit: float = STEP_DOWN_LIMIT) -> tuple[tuple, tuple]:
    """``largest_step`` down and up from one gait's apex (``robustness``'s route; the
    design sweeps' ``max_step_down`` and ``max_step_up``), the touchdown angle held.

    Returns
    -------
    tuple
        (down, up), each (survived step, failed step or None, failed run's code or None) [l0].

    Examples
    --------
    >>> import segslip
    >>> from segslip.stride_map import check_ground, check_tolerances
    >>> down, up = gait_steps(segslip.StraightLeg(20.0), check_ground(None), check_tolerances(None), 1.05, 1.6,
    ...                       27.0803)
    >>> down[0] > up[0] >= 0.0
    True
    """
    angle = math.radians(touchdown_angle_deg)
    p = packed_for(leg, ground, tolerances, losses=False)
    down = largest_step(p, height, speed, angle, strides, "down", step_down_limit, step_tolerance)
    up = largest_step(p, height, speed, angle, strides, "up", height - math.cos(angle), step_tolerance)
    return down, up


def robustness(leg, *, speed=None, height=None, touchdown_angle=None, energy=None, ground=None,
               strides: int = STRIDES, tolerances=None, robot=None, step_tolerance: float = STEP_TOLERANCE,
               step_down_limit: float = STEP_DOWN_LIMIT, viability: bool = True, viability_heights=None,
               viability_angles=None, root: str = "smallest", root_near: float | None = None,
               parallel: bool = True) -> Robustness:
    """How robust one gait is (docs/model.md "Robustness of one gait"; issue 24).

    The gait is ``fixed_point``'s for the same request. Then, with its touchdown angle
    held (open loop), on the lossless apex map (``stride(..., losses=False)``):

    * ``max_step_down`` / ``max_step_up``: the largest single change of the ground's
      height, met at the next touchdown, after which every one of ``strides`` strides
      completes with status ``ok``. A step down by d starts the runner at apex height
      h + d above the new ground with its speed (its energy above the new ground is
      d higher); a step up by u at h - u. Searched over [0, ``step_down_limit``] down and
      [0, h - cos(angle)] up (beyond, the extended foot is below the new ground at the
      apex): from 1e-3, times 4 until the runner fails, then bisected to ``step_tolerance``.
    * ``measure`` and ``viable_fraction``: ``segslip.viability`` at the gait's energy,
      the measure linear between the grid heights around the gait's height.
    * ``steps_to_recover``: strides from a 1 % higher apex at the same energy until the
      apex is within 1e-6 of the gait's; ``math.inf`` where the gait is unstable
      (|eigenvalue| >= 1), the runner fails, or it is not back in ``RECOVER_LIMIT``.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    speed, height, touchdown_angle, energy : float, optional
        The gait, as ``fixed_point`` takes it.
    ground : Ground, optional
        The compliant ground (default ``Ground()``); it does not act on the passive map.
    strides : int
        Strides the runner must complete after the step, in [1, 100000]. Default 50.
    tolerances : Tolerances, optional
        Error control of the compiled strides.
    robot : Robot, optional
        Adds the steps in metres (``max_step_down_m``, ``max_step_up_m``).
    step_tolerance : float
        The bisection's resolution [l0], in (0, 0.1]. Default 1e-4.
    step_down_limit : float
        The largest step down searched [l0], in (0, 100]. Default 5.
    viability : bool
        Compute ``measure`` and ``viable_fraction`` (one viability kernel, about 0.1-0.3 s).
    viability_heights, viability_angles : optional
        The kernel's grid, as ``segslip.viability``'s ``heights`` and ``touchdown_angles``.
    root, root_near
        Which gait, as ``fixed_point``.
    parallel : bool
        The viability kernel's rows on all cores (numba threads) or on one: the same
        numbers either way (one on one core in a process that forks workers later).

    Returns
    -------
    Robustness
        Status ``ok`` with the numbers, or the gait's failure status and its reason.

    Raises
    ------
    ValueError
        Naming the parameter and its valid range.

    Examples
    --------
    >>> import segslip
    >>> result = segslip.robustness(segslip.StraightLeg(20.0), speed=1.6, height=1.05, viability=False)
    >>> result.ok, result.max_step_down > 0.0
    (True, True)
    """
    check_leg(leg)
    ground = check_ground(ground)
    tolerances = check_tolerances(tolerances)
    strides = check.count("strides", strides, 1, MAX_STRIDES, "strides the runner must complete after the step")
    step_tolerance = check.in_range("step_tolerance", step_tolerance, 0.0, 0.1, high_open=False)
    step_down_limit = check.in_range("step_down_limit", step_down_limit, 0.0, 100.0, high_open=False)
    viability = check.boolean("viability", viability)
    if robot is not None:
        from ..model import Robot

        if not isinstance(robot, Robot):
            raise ValueError(f"robot must be a segslip.Robot, got {robot!r}")
    options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "tolerances": tolerances.to_dict(),
               "given": {k: v for k, v in (("speed", speed), ("height", height), ("touchdown_angle", touchdown_angle),
                                           ("energy", energy)) if v is not None},
               "map": "apex map (losses=False)", "step_tolerance": step_tolerance,
               "step_down_limit": step_down_limit, "first_step": FIRST_STEP, "growth": GROWTH, "disturbance": DISTURBANCE,
               "recovered": RECOVERED, "recover_limit": RECOVER_LIMIT, "viability": viability,
               "root": root}
    if robot is not None:
        options["robot"] = robot.si_record()
    gait = fixed_point(leg, speed=speed, height=height, touchdown_angle=touchdown_angle, energy=energy,
                       ground=ground, tolerances=tolerances, root=root, root_near=root_near)
    if not gait.ok:
        return Robustness(status=gait.status, reason=gait.reason, strides=strides, gait=gait, options=options)
    angle = math.radians(gait.touchdown_angle_deg)
    p = packed_for(leg, ground, tolerances, losses=False)
    h, v = gait.apex_height, gait.apex_speed
    down, up = gait_steps(leg, ground, tolerances, h, v, gait.touchdown_angle_deg, strides, step_tolerance,
                          step_down_limit)
    recover, note = _steps_to_recover(p, gait, angle)
    measure = fraction = None
    if viability:
        measure, fraction = viability_at(leg, gait.energy, h, ground, tolerances, viability_heights,
                                         viability_angles, parallel=check.boolean("parallel", parallel))
    name = (lambda code: None if code is None else Status.from_code(code).value)
    in_metres = (lambda x: None if robot is None else float(robot.to_si(x, "length")))
    return Robustness(
        status=Status.OK.value, reason="", touchdown_angle_deg=gait.touchdown_angle_deg, apex_height=h,
        apex_speed=v, energy=gait.energy, eigenvalue=gait.eigenvalue, stable=gait.stable, strides=strides,
        max_step_down=down[0], max_step_up=up[0], step_down_bracket=(down[0], down[1]),
        step_up_bracket=(up[0], up[1]), step_down_failure=name(down[2]), step_up_failure=name(up[2]),
        step_down_at_limit=down[1] is None, step_up_at_limit=up[1] is None, max_step_down_m=in_metres(down[0]),
        max_step_up_m=in_metres(up[0]), measure=measure, viable_fraction=fraction, steps_to_recover=recover,
        recover_note=note, gait=gait, options=options)
