"""The actuated gait (docs/model.md "Actuated gait"): the lossy runner, its damper and
the ground acting on the motion, made periodic by an actuator, and what the motors pay.

``ACTUATORS`` is the table of actuators (one row each: the core's code, what its
magnitude is, its unit and bounds, the first guess from the passive losses);
``actuated_stride`` is one stride, ``actuated_gait`` the periodic gait (compiled Newton,
``segslip._core.actuated_gait``) and ``periodic_actuated_gait`` the same gait by scipy's
hybrid Powell root on Python strides, the reference route.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .._core import actuated as ac
from .._core import actuated_gait as ag
from .._core import legforce as core
from .._core import stance as st
from ..model import Ground, Status, StatusRecord
from ..model import options as settings
from ..model import validate as check
from ..stride_map import check_apex, check_ground, check_leg
from ..gaits import fixed_point
from ._gait import _field, _gait_ok
from ._losses import cost_of

ACTUATED_RTOL = 1e-10
ACTUATED_ATOL = 1e-12
#: Newton's target apex miss, and the largest miss accepted when it stalls short of it
#: (integration noise): the energy balance W+ - W- = losses then holds to ~1e-9 relative
APEX_TOLERANCE = 1e-11
ACCEPTED_MISS = 1e-9
MAX_ITERATIONS = 40
GAIT_OK = "the lossy, actuated runner returns to the same apex"


@dataclass(frozen=True)
class Actuator:
    """One actuator of the actuated gait.

    Attributes
    ----------
    name : str
        The ``actuator`` setting's value.
    code : int
        The compiled core's code (``segslip._core.actuated``).
    magnitude : str
        What its one magnitude per gait is.
    short : str
        Its short name.
    unit, quantity : str
        Its dimensionless unit and the ``Robot.unit`` quantity of it ("" for a pure number).
    output, output_unit, output_quantity : str
        What ``peak_actuator`` measures (a torque or a force), its unit and quantity.
    bounds : (float, float)
        The magnitudes searched; a gait needing one outside is ``no_actuated_gait``.
    first_guess : callable
        (passive losses per stride, passive touchdown angle [rad], passive gait, the leg's
        packed parameters) -> magnitude.
    """

    name: str
    code: int
    magnitude: str
    short: str
    unit: str
    quantity: str
    output: str
    output_unit: str
    output_quantity: str
    bounds: tuple[float, float]
    first_guess: Callable[[float, float, Any], float]


def _spring_energy_guess(loss, angle, passive, p):
    # u times the spring energy at the deepest compression is the work of the thrust
    deepest = ac.spring_energy(p, float(_field(passive, "min_leg_length")))
    return loss / deepest if deepest > 0 else 0.0


#: the actuators, in the order of ``segslip.model.options.ACTUATORS``
ACTUATORS: dict[str, Actuator] = {a.name: a for a in (
    Actuator("hip_torque", ac.HIP_TORQUE, "hip torque tau* = tau / (m g l0)", "the hip torque tau*", "m g l0", "torque",
             "hip torque", "m g l0", "torque", (-1.0, 1.0),
             # tau* over the leg's sweep (about twice the touchdown angle) does the work
             lambda loss, angle, passive, p: loss / max(2.0 * abs(angle), 1e-3)),
    Actuator("leg_thrust", ac.LEG_THRUST, "gain u: the leg force is (1 + u) F_s in decompression", "the gain u", "", "",
             "thrust force u F_s", "m g", "force", (0.0, 5.0), _spring_energy_guess),
    Actuator("rest_length", ac.REST_LENGTH, "stroke delta of the spring's rest point", "the stroke delta", "l0", "length",
             "series actuator force", "m g", "force", (-0.3, 0.3),
             # the stroke times the peak leg force does the work
             lambda loss, angle, passive, p: loss / max(float(_field(passive, "peak_force")), 1e-6)),
)}
assert tuple(ACTUATORS) == settings.ACTUATORS


def _actuator(actuator: str, typed: str = "actuator") -> Actuator:
    return ACTUATORS[settings.check("actuator", actuator, typed)]


def _actuated_parameters(leg, ground: Ground) -> np.ndarray:
    p = leg.packed(ground)
    if not p[core.P_GROUND_DAMPER] > 0.0:
        raise ValueError("ground damping_ratio must be > 0 for the actuated lossy gait (the massless junction "
                         f"needs a ground damper), got {ground.damping_ratio!r}")
    return p


def _drive(actuator: Actuator, magnitude: float, thrust_time: float, samples: int = ac.PEAK_SAMPLES) -> np.ndarray:
    a = np.zeros(ac.N_ACTUATOR)
    a[ac.A_KIND] = actuator.code
    a[ac.A_MAGNITUDE] = magnitude
    a[ac.A_THRUST_TIME] = thrust_time
    a[ac.A_SAMPLES] = samples
    return a


# ------------------------------------------------------------------ one stride
@dataclass(frozen=True)
class ActuatedStride(StatusRecord):
    """One apex-to-apex stride of the lossy, actuated runner (``_core.actuated``).

    Energies per stride: ``positive_work`` and ``negative_work`` of the actuator (each
    >= 0; ``actuator_work`` is their difference), ``leg_loss`` (leg damper),
    ``ground_damping_loss``, ``ground_stored`` (rg lg^2/2 left at liftoff, lost) and
    ``leg_spring_at_liftoff`` (the massless leg's spring is not at rest when the
    vertical ground reaction vanishes; lost in flight). ``energy_change`` is the apex
    energy gain; the balance ``energy_change = actuator_work - total_loss`` holds.

    Attributes
    ----------
    status, reason : str
        ``ok`` or the failure, and why.
    apex_height, apex_speed, stance_time, stride_time, stride_length : float or None
        The stride.
    actuator_work, positive_work, negative_work : float or None
        The actuator's net, positive and negative work [m g l0].
    leg_loss, ground_damping_loss, ground_stored, leg_spring_at_liftoff : float or None
        The losses [m g l0].
    energy_change : float or None
        Apex energy gained.
    peak_actuator, peak_actuator_power : float or None
        The actuator's largest torque [m g l0] or force [m g], and power [m g sqrt(g l0)].
    leg_sweep_deg : float or None
        The leg angle swept in stance.
    peak_knee_speed : float or None
        The largest knee angular speed [rad / sqrt(l0/g)] (0 on a straight leg).

    Examples
    --------
    >>> import segslip
    >>> result = segslip.cost.actuated_stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0, 0.1,
    ...                                       actuator="leg_thrust")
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
    positive_work: float | None = None
    negative_work: float | None = None
    peak_actuator: float | None = None
    peak_actuator_power: float | None = None
    leg_sweep_deg: float | None = None
    peak_knee_speed: float | None = None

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


