"""The check of the passive approximation (docs/model.md "The check of the passive
premise"): e* of the passive gait against what the motors of the actuated gait
(``_actuated``) pay at the same apex, for each actuator: a view of ``actuated_gait``."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

from ..model import Ground, Status, leg_class
from ..model import options as settings
from ..model import validate as check
from ..stride_map import check_ground, check_leg
from ._actuated import ACTUATED_ATOL, ACTUATED_RTOL, ACTUATORS, INTEGRATORS, _actuated_parameters, actuated_gait
from ._actuated import _INTEGRATOR_NAMES, periodic_actuated_gait
from ._gait import _field, _gait_ok, find_fixed_point
from ._losses import cost_of


@dataclass(frozen=True)
class PassiveCheck:
    """The passive estimate e* against the actuated gait at the same apex (height,
    speed): ``actuated_cost`` = the actuator's positive work / stride length of the
    periodic actuated gait, ``relative_error`` = (e* - actuated_cost) / actuated_cost.

    Attributes
    ----------
    status, reason : str
        ``ok`` or why not.
    actuator : str
        The actuator of the actuated gait.
    passive_cost, actuated_cost, relative_error : float or None
        e* of the passive gait, positive actuator work / stride length, their relative
        difference.
    passive_touchdown_angle_deg, actuated_touchdown_angle_deg, magnitude, residual : float or None
        Both gaits' touchdown angles, the actuator's magnitude and the periodicity miss.
    actuated : dict or None
        The actuated gait (``ActuatedGait.to_dict``; with ``integrator="radau"``, the
        stride of the reference route).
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
    actuator: str
    passive_cost: float | None
    actuated_cost: float | None
    relative_error: float | None
    passive_touchdown_angle_deg: float | None
    actuated_touchdown_angle_deg: float | None
    magnitude: float | None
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


