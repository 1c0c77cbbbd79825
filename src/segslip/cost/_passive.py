"""The check of the passive approximation (docs/model.md "Losses"): e* of the passive
gait against the actuator work per distance of the lossy, actuated gait made periodic at
the same apex."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .._core import actuated as ac
from .._core import actuated_stance as ast
from .._core import legforce as core
from .._core import stance as st
from ..model import Ground, Status, StatusRecord, leg_class
from ..model import validate as check
from ..stride_map import check_apex, check_ground, check_leg
from ._gait import _field, _gait_ok, find_fixed_point
from ._losses import cost_of

# ------------------------------------------------ check of the passive approximation
ACTUATED_RTOL = 1e-10
ACTUATED_ATOL = 1e-12


@dataclass(frozen=True)
class ActuatedStride(StatusRecord):
    """One apex-to-apex stride of the lossy, actuated runner (``_core.actuated``).

    Energies per stride: ``actuator_work`` (injected), ``leg_loss`` (leg damper),
    ``ground_damping_loss``, ``ground_stored`` (rg lg^2/2 left at liftoff, lost) and
    ``leg_spring_at_liftoff`` (the massless leg's spring is not at rest when the
    contact force vanishes with a damper; lost in flight). ``energy_change`` is the
    apex energy gain; the balance ``energy_change = actuator_work - losses`` holds.

    Attributes
    ----------
    status, reason : str
        ``ok`` or the failure, and why.
    apex_height, apex_speed, stance_time, stride_time, stride_length : float or None
        The stride.
    actuator_work, leg_loss, ground_damping_loss, ground_stored, leg_spring_at_liftoff : float or None
        Energies per stride [m g l0].
    energy_change : float or None
        Apex energy gained.

    Examples
    --------
    >>> import segslip
    >>> result = segslip.cost.actuated_stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0, 0.1)
    >>> result.ok
    True
    """

    status: str
    reason: str
    apex_height: float | None = None
    apex_speed: float | None = None
    stance_time: float | None = None
    stride_time: float | None = None
    stride_length: float | None = None
    actuator_work: float | None = None
    leg_loss: float | None = None
    ground_damping_loss: float | None = None
    ground_stored: float | None = None
    leg_spring_at_liftoff: float | None = None
    energy_change: float | None = None


    @property
    def total_loss(self) -> float | None:
        """Returns
        -------
        float or None
            Sum of the four losses; None unless ok.
        """
        if not self.ok:
            return None
        return self.leg_loss + self.ground_damping_loss + self.ground_stored + self.leg_spring_at_liftoff

    def to_dict(self) -> dict:
        """Returns
        -------
        dict
            Every field and ``total_loss``.
        """
        out = {name: getattr(self, name) for name in self.__dataclass_fields__}
        out["total_loss"] = self.total_loss
        return out


def _actuated_parameters(leg, ground: Ground) -> np.ndarray:
    p = leg.packed(ground)
    if not p[core.P_GROUND_DAMPER] > 0.0:
        raise ValueError("ground damping_ratio must be > 0 for the actuated lossy gait (the massless junction "
                         f"needs a ground damper), got {ground.damping_ratio!r}")
    return p


#: Routes of the actuated stance: compiled DOP853 (the default), or scipy's Radau on the
#: compiled right-hand side (the reference the tests and benchmarks/bench_passive.py use).
INTEGRATORS = ("compiled", "radau")
_INTEGRATOR_NAMES = {"compiled": "compiled DOP853", "radau": "scipy Radau"}
_CORE_FAILURES = {ast.EV_HIP_GROUND: Status.HIP_HITS_GROUND, ast.EV_FOLD: Status.LEG_FOLDED,
                  ast.EV_OVEREXTEND: Status.LEG_OVEREXTENDED}


def _stance_compiled(p, gain, z):
    """(status or None at liftoff, stance time, end state): the compiled DOP853 route."""
    event, t_end = ast.actuated_stance(p, gain, z, st.MAX_STANCE_TIME, ACTUATED_RTOL, ACTUATED_ATOL)
    if event == ast.EV_LIFTOFF:
        return None, t_end, z
    if event == ast.NO_EVENT:
        return Status.NO_LIFTOFF, t_end, z
    if event == ast.STEP_UNDERFLOW:
        return Status.STEP_SIZE_UNDERFLOW, t_end, z
    return _CORE_FAILURES[event], t_end, z


def _stance_radau(p, gain, z):
    """(status or None at liftoff, stance time, end state): scipy Radau (the reference)."""
    from scipy.integrate import solve_ivp

    l_min, l_max = p[core.P_L_MIN], p[core.P_L_MAX]
    buffer = np.empty(ac.N_STATE)
    t0 = 0.0
    for phase in (0.0, 1.0):
        def rhs(t, state, phase=phase):
            ac.actuated_rhs(state, p, gain, phase, buffer)
            return buffer.copy()

        def liftoff(t, state, phase=phase):
            return ac.contact_force(state, p, gain, phase)

        def turn(t, state):
            return state[0] * state[2] + state[1] * state[3]

        def hip(t, state):
            return state[1]

        def fold(t, state):
            return ac.leg_length(state) - l_min

        def overextend(t, state):
            return ac.leg_length(state) - l_max

        events = [liftoff, hip, fold, overextend] + ([turn] if phase == 0.0 else [])
        for event, direction in zip(events, (-1, -1, -1, 1, 1)):
            event.terminal = True
            event.direction = direction
        solution = solve_ivp(rhs, (t0, t0 + st.MAX_STANCE_TIME), z, method="Radau", rtol=ACTUATED_RTOL,
                             atol=ACTUATED_ATOL, events=events)
        hits = [i for i in range(len(events)) if solution.t_events[i].size]
        if not hits:
            return (Status.NO_LIFTOFF if solution.status == 0 else Status.STEP_SIZE_UNDERFLOW), t0, z
        first = min(hits, key=lambda i: solution.t_events[i][0])
        t0 = float(solution.t_events[first][0])
        z = solution.y_events[first][0].copy()
        if first in (1, 2, 3):
            return (Status.HIP_HITS_GROUND, Status.LEG_FOLDED, Status.LEG_OVEREXTENDED)[first - 1], t0, z
        if first == 0:
            break  # liftoff (possibly before the turn when the gait barely compresses)
    return None, t0, z


def actuated_stride(leg, height: float, speed: float, touchdown_angle: float, actuator_gain: float,
                    ground: Ground | None = None, integrator: str = "compiled") -> ActuatedStride:
    """One stride with the leg damper and the ground in the dynamics and an actuator of
    gain ``actuator_gain`` (the spring force is scaled by 1 + gain during
    decompression), integrated at rtol 1e-10, atol 1e-12 on every state component.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    height, speed, touchdown_angle : float
        Apex height [l0], speed [sqrt(g l0)], touchdown angle [deg].
    actuator_gain : float
        u >= 0: the spring force is scaled by 1 + u in decompression.
    ground : Ground, optional
        The compliant ground (its damping ratio must be > 0).
    integrator : {"compiled", "radau"}
        ``compiled``: DOP853 with located events in compiled code
        (``segslip._core.actuated_stance``); ``radau``: scipy's Radau on the compiled
        right-hand side, the reference (far slower a stride; benchmarks/bench_passive.py
        prints the ratio).

    Returns
    -------
    ActuatedStride
        The stride and its energy balance (docs/model.md "Losses").

    Examples
    --------
    >>> import segslip
    >>> result = segslip.cost.actuated_stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0, 0.0)
    >>> result.energy_change < 0.0  # no actuation: the losses drain the apex energy
    True
    """
    check_leg(leg)
    ground = check_ground(ground)
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    gain = check.non_negative("actuator_gain", actuator_gain)
    stance = {"compiled": _stance_compiled, "radau": _stance_radau}[check.choice("integrator", integrator,
                                                                                  INTEGRATORS)]
    p = _actuated_parameters(leg, ground)
    angle = math.radians(angle_deg)
    drop = height - math.cos(angle)
    if not drop > 0.0:
        return ActuatedStride(Status.NO_TOUCHDOWN.value, Status.NO_TOUCHDOWN.message)
    fall_time = math.sqrt(2.0 * drop)
    foot_x = speed * fall_time + math.sin(angle)
    z = np.zeros(ac.N_STATE)
    z[:4] = (-math.sin(angle), math.cos(angle), speed, -fall_time)
    failure, t0, z = stance(p, gain, z)
    if failure is not None:
        if failure in (Status.NO_LIFTOFF, Status.STEP_SIZE_UNDERFLOW):
            return ActuatedStride(failure.value, failure.message)
        return ActuatedStride(failure.value, f"{failure.message} (at stance time {t0:.6g})")
    return _after_liftoff(p, z, t0, height, speed, fall_time, foot_x)


def _after_liftoff(p, z, stance_time, height, speed, fall_time, foot_x) -> ActuatedStride:
    """The rise to the apex and the energy balance from the liftoff state z."""
    x_lo, y_lo, xd_lo, yd_lo = z[:4]
    if not yd_lo > 0.0:
        return ActuatedStride(Status.LIFTOFF_DESCENDING.value, Status.LIFTOFF_DESCENDING.message)
    if not xd_lo > 0.0:
        return ActuatedStride(Status.BOUNCES_BACKWARD.value, Status.BOUNCES_BACKWARD.message)
    apex_height = y_lo + 0.5 * yd_lo**2
    stride_time = fall_time + stance_time + yd_lo
    stride_length = foot_x + x_lo + xd_lo * yd_lo
    lg = z[ac.S_LG]
    stored = 0.5 * p[core.P_GROUND_STIFFNESS] * lg * lg
    spring_left = ac.spring_energy(p, math.hypot(x_lo, y_lo) + lg)
    energy_change = (0.5 * xd_lo**2 + apex_height) - (0.5 * speed**2 + height)
    numbers = (apex_height, xd_lo, stance_time, stride_time, stride_length, z[ac.S_ACTUATOR_WORK],
               z[ac.S_LEG_LOSS], z[ac.S_GROUND_LOSS], stored, spring_left, energy_change)
    return ActuatedStride(Status.OK.value, Status.OK.message, *map(float, numbers))


@dataclass(frozen=True)
class PassiveCheck:
    """The passive estimate e* against the actuated lossy gait at the same apex
    (height, speed): ``actuated_cost`` = actuator work / stride length of the periodic
    actuated gait, ``relative_error`` = (e* - actuated_cost) / actuated_cost.

    Attributes
    ----------
    status, reason : str
        ``ok`` or why not.
    passive_cost, actuated_cost, relative_error : float or None
        e* of the passive gait, actuator work / stride length, their relative difference.
    passive_touchdown_angle_deg, actuated_touchdown_angle_deg, actuator_gain, residual : float or None
        Both gaits' touchdown angles, the gain and the periodicity miss.
    actuated : dict or None
        The actuated stride.
    inputs, options : dict
        The apex and the options.

    Examples
    --------
    >>> import segslip
    >>> check = segslip.cost.passive_check(segslip.StraightLeg(20.0))
    >>> check.status
    'ok'
    """

    status: str
    reason: str
    passive_cost: float | None
    actuated_cost: float | None
    relative_error: float | None
    passive_touchdown_angle_deg: float | None
    actuated_touchdown_angle_deg: float | None
    actuator_gain: float | None
    residual: float | None
    actuated: dict | None
    inputs: dict
    options: dict

    def to_dict(self) -> dict:
        """Returns
        -------
        dict
            Every field by name.
        """
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def _touchdown_angle_of(gait) -> float:
    try:
        return float(_field(gait, "touchdown_angle_deg"))
    except ValueError:
        return float(gait.inputs["touchdown_angle_deg"])


def periodic_actuated_gait(leg, speed: float, height: float, ground: Ground | None = None,
                           start: tuple[float, float] | None = None, integrator: str = "compiled"):
    """Touchdown angle [deg] and actuator gain making the actuated lossy stride
    periodic at apex (height, speed) (scipy.optimize.root, hybrid Powell).
    Returns (angle, gain, stride, residual) or None.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    speed, height : float
        The apex to return to.
    ground : Ground, optional
        The compliant ground.
    start : (float, float)
        First guess (touchdown angle [deg], gain).
    integrator : {"compiled", "radau"}
        The route of each stride (``actuated_stride``).

    Examples
    --------
    >>> import segslip
    >>> from segslip.cost import periodic_actuated_gait
    >>> angle, gain, stride, miss = periodic_actuated_gait(segslip.StraightLeg(20.0), 1.6, 1.05, None, (27.0, 0.05))
    >>> miss < 1e-8
    True
    """
    from scipy.optimize import root

    angle0, gain0 = start

    def residual(unknowns):
        if not 0.0 <= unknowns[0] < 90.0:  # the solver stepped off the touchdown angles a leg can have
            return np.array([1.0, 1.0])
        result = actuated_stride(leg, height, speed, unknowns[0], max(unknowns[1], 0.0), ground, integrator)
        if not result.ok:
            return np.array([1.0, 1.0])  # pushes the solver back toward completing strides
        return np.array([result.apex_height - height, result.apex_speed - speed])

    solution = root(residual, np.array([angle0, gain0]), method="hybr", options={"xtol": 1e-12})
    angle, gain = float(solution.x[0]), float(max(solution.x[1], 0.0))
    if not 0.0 <= angle < 90.0:
        return None
    final = actuated_stride(leg, height, speed, angle, gain, ground, integrator)
    if not final.ok:
        return None
    miss = float(math.hypot(final.apex_height - height, final.apex_speed - speed))
    return angle, gain, final, miss


def passive_check(leg, speed: float = 1.6, height: float = 1.05, ground: Ground | None = None,
                  passive_gait=None, tolerance: float = 1e-8, integrator: str = "compiled") -> PassiveCheck:
    """Check the paper's premise (docs/model.md "Losses"): compare e* evaluated on the
    passive fixed point with the actuator work per distance of the real lossy gait
    (damper and ground in the dynamics, ``actuated_stride``) made periodic at the same
    apex by its touchdown angle and actuator gain.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    speed, height : float
        The apex.
    ground : Ground, optional
        The compliant ground (damping ratio > 0).
    passive_gait : FixedPoint, optional
        The passive gait, if already solved.
    tolerance : float
        Largest accepted periodicity miss of the actuated gait.
    integrator : {"compiled", "radau"}
        The route of the actuated strides (``actuated_stride``); the two agree to ~1e-9
        relative in the costs (tests/cost/test_passive_fast.py).

    Returns
    -------
    PassiveCheck
        Both costs and their relative difference.

    Examples
    --------
    >>> import segslip
    >>> check = segslip.cost.passive_check(segslip.StraightLeg(20.0))
    >>> abs(check.relative_error) < 0.5
    True
    """
    check_leg(leg)
    ground = check_ground(ground)
    speed = check.positive("speed", speed)
    height = check.positive("height", height)
    inputs = {"speed": speed, "height": height}
    options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "actuator": "spring force x (1 + gain) in decompression",
               "integrator": f"{_INTEGRATOR_NAMES[check.choice('integrator', integrator, INTEGRATORS)]} "
                             f"rtol={ACTUATED_RTOL:g} atol={ACTUATED_ATOL:g}"}
    _actuated_parameters(leg, ground)  # validates the ground damper
    passive = passive_gait if passive_gait is not None else find_fixed_point(leg, speed, height, ground)
    if passive is None or not _gait_ok(passive):
        return PassiveCheck(Status.NO_FIXED_POINT.value, "no passive fixed point at this apex", None, None, None,
                            None, None, None, None, None, inputs, options)
    record = cost_of(passive)
    passive_angle = _touchdown_angle_of(passive)
    # first guess: the passive losses injected by the actuator over the decompression,
    # where it does u times the spring energy at deepest compression
    deepest = ac.spring_energy(leg._p, float(_field(passive, "min_leg_length")))
    gain0 = record.total_loss / deepest if deepest > 0 else 0.0
    found = periodic_actuated_gait(leg, speed, height, ground, (passive_angle, gain0), integrator)
    if found is None or found[3] > tolerance:
        status = Status.NOT_CONVERGED
        eigenvalue = getattr(passive, "eigenvalue", None)
        start = f"; searched from the passive gait at {passive_angle:.4g} deg" + (
            f" (eigenvalue {eigenvalue:.4g}, far from self-stable)"
            if eigenvalue is not None and abs(eigenvalue) > 2.0 else "")
        return PassiveCheck(status.value, "the actuated lossy gait did not become periodic"
                            + ("" if found is None else f" (residual {found[3]:.3g})") + start,
                            record.cost_of_locomotion, None, None, passive_angle, None, None,
                            None if found is None else found[3], None, inputs, options)
    angle, gain, stride_result, miss = found
    actuated_cost = float(stride_result.actuator_work / stride_result.stride_length)
    error = float((record.cost_of_locomotion - actuated_cost) / actuated_cost) if actuated_cost > 0 else None
    return PassiveCheck(Status.OK.value, Status.OK.message, record.cost_of_locomotion, actuated_cost, error,
                        passive_angle, angle, gain, miss, stride_result.to_dict(), inputs, options)


def passive_check_table(kind: str = "straight", stiffness: float = 20.0,
                        damping_ratios: Sequence[float] = (0.02, 0.05, 0.1, 0.2),
                        ground_stiffness_ratios: Sequence[float] = (20.0, 100.0, 1000.0),
                        ground_damping_ratio: float = 0.5, speed: float = 1.6, height: float = 1.05,
                        progress: Callable[[int, int, dict], None] | None = None, integrator: str = "compiled",
                        **leg_options) -> list[dict]:
    """``passive_check`` over damping ratio x ground stiffness ratio: one row each with
    zeta, ground_stiffness_ratio, status, passive_cost, actuated_cost, relative_error.

    Parameters
    ----------
    kind : str
        Leg kind (``segslip.model.LEGS``).
    stiffness : float
        Leg stiffness.
    damping_ratios, ground_stiffness_ratios : sequence of float
        The grid.
    ground_damping_ratio : float
        zeta_g of every ground.
    speed, height : float
        The apex.
    progress : callable, optional
        Called as ``progress(done, total, row)`` after each row (a progress display).
    integrator : {"compiled", "radau"}
        The route of the actuated strides (``actuated_stride``).
    **leg_options
        Further keywords of the kind's class (``segslip.model.leg_class(kind)``).

    Returns
    -------
    list of dict
        One row per (zeta, ground stiffness ratio), with the status's ``reason``, and
        for the actuated gait its ``actuator_work`` per stride [m g l0], ``stride_time``
        [sqrt(l0/g)] and ``mean_actuator_power`` (their ratio, [m g sqrt(g l0)]); None
        where there is no actuated gait.

    Examples
    --------
    >>> from segslip.cost import passive_check_table
    >>> rows = passive_check_table(damping_ratios=(0.1,), ground_stiffness_ratios=(100.0,))
    >>> rows[0]["status"]
    'ok'
    """
    rows = []
    for zeta in damping_ratios:
        for ratio in ground_stiffness_ratios:
            leg = leg_class(kind)(stiffness=stiffness, damping_ratio=float(zeta), **leg_options)
            ground = Ground(stiffness_ratio=float(ratio), damping_ratio=ground_damping_ratio)
            result = passive_check(leg, speed, height, ground, integrator=integrator)
            stride = result.actuated or {}
            rows.append({"zeta": float(zeta), "ground_stiffness_ratio": float(ratio), "status": result.status,
                         "reason": result.reason, "passive_cost": result.passive_cost,
                         "actuated_cost": result.actuated_cost, "relative_error": result.relative_error,
                         "touchdown_angle_shift_deg": None if result.actuated_touchdown_angle_deg is None
                         else result.actuated_touchdown_angle_deg - result.passive_touchdown_angle_deg,
                         "actuator_work": stride.get("actuator_work"), "stride_time": stride.get("stride_time"),
                         "mean_actuator_power": None if not stride.get("stride_time")
                         else stride["actuator_work"] / stride["stride_time"]})
            if progress is not None:
                progress(len(rows), len(damping_ratios) * len(ground_stiffness_ratios), rows[-1])
    return rows