#: Routes of the actuated stance: compiled DOP853 (the default), or scipy's Radau on the
#: compiled right-hand side (the reference the tests and benchmarks/bench_passive.py use).
INTEGRATORS = ("compiled", "radau")
_INTEGRATOR_NAMES = {"compiled": "compiled DOP853", "radau": "scipy Radau"}
_FAILURES = {ag.HIP_HITS_GROUND: Status.HIP_HITS_GROUND, ag.LEG_FOLDED: Status.LEG_FOLDED,
             ag.LEG_OVEREXTENDED: Status.LEG_OVEREXTENDED, ag.NO_LIFTOFF: Status.NO_LIFTOFF,
             ag.STEP_SIZE_UNDERFLOW: Status.STEP_SIZE_UNDERFLOW, ag.NO_TOUCHDOWN: Status.NO_TOUCHDOWN,
             ag.LIFTOFF_DESCENDING: Status.LIFTOFF_DESCENDING, ag.BOUNCES_BACKWARD: Status.BOUNCES_BACKWARD}


def _stride_record(out: np.ndarray, height: float, speed: float) -> ActuatedStride:
    net = out[ag.R_POSITIVE_WORK] - out[ag.R_NEGATIVE_WORK]
    energy_change = (0.5 * out[ag.R_SPEED] ** 2 + out[ag.R_HEIGHT]) - (0.5 * speed**2 + height)
    return ActuatedStride(
        Status.OK.value, Status.OK.message, float(out[ag.R_HEIGHT]), float(out[ag.R_SPEED]),
        float(out[ag.R_STANCE_TIME]), float(out[ag.R_STRIDE_TIME]), float(out[ag.R_STRIDE_LENGTH]), float(net),
        float(out[ag.R_LEG_LOSS]), float(out[ag.R_GROUND_LOSS]), float(out[ag.R_GROUND_STORED]),
        float(out[ag.R_SPRING_LEFT]), float(energy_change), float(out[ag.R_POSITIVE_WORK]),
        float(out[ag.R_NEGATIVE_WORK]), float(out[ag.R_PEAK_OUTPUT]), float(out[ag.R_PEAK_POWER]),
        float(math.degrees(out[ag.R_SWEEP])), float(out[ag.R_PEAK_KNEE_SPEED]))