def passive_check(leg, speed: float = 1.6, height: float = 1.05, ground: Ground | None = None,
                  passive_gait=None, tolerance: float = 1e-8, integrator: str = "compiled",
                  actuator: str = settings.SETTINGS["actuator"].default,
                  thrust_time: float = settings.SETTINGS["thrust_time"].default) -> PassiveCheck:
    """Check the paper's premise (docs/model.md "The check of the passive premise"):
    compare e* evaluated on the passive fixed point with what the motors pay in the
    actuated gait (``actuated_gait``: damper and ground acting on the motion) at the
    same apex.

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
        ``compiled``: ``actuated_gait``; ``radau``: the reference route, scipy's hybrid
        Powell root on scipy Radau strides, from the same first guess; the two agree to
        ~1e-9 relative in the costs (tests/cost/test_passive_fast.py).
    actuator : {"hip_torque", "leg_thrust", "rest_length"}
        The actuator.
    thrust_time : float
        The ramp time of ``rest_length``.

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
    route = check.choice("integrator", integrator, INTEGRATORS)
    actuator = settings.check("actuator", actuator)
    inputs = {"speed": speed, "height": height}
    options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "actuator": actuator,
               "thrust_time": settings.check("thrust_time", thrust_time),
               "integrator": f"{_INTEGRATOR_NAMES[route]} rtol={ACTUATED_RTOL:g} atol={ACTUATED_ATOL:g}"}
    p = _actuated_parameters(leg, ground)  # validates the ground damper
    passive = passive_gait if passive_gait is not None else find_fixed_point(leg, speed, height, ground)
    if passive is None or not _gait_ok(passive):
        return PassiveCheck(Status.NO_FIXED_POINT.value, "no passive fixed point at this apex", actuator, None, None,
                            None, None, None, None, None, None, inputs, options)
    record = cost_of(passive)
    passive_angle = float(_field(passive, "touchdown_angle_deg"))
    if route == "compiled":
        gait = actuated_gait(leg, speed, height, actuator, ground, thrust_time=thrust_time, passive_gait=passive)
        if gait.ok and not gait.residual <= tolerance:
            return PassiveCheck(Status.NOT_CONVERGED.value, "the actuated lossy gait did not become periodic: its "
                                f"apex miss {gait.residual:.3g} is above the tolerance {tolerance:g}", actuator, record.cost_of_locomotion, None, None,
                                passive_angle, None, None, gait.residual, None, inputs, options)
        if not gait.ok:
            eigenvalue = getattr(passive, "eigenvalue", None)
            start = f"; searched from the passive gait at {passive_angle:.4g} deg" + (
                f" (eigenvalue {eigenvalue:.4g}, far from self-stable)"
                if eigenvalue is not None and abs(eigenvalue) > 2.0 else "")
            return PassiveCheck(gait.status, gait.reason + start, actuator, record.cost_of_locomotion, None, None,
                                passive_angle, None, None, gait.residual, None, inputs, options)
        return PassiveCheck(Status.OK.value, Status.OK.message, actuator, record.cost_of_locomotion,
                            gait.actuated_cost, gait.relative_error, passive_angle, gait.touchdown_angle_deg,
                            gait.magnitude, gait.residual, gait.to_dict(), inputs, options)
    # the reference route, from the same first guess as actuated_gait's
    chosen = ACTUATORS[actuator]
    guess = chosen.first_guess(float(record.total_loss), math.radians(passive_angle), passive, p)
    found = periodic_actuated_gait(leg, speed, height, ground, (passive_angle, guess), "radau", actuator,
                                   thrust_time)
    if found is None or found[3] > tolerance:
        return PassiveCheck(Status.NOT_CONVERGED.value, "the actuated lossy gait did not become periodic"
                            + ("" if found is None else f" (residual {found[3]:.3g})"), actuator,
                            record.cost_of_locomotion, None, None, passive_angle, None, None,
                            None if found is None else found[3], None, inputs, options)
    angle, magnitude, stride_result, miss = found
    actuated_cost = float(stride_result.positive_work / stride_result.stride_length)
    error = float((record.cost_of_locomotion - actuated_cost) / actuated_cost) if actuated_cost > 0 else None
    return PassiveCheck(Status.OK.value, Status.OK.message, actuator, record.cost_of_locomotion, actuated_cost, error,
                        passive_angle, angle, magnitude, miss, stride_result.to_dict(), inputs, options)


def passive_check_table(kind: str = "straight", stiffness: float = 20.0,
                        damping_ratios: Sequence[float] = (0.02, 0.05, 0.1, 0.2),
                        ground_stiffness_ratios: Sequence[float] = (20.0, 100.0, 1000.0),
                        ground_damping_ratio: float = 0.5, speed: float = 1.6, height: float = 1.05,
                        progress: Callable[[int, int, dict], None] | None = None, integrator: str = "compiled",
                        actuators: Sequence[str] = settings.ACTUATORS, **leg_options) -> list[dict]:
    """``passive_check`` over actuator x damping ratio x ground stiffness ratio: one row
    each with actuator, zeta, ground_stiffness_ratio, status, passive_cost,
    actuated_cost, relative_error.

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
        The route of the actuated gaits (``passive_check``).
    actuators : sequence of str
        The actuators (default: all of ``segslip.cost.ACTUATORS``).
    **leg_options
        Further keywords of the kind's class (``segslip.model.leg_class(kind)``).

    Returns
    -------
    list of dict
        One row per (actuator, zeta, ground stiffness ratio), with the status's
        ``reason``, and for the actuated gait its ``magnitude``, ``actuator_work`` (its
        positive work) per stride [m g l0], ``stride_time`` [sqrt(l0/g)] and
        ``mean_actuator_power`` (their ratio, [m g sqrt(g l0)]); None where there is no
        actuated gait.

    Examples
    --------
    >>> from segslip.cost import passive_check_table
    >>> rows = passive_check_table(damping_ratios=(0.1,), ground_stiffness_ratios=(100.0,))
    >>> [(row["actuator"], row["status"]) for row in rows]
    [('hip_torque', 'ok'), ('leg_thrust', 'ok'), ('rest_length', 'ok')]
    """
    actuators = [settings.check("actuator", name, "actuators") for name in actuators]
    total = len(actuators) * len(damping_ratios) * len(ground_stiffness_ratios)
    rows = []
    for actuator, zeta, ratio in ((a, z, g) for a in actuators for z in damping_ratios
                                  for g in ground_stiffness_ratios):
        leg = leg_class(kind)(stiffness=stiffness, damping_ratio=float(zeta), **leg_options)
        ground = Ground(stiffness_ratio=float(ratio), damping_ratio=ground_damping_ratio)
        result = passive_check(leg, speed, height, ground, integrator=integrator, actuator=actuator)
        stride = result.actuated or {}
        work = stride.get("positive_work")
        rows.append({"actuator": actuator, "zeta": float(zeta), "ground_stiffness_ratio": float(ratio), "status": result.status,
                     "reason": result.reason, "passive_cost": result.passive_cost,
                     "actuated_cost": result.actuated_cost, "relative_error": result.relative_error,
                     "touchdown_angle_shift_deg": None if result.actuated_touchdown_angle_deg is None
                     else result.actuated_touchdown_angle_deg - result.passive_touchdown_angle_deg,
                     "magnitude": result.magnitude,
                     "actuator_work": work, "stride_time": stride.get("stride_time"),
                     "mean_actuator_power": None if not stride.get("stride_time")
                     else work / stride["stride_time"]})
        if progress is not None:
            progress(len(rows), total, rows[-1])
    return rows