def _failed(code: int, stance_time: float | None = None) -> ActuatedStride:
    status = _FAILURES[code]
    where = "" if stance_time is None else f" (at stance time {stance_time:.6g})"
    return ActuatedStride(status.value, status.message + where)


_IN_STANCE = (ag.HIP_HITS_GROUND, ag.LEG_FOLDED, ag.LEG_OVEREXTENDED)


def _stance_radau(p, a, z):
    """(status or None at liftoff, stance time, end state, peaks, the phase it ended in):
    scipy Radau (the reference), one phase for the whole decompression."""
    from scipy.integrate import solve_ivp

    l_min, l_max = p[core.P_L_MIN], p[core.P_L_MAX]
    buffer = np.empty(ac.N_STATE)
    t0 = 0.0
    peaks = np.zeros(3)
    for phase in (0.0, 1.0):
        z = z.copy()
        z[ac.S_CLOCK] = 0.0

        def rhs(t, state, phase=phase):
            ac.actuated_rhs(state, p, a, phase, buffer)
            return buffer.copy()

        def liftoff(t, state, phase=phase):
            return ac.liftoff_value(state, p, a, phase)

        def turn(t, state):
            return state[0] * state[2] + state[1] * state[3]

        def hip(t, state):
            return state[1]

        def fold(t, state, phase=phase):
            return ac.spring_length(state, a, phase) - l_min

        def overextend(t, state, phase=phase):
            return ac.spring_length(state, a, phase) - l_max

        events = [liftoff, hip, fold, overextend] + ([turn] if phase == 0.0 else [])
        for event, direction in zip(events, (-1, -1, -1, 1, 1)):
            event.terminal = True
            event.direction = direction
        solution = solve_ivp(rhs, (t0, t0 + st.MAX_STANCE_TIME), z, method="Radau", rtol=ACTUATED_RTOL,
                             atol=ACTUATED_ATOL, events=events, dense_output=True)
        hits = [i for i in range(len(events)) if solution.t_events[i].size]
        if not hits:
            return (Status.NO_LIFTOFF if solution.status == 0 else Status.STEP_SIZE_UNDERFLOW), t0, z, peaks, phase
        first = min(hits, key=lambda i: solution.t_events[i][0])
        t_end = float(solution.t_events[first][0])
        for t in np.linspace(t0, t_end, 2001):  # the peaks on a fine grid of the dense output
            output, power, knee_speed = ac.peaks_at(solution.sol(t), p, a, phase)
            peaks[0] = max(peaks[0], abs(output))
            peaks[1] = max(peaks[1], power)
            peaks[2] = max(peaks[2], abs(knee_speed))
        t0 = t_end
        z = solution.y_events[first][0].copy()
        if first in (1, 2, 3):
            return (Status.HIP_HITS_GROUND, Status.LEG_FOLDED, Status.LEG_OVEREXTENDED)[first - 1], t0, z, peaks, phase
        if first == 0:
            break  # liftoff (possibly before the turn when the gait barely compresses)
    return None, t0, z, peaks, phase


def _radau_stride(p, a, height, speed, angle) -> ActuatedStride:
    drop = height - math.cos(angle)
    if not drop > 0.0:
        return _failed(ag.NO_TOUCHDOWN)
    fall_time = math.sqrt(2.0 * drop)
    foot_x = speed * fall_time + math.sin(angle)
    z = np.zeros(ac.N_STATE)
    z[:4] = (-math.sin(angle), math.cos(angle), speed, -fall_time)
    failure, t0, z, peaks, phase = _stance_radau(p, a, z)
    if failure is not None:
        where = f" (at stance time {t0:.6g})" if failure.code in _IN_STANCE else ""
        return ActuatedStride(failure.value, failure.message + where)
    x_lo, y_lo, xd_lo, yd_lo = z[:4]
    if not yd_lo > 0.0:
        return _failed(ag.LIFTOFF_DESCENDING)
    if not xd_lo > 0.0:
        return _failed(ag.BOUNCES_BACKWARD)
    out = np.zeros(ag.N_R)
    out[ag.R_HEIGHT] = y_lo + 0.5 * yd_lo**2
    out[ag.R_SPEED] = xd_lo
    out[ag.R_STANCE_TIME] = t0
    out[ag.R_STRIDE_TIME] = fall_time + t0 + yd_lo
    out[ag.R_STRIDE_LENGTH] = foot_x + x_lo + xd_lo * yd_lo
    out[ag.R_POSITIVE_WORK] = z[ac.S_POSITIVE_WORK]
    out[ag.R_NEGATIVE_WORK] = z[ac.S_NEGATIVE_WORK]
    out[ag.R_LEG_LOSS] = z[ac.S_LEG_LOSS]
    out[ag.R_GROUND_LOSS] = z[ac.S_GROUND_LOSS]
    out[ag.R_GROUND_STORED] = 0.5 * p[core.P_GROUND_STIFFNESS] * z[ac.S_LG] ** 2
    out[ag.R_SPRING_LEFT] = ac.spring_energy(p, ac.spring_length(z, a, phase))
    out[ag.R_PEAK_OUTPUT], out[ag.R_PEAK_POWER], out[ag.R_PEAK_KNEE_SPEED] = peaks
    out[ag.R_SWEEP] = math.atan2(x_lo, y_lo) + angle
    return _stride_record(out, height, speed)


def actuated_stride(leg, height: float, speed: float, touchdown_angle: float, magnitude: float,
                    ground: Ground | None = None, integrator: str = "compiled",
                    actuator: str = settings.SETTINGS["actuator"].default,
                    thrust_time: float = settings.SETTINGS["thrust_time"].default) -> ActuatedStride:
    """One stride with the leg damper and the ground in the dynamics and an actuator of
    the given magnitude, integrated at rtol 1e-10, atol 1e-12 on every state component.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    height, speed, touchdown_angle : float
        Apex height [l0], speed [sqrt(g l0)], touchdown angle [deg].
    magnitude : float
        The actuator's magnitude (``ACTUATORS[actuator].magnitude``).
    ground : Ground, optional
        The compliant ground (its damping ratio must be > 0).
    integrator : {"compiled", "radau"}
        ``compiled``: DOP853 with located events in compiled code; ``radau``: scipy's
        Radau on the compiled right-hand side, the reference (peaks on 2,001 points of its
        dense output per phase).
    actuator : {"hip_torque", "leg_thrust", "rest_length"}
        The actuator (docs/model.md "Actuated gait").
    thrust_time : float
        The ramp time of ``rest_length`` [sqrt(l0/g)].

    Returns
    -------
    ActuatedStride
        The stride and its energy balance.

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
    chosen = _actuator(actuator)
    magnitude = check.real("magnitude", magnitude)
    low, high = chosen.bounds
    if not low <= magnitude <= high:
        raise ValueError(f"magnitude of {chosen.name} must be in [{low:g}, {high:g}], got {magnitude!r}")
    thrust_time = settings.check("thrust_time", thrust_time)
    route = check.choice("integrator", integrator, INTEGRATORS)
    p = _actuated_parameters(leg, ground)
    a = _drive(chosen, magnitude, thrust_time)
    angle = math.radians(angle_deg)
    if route == "radau":
        return _radau_stride(p, a, height, speed, angle)
    out = np.zeros(ag.N_R)
    code = ag.stride(p, a, height, speed, angle, ACTUATED_RTOL, ACTUATED_ATOL, st.MAX_STANCE_TIME, out)
    if code != ag.OK:
        return _failed(code, out[ag.R_STANCE_TIME] if code in _IN_STANCE else None)
    return _stride_record(out, height, speed)


# ------------------------------------------------------------------ the periodic gait
@dataclass(frozen=True)
class ActuatedGait(StatusRecord):
    """The periodic actuated gait at an apex (docs/model.md "Actuated gait").

    Attributes
    ----------
    status, reason : str
        ``ok``, or ``no_fixed_point`` (no passive gait to start from),
        ``no_actuated_gait`` (the magnitude needed is outside the actuator's bounds),
        ``not_converged``, or the failure of the last stride.
    actuator : str
        The actuator.
    magnitude : float or None
        Its magnitude (``ACTUATORS[actuator].magnitude``, unit ``magnitude_unit``).
    touchdown_angle_deg : float or None
        The solved touchdown angle.
    positive_work, negative_work, total_loss : float or None
        Per stride [m g l0]: at the periodic gait positive - negative = total_loss.
    leg_loss, ground_damping_loss, ground_stored, leg_spring_at_liftoff : float or None
        Each loss [m g l0].
    actuated_cost, actuated_cost_regen : float or None
        positive work / stride length, and (positive - eta negative) / stride length.
    peak_actuator, peak_actuator_power : float or None
        The largest actuator torque [m g l0] or force [m g] and power [m g sqrt(g l0)].
    peak_knee_speed : float or None
        The largest knee angular speed [rad / sqrt(l0/g)] (0 on a straight leg): what
        a knee motor or gearbox must turn at.
    eigenvalues : tuple of complex or None
        Of the 2-D return map (h, v) -> (h', v') at fixed touchdown angle and magnitude.
    spectral_radius : float or None
        The largest |eigenvalue|.
    stable : bool or None
        spectral_radius < 1.
    stance_time, stride_time, stride_length : float or None
        The stride.
    residual : float or None
        The apex miss sqrt((h'-h)^2 + (v'-v)^2).
    iterations : int
        Newton iterations.
    passive_cost, passive_touchdown_angle_deg : float or None
        e* and the touchdown angle of the passive gait at the same apex.
    relative_error : float or None
        (e* - actuated_cost) / actuated_cost: how far the passive estimate is off.
    inputs, options : dict
        The request and every setting that produced it.
    si : dict or None
        SI companions with a robot.

    Examples
    --------
    >>> import segslip
    >>> gait = segslip.actuated_gait(segslip.StraightLeg(20.0), speed=1.6, height=1.05)
    >>> gait.ok, abs(gait.positive_work - gait.negative_work - gait.total_loss) < 1e-9
    (True, True)
    """

    status: str
    reason: str
    actuator: str
    magnitude: float | None = None
    magnitude_unit: str = ""
    touchdown_angle_deg: float | None = None
    positive_work: float | None = None
    negative_work: float | None = None
    total_loss: float | None = None
    leg_loss: float | None = None
    ground_damping_loss: float | None = None
    ground_stored: float | None = None
    leg_spring_at_liftoff: float | None = None
    actuated_cost: float | None = None
    actuated_cost_regen: float | None = None
    peak_actuator: float | None = None
    peak_actuator_power: float | None = None
    peak_knee_speed: float | None = None
    eigenvalues: tuple | None = None
    spectral_radius: float | None = None
    stable: bool | None = None
    stance_time: float | None = None
    stride_time: float | None = None
    stride_length: float | None = None
    residual: float | None = None
    iterations: int = 0
    passive_cost: float | None = None
    passive_touchdown_angle_deg: float | None = None
    relative_error: float | None = None
    inputs: dict | None = None
    options: dict | None = None
    si: dict | None = None

    def to_dict(self) -> dict:
        """Returns
        -------
        dict
            Every field by name; eigenvalues as [real, imaginary] pairs (JSON has no
            complex numbers).
        """
        out = {name: getattr(self, name) for name in self.__dataclass_fields__}
        if self.eigenvalues is not None:
            out["eigenvalues"] = [[float(e.real), float(e.imag)] for e in self.eigenvalues]
        return out


def _si(robot, gait: dict, actuator: Actuator) -> dict:
    unit = robot.unit
    out = {}
    if actuator.quantity:
        out["magnitude_" + {"torque": "nm", "length": "m"}[actuator.quantity]] = gait["magnitude"] * unit(
            actuator.quantity)
    out["peak_actuator_" + {"torque": "nm", "force": "n"}[actuator.output_quantity]] = (
        gait["peak_actuator"] * unit(actuator.output_quantity))
    out["peak_actuator_power_w"] = gait["peak_actuator_power"] * unit("power")
    out["peak_knee_speed_rad_per_s"] = gait["peak_knee_speed"] / unit("time")
    for name in ("positive_work", "negative_work", "total_loss", "leg_loss", "ground_damping_loss", "ground_stored",
                 "leg_spring_at_liftoff"):
        out[name + "_j"] = gait[name] * unit("energy")
    out["mean_positive_power_w"] = gait["positive_work"] / gait["stride_time"] * unit("power")
    out["stance_time_s"] = gait["stance_time"] * unit("time")
    out["stride_time_s"] = gait["stride_time"] * unit("time")
    out["stride_length_m"] = gait["stride_length"] * unit("length")
    return out


def actuated_gait(leg, speed: float = settings.SETTINGS["speed"].default,
                  height: float = settings.SETTINGS["height"].default,
                  actuator: str = settings.SETTINGS["actuator"].default, ground: Ground | None = None,
                  regeneration_efficiency: float = settings.SETTINGS["regeneration_efficiency"].default,
                  thrust_time: float = settings.SETTINGS["thrust_time"].default, robot=None,
                  start: tuple[float, float] | None = None, passive_gait=None) -> ActuatedGait:
    """The periodic actuated gait at apex (height, speed): the touchdown angle and the
    actuator's magnitude solved together so that the lossy runner, its damper and the
    ground acting on the motion, returns to the same apex (docs/model.md "Actuated gait").

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg (its damper acts on the motion).
    speed, height : float
        The apex [sqrt(g l0)], [l0].
    actuator : {"hip_torque", "leg_thrust", "rest_length"}
        The actuator (``segslip.cost.ACTUATORS``).
    ground : Ground, optional
        The compliant ground, acting on the motion (its damping ratio must be > 0).
    regeneration_efficiency : float
        eta in [0, 1] of ``actuated_cost_regen``.
    thrust_time : float
        The ramp time of ``rest_length`` [sqrt(l0/g)].
    robot : Robot, optional
        Adds the SI companions (``si``).
    start : (float, float), optional
        First guess (touchdown angle [deg], magnitude); default: from the passive gait.
    passive_gait : FixedPoint, optional
        The passive gait at this apex, if already solved.

    Returns
    -------
    ActuatedGait

    Examples
    --------
    >>> import segslip
    >>> gait = segslip.actuated_gait(segslip.StraightLeg(20.0, damping_ratio=0.1), actuator="leg_thrust")
    >>> gait.status, gait.stable
    ('ok', True)
    """
    check_leg(leg)
    ground = check_ground(ground)
    speed = settings.check("speed", speed)
    height = settings.check("height", height)
    chosen = _actuator(actuator)
    eta = settings.check("regeneration_efficiency", regeneration_efficiency)
    thrust_time = settings.check("thrust_time", thrust_time)
    p = _actuated_parameters(leg, ground)
    inputs = {"speed": speed, "height": height}
    options = {"leg": leg.to_dict(), "ground": ground.to_dict(), "actuator": chosen.name,
               "regeneration_efficiency": eta, "thrust_time": thrust_time,
               "integrator": f"compiled DOP853 rtol={ACTUATED_RTOL:g} atol={ACTUATED_ATOL:g}",
               "solver": f"Newton (forward differences, Broyden updates), apex miss <= {APEX_TOLERANCE:g}"}
    if robot is not None:
        options["robot"] = robot.si_record()
    passive = passive_gait if passive_gait is not None else fixed_point(leg, speed=speed, height=height,
                                                                        ground=ground)
    passive_cost = passive_angle = None
    if passive is not None and _gait_ok(passive):
        passive_cost = float(cost_of(passive).cost_of_locomotion)
    # the passive motion starts the search even when its losses are not physical
    # (losses_exceed_energy): the actuated gait may then still fail, by name
    stride = getattr(passive, "stride", passive)
    if getattr(stride, "leg_loss", None) is not None:
        passive_angle = float(_field(passive, "touchdown_angle_deg"))
    if start is None:
        if passive_angle is None:
            return ActuatedGait(Status.NO_FIXED_POINT.value, "no passive gait at this apex to start the actuated "
                                "gait's search from: give start=(touchdown angle, magnitude)", chosen.name,
                                inputs=inputs, options=options)
        loss = float(stride.leg_loss + stride.ground_damping_loss + stride.ground_stored)
        angle0 = math.radians(passive_angle)
        u0 = chosen.first_guess(loss, angle0, passive, p)
    else:
        angle0, u0 = math.radians(check.real("start angle", start[0])), check.real("start magnitude", start[1])
    common = {"actuator": chosen.name, "magnitude_unit": chosen.unit, "inputs": inputs, "options": options,
              "passive_cost": passive_cost, "passive_touchdown_angle_deg": passive_angle}
    status, reason, gait = solve_actuated(p, chosen, height, speed, angle0, u0, eta, thrust_time)
    common["iterations"] = gait.pop("iterations")
    if status != Status.OK:
        return ActuatedGait(status.value, reason, **common)
    error = None
    if passive_cost is not None and gait["actuated_cost"] > 0.0:
        error = (passive_cost - gait["actuated_cost"]) / gait["actuated_cost"]
    return ActuatedGait(Status.OK.value, reason, **{**common, **gait}, relative_error=error,
                        si=None if robot is None else _si(robot, gait, chosen))


def solve_actuated(p: np.ndarray, chosen: Actuator, height: float, speed: float, angle0: float, u0: float,
                   eta: float, thrust_time: float) -> tuple[Status, str, dict]:
    """The periodic actuated gait from a first guess, on packed parameters (the core of
    ``actuated_gait``, and of the sweeps' actuated outputs).

    Parameters
    ----------
    p : numpy.ndarray
        The leg and ground, packed (``leg.packed(ground)``; a ground damper > 0).
    chosen : Actuator
        The actuator.
    height, speed : float
        The apex.
    angle0, u0 : float
        First guess: touchdown angle [rad] and magnitude (clamped to the bounds).
    eta, thrust_time : float
        ``regeneration_efficiency`` and ``thrust_time``, already checked.

    Returns
    -------
    (Status, str, dict)
        The status, its reason, and the gait's numbers (``ActuatedGait``'s fields;
        only ``iterations`` unless ok).
    """
    low, high = chosen.bounds
    u0 = min(max(float(u0), low), high)
    a = _drive(chosen, 0.0, thrust_time, samples=0)  # no peaks while Newton iterates
    out = np.zeros(ag.N_R)
    code, angle, u, miss, iterations, pushed = ag.periodic_gait(
        p, a, height, speed, angle0, u0, low, high, APEX_TOLERANCE, MAX_ITERATIONS, ACTUATED_RTOL,
        ACTUATED_ATOL, st.MAX_STANCE_TIME, out)
    numbers: dict[str, Any] = {"iterations": int(iterations)}
    if code == ag.NOT_CONVERGED and miss <= ACCEPTED_MISS:
        code = ag.OK
    if code != ag.OK:
        if code == ag.NO_ACTUATED_GAIT:
            reason = (f"{Status.NO_ACTUATED_GAIT.message}: the search pushed {chosen.short} to its bounds "
                      f"[{low:g}, {high:g}] {chosen.unit}".rstrip() + f" (apex miss {miss:.3g}); the losses are "
                      "too large for this actuator at this apex, or it cannot inject energy here")
            return Status.NO_ACTUATED_GAIT, reason, numbers
        if code == ag.NOT_CONVERGED:
            return Status.NOT_CONVERGED, ("the actuated lossy gait did not become periodic: Newton stalled at apex "
                                          f"miss {miss:.3g} after {iterations} iterations"), numbers
        status = _FAILURES[code]
        return status, (f"{status.message} (at the first guess: touchdown angle {math.degrees(angle0):.4g} deg, "
                        f"magnitude {u0:.4g})"), numbers
    a[ac.A_MAGNITUDE] = u
    a[ac.A_SAMPLES] = ac.PEAK_SAMPLES  # the reported stride, its peaks sampled inside every step
    ag.stride(p, a, height, speed, angle, ACTUATED_RTOL, ACTUATED_ATOL, st.MAX_STANCE_TIME, out)
    record = _stride_record(out, height, speed).to_dict()
    a[ac.A_SAMPLES] = 0
    jac = np.zeros((2, 2))
    map_code = ag.return_map_jacobian(p, a, height, speed, angle, ACTUATED_RTOL, ACTUATED_ATOL, st.MAX_STANCE_TIME,
                                      jac)
    eigenvalues = radius = stable = None
    if map_code == ag.OK:
        values = np.linalg.eigvals(jac)
        eigenvalues = tuple(complex(v) for v in sorted(values, key=lambda v: (-abs(v), v.imag)))
        radius = float(max(abs(values)))
        stable = bool(radius < 1.0)
    length = record["stride_length"]
    numbers.update({
        "magnitude": float(u), "touchdown_angle_deg": float(math.degrees(angle)),
        "positive_work": record["positive_work"], "negative_work": record["negative_work"],
        "total_loss": record["total_loss"], "leg_loss": record["leg_loss"],
        "ground_damping_loss": record["ground_damping_loss"], "ground_stored": record["ground_stored"],
        "leg_spring_at_liftoff": record["leg_spring_at_liftoff"],
        "actuated_cost": record["positive_work"] / length,
        "actuated_cost_regen": (record["positive_work"] - eta * record["negative_work"]) / length,
        "peak_actuator": record["peak_actuator"], "peak_actuator_power": record["peak_actuator_power"],
        "peak_knee_speed": record["peak_knee_speed"], "eigenvalues": eigenvalues, "spectral_radius": radius, "stable": stable,
        "stance_time": record["stance_time"], "stride_time": record["stride_time"], "stride_length": length,
        "residual": float(miss)})
    if not all(math.isfinite(numbers[k]) for k in ("actuated_cost", "total_loss", "peak_actuator")):
        return Status.NON_FINITE, Status.NON_FINITE.message, {"iterations": int(iterations)}
    reason = GAIT_OK if stable is not None else (
        GAIT_OK + "; the return map's eigenvalues are unknown: a stride 1e-4 off the apex failed")
    return Status.OK, reason, numbers


def periodic_actuated_gait(leg, speed: float, height: float, ground: Ground | None = None,
                           start: tuple[float, float] | None = None, integrator: str = "compiled",
                           actuator: str = settings.SETTINGS["actuator"].default,
                           thrust_time: float = settings.SETTINGS["thrust_time"].default):
    """The periodic actuated gait by the reference route: scipy.optimize.root (hybrid
    Powell, xtol 1e-12) on ``actuated_stride``. Returns (angle [deg], magnitude, stride,
    apex miss) or None.

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    speed, height : float
        The apex to return to.
    ground : Ground, optional
        The compliant ground.
    start : (float, float)
        First guess (touchdown angle [deg], magnitude).
    integrator : {"compiled", "radau"}
        The route of each stride (``actuated_stride``).
    actuator : str
        The actuator.
    thrust_time : float
        The ramp time of ``rest_length``.

    Examples
    --------
    >>> import segslip
    >>> from segslip.cost import periodic_actuated_gait
    >>> angle, u, stride, miss = periodic_actuated_gait(segslip.StraightLeg(20.0), 1.6, 1.05, None, (27.0, 0.05),
    ...                                                 actuator="leg_thrust")
    >>> miss < 1e-8
    True
    """
    from scipy.optimize import root

    chosen = _actuator(actuator)
    low, high = chosen.bounds

    def residual(unknowns):
        if not -90.0 < unknowns[0] < 90.0:  # the solver stepped off the touchdown angles a leg can have
            return np.array([1.0, 1.0])
        magnitude = min(max(float(unknowns[1]), low), high)
        result = actuated_stride(leg, height, speed, unknowns[0], magnitude, ground, integrator, chosen.name,
                                 thrust_time)
        if not result.ok:
            return np.array([1.0, 1.0])  # pushes the solver back toward completing strides
        return np.array([result.apex_height - height, result.apex_speed - speed])

    solution = root(residual, np.array(start, dtype=float), method="hybr", options={"xtol": 1e-12})
    angle, magnitude = float(solution.x[0]), min(max(float(solution.x[1]), low), high)
    if not -90.0 < angle < 90.0:
        return None
    final = actuated_stride(leg, height, speed, angle, magnitude, ground, integrator, chosen.name, thrust_time)
    if not final.ok:
        return None
    miss = float(math.hypot(final.apex_height - height, final.apex_speed - speed))
    return angle, magnitude, final, miss
