"""One stride from apex to apex: the public call over the compiled core.

``stride(leg, height, speed, touchdown_angle)`` (docs/model.md "Bodies and phases",
"Losses") returns a ``StrideResult`` whose field names are the JSON keys of the CLI.
A numerical failure is a status with a reason, never an exception and never a NaN
reported as a number.
"""

from __future__ import annotations

import dataclasses
import math
import operator
import sys
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..model import validate as check
from .._core import legforce as core
from .._core import stance as st
from ..model import Ground, StraightLeg, leg_types
from ..model import Status
from ._reference import stride_reference

BACKENDS = ("compiled", "scipy")
_DENSE_SAMPLES_PER_STEP = 20  # ~18 steps per stance: samples ~2e-3 apart in time
_FLIGHT_SAMPLES = 25
_REFERENCE_TOLERANCES = {"rtol": 1e-12, "atol": 1e-12, "loss_atol": 1e-16}  # _scipy_backend's


#: the loosest tolerance allowed for each (see ``Tolerances``: where the losses stay accurate)
TOLERANCE_LIMITS = {"rtol": 1e-3, "atol": 1e-3, "loss_rtol": 1e-6, "loss_atol": 1e-10}


@dataclass(frozen=True)
class Tolerances:
    """Error control of the compiled integrator.

    ``rtol``/``atol`` govern the hip state (and so the apex map; a stride with its
    losses holds the hip at a tenth of them); ``loss_rtol`` and ``loss_atol`` the leg
    damper and mobility integrals. The ground is advanced exactly over each step
    (docs/model.md "Numerics") and sets no step size.

    The allowed ranges keep the losses accurate. Measured against a converged
    reference (rtol 1e-13, loss_rtol 1e-13, loss_atol 1e-16) on straight and knee
    legs at three gaits, the ground loss is within 3.4e-6 relative up to
    ``loss_rtol = 1e-6`` and within 1.0e-6 up to ``loss_atol = 1e-10``; looser, it
    degrades fast (6e-4 at loss_rtol 1e-4, 1.4e-2 at loss_atol 1e-6, and negative
    ground losses were seen at 1e-3). The hip tolerances matter only where the losses
    are off (the apex map alone): there the energy drift per stride is 4e-7 at
    rtol = atol = 1e-6 and 1e-2 at 1e-3, which the fixed-point solver's full-accuracy
    Newton step then removes.

    Attributes
    ----------
    rtol, atol : float
        Relative and absolute tolerance of the hip state, in (0, 1e-3].
    loss_rtol : float
        Relative tolerance of the loss integrals and the ground state, in (0, 1e-6].
    loss_atol : float
        Their absolute tolerance, in (0, 1e-10].

    Examples
    --------
    >>> Tolerances().rtol
    1e-11
    """

    rtol: float = 1e-11
    atol: float = 1e-12
    loss_rtol: float = 1e-9
    loss_atol: float = 1e-13

    def __post_init__(self) -> None:
        for name, loosest in TOLERANCE_LIMITS.items():
            check.in_range(name, getattr(self, name), 0.0, loosest, high_open=False)

    def to_dict(self) -> dict:
        """Returns
        -------
        dict
            The four tolerances by name.
        """
        return {"rtol": self.rtol, "atol": self.atol, "loss_rtol": self.loss_rtol, "loss_atol": self.loss_atol}


DEFAULT_TOLERANCES = Tolerances()


def check_leg(leg: object) -> None:
    """Refuse anything but a leg of ``segslip.model``.

    Parameters
    ----------
    leg : object
        What was given as ``leg``.

    Raises
    ------
    ValueError
        Naming the parameter and the valid types.

    Examples
    --------
    >>> check_leg("straight")
    Traceback (most recent call last):
        ...
    ValueError: leg must be a StraightLeg, LinearKneeLeg or RotationalKneeLeg, got 'straight'

    Returns
    -------
    None
    """
    types = leg_types()
    if not isinstance(leg, types):
        names = [cls.__name__ for cls in types]
        raise ValueError(f"leg must be a {', '.join(names[:-1])} or {names[-1]}, got {leg!r}")


def check_tolerances(tolerances: object) -> "Tolerances":
    """The tolerances to use: ``DEFAULT_TOLERANCES`` for None, a ``Tolerances`` as given,
    anything else refused by name.

    Examples
    --------
    >>> check_tolerances("x")
    Traceback (most recent call last):
        ...
    ValueError: tolerances must be a segslip.Tolerances or None, got 'x'
    """
    if tolerances is None:
        return DEFAULT_TOLERANCES
    if not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances or None, got {tolerances!r}")
    return tolerances


_DEFAULT_GROUND: list = []  # Ground() built once (it is frozen): None costs nothing per call


def check_ground(ground: object) -> Ground:
    """The ground to use: ``Ground()`` for None (docs/model.md "Ground" defaults).

    Parameters
    ----------
    ground : Ground or None
        What was given as ``ground``.

    Returns
    -------
    Ground
        The ground (one shared default instance for None; grounds are immutable).

    Examples
    --------
    >>> check_ground(None).stiffness_ratio
    100.0
    """
    if ground is None:
        if not _DEFAULT_GROUND:
            _DEFAULT_GROUND.append(Ground())
        return _DEFAULT_GROUND[0]
    if not isinstance(ground, Ground):
        raise ValueError(f"ground must be a segslip.Ground or None, got {ground!r}")
    return ground


# numpy's float64 is a float: an element of an array of apexes (a set: one hash per look-up, whatever the type)
_PLAIN = frozenset((float, int, np.float64))
_FLOATS = frozenset((float, np.float64))
# the largest finite float: an int beyond it (10**400) compares below inf but has no float
_LARGEST = sys.float_info.max


def check_apex(height: object, speed: object, touchdown_angle: object) -> tuple[float, float, float]:
    """Validated apex state (docs/model.md "Bodies and phases").

    Parameters
    ----------
    height : float
        Apex height [l0], > 0.
    speed : float
        Apex forward speed [sqrt(g l0)], >= 0.
    touchdown_angle : float
        Leg angle from the vertical at touchdown [deg], in [0, 90).

    Returns
    -------
    tuple of float
        (height, speed, touchdown angle [deg]).

    Examples
    --------
    >>> check_apex(1.05, 1.6, 25)
    (1.05, 1.6, 25.0)
    """
    # plain in-range numbers skip the general checks (a single call's overhead): floats
    # (numpy's float64 among them) converted first and compared as Python floats (a numpy
    # scalar's comparison costs several times a float's), other plain numbers compared as
    # given (an int beyond float's range has no float); the rest, or out of range, through
    # the general checks, whose messages show what the user typed
    if type(height) in _FLOATS and type(speed) in _FLOATS and type(touchdown_angle) in _FLOATS:
        apex = float(height), float(speed), float(touchdown_angle)
        if 0.0 < apex[0] <= _LARGEST and 0.0 <= apex[1] <= _LARGEST and 0.0 <= apex[2] < 90.0:
            return apex
    elif (type(height) in _PLAIN and type(speed) in _PLAIN and type(touchdown_angle) in _PLAIN
            and 0.0 < height <= _LARGEST and 0.0 <= speed <= _LARGEST and 0.0 <= touchdown_angle < 90.0):
        return float(height), float(speed), float(touchdown_angle)
    return (
        check.positive("height", height),
        check.non_negative("speed", speed),
        check.in_range("touchdown_angle", touchdown_angle, 0.0, 90.0, low_open=False),
    )


def core_parameters(leg, ground: Ground, tolerances: Tolerances, sensitivity: bool = False,
                    losses: bool = True) -> np.ndarray:
    """The packed vector the compiled stride reads (``losses=False``: the apex map only,
    about three quarters of the steps and a third of the time; fixed-point iterations use it).

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    ground : Ground
        The ground (its constants depend on the leg's touchdown stiffness).
    tolerances : Tolerances
        Error control.
    sensitivity : bool
        Integrate the variational equations (the Jacobian).
    losses : bool
        Integrate the loss integrals.

    Returns
    -------
    numpy.ndarray
        A new vector of ``segslip._core.legforce.N_PARAMS`` floats.

    Examples
    --------
    >>> import segslip
    >>> p = core_parameters(segslip.StraightLeg(20.0), segslip.Ground(), DEFAULT_TOLERANCES)
    >>> p.ndim
    1
    """
    p = leg.packed(ground)
    p[core.P_LOSSES] = 1.0 if losses else 0.0
    p[core.P_RTOL] = tolerances.rtol
    p[core.P_ATOL] = tolerances.atol
    p[core.P_RTOL_LOSS] = tolerances.loss_rtol
    p[core.P_ATOL_LOSS] = tolerances.loss_atol
    p[core.P_SENSITIVITY] = 1.0 if sensitivity else 0.0
    return p


# the keys a stride reports on every surface (CLI table and JSON, fixed points' to_dict)
STRIDE_KEYS = ("status", "reason", "apex_height", "apex_speed", "stance_time", "stride_time", "stride_length",
               "mean_speed", "peak_force", "min_knee_angle_deg", "leg_loss", "ground_loss",
               "cost_of_locomotion", "losses_exceed_energy")

@dataclass(frozen=True)
class StrideResult:
    """Everything one stride reports. Numbers are None when the stride failed before
    they were defined; ``status`` names the failure and ``reason`` explains it.

    Attributes
    ----------
    status, reason : str
        ``ok`` or the failure (``segslip.Status``), and why.
    apex_height, apex_speed : float or None
        The next apex [l0], [sqrt(g l0)].
    stance_time, stride_time, fall_time, rise_time : float or None
        Phase durations [sqrt(l0/g)].
    stride_length, mean_speed : float or None
        [l0], [sqrt(g l0)].
    peak_force, min_knee_angle_deg, min_leg_length : float or None
        Stance extremes [m g], [deg], [l0].
    stance_mobility_integral : float or None
        Integral of l1 l2 |sin phi| over stance (knee legs; eq. 18).
    leg_loss, ground_loss, ground_damping_loss, ground_stored, ground_work : float or None
        Energies per stride [m g l0] (eqs. 13-15).
    cost_of_locomotion : float or None
        e* (eq. 17).
    touchdown, liftoff : dict or None
        Hip state (x, y, xd, yd) at the events.
    steps : int
        Accepted integrator steps.
    inputs, options : dict
        The apex given and the options.
    jacobian : list or None
        d(next height, next speed)/d(height, speed, angle [rad], stiffness), 2 x 4.
    trajectory : dict or None
        Samples of the stride, on request.

    Examples
    --------
    >>> import segslip
    >>> segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0).ok
    True
    """

    status: str
    reason: str
    apex_height: float | None
    apex_speed: float | None
    stance_time: float | None
    stride_time: float | None
    stride_length: float | None
    mean_speed: float | None
    peak_force: float | None
    min_knee_angle_deg: float | None
    min_leg_length: float | None
    stance_mobility_integral: float | None
    leg_loss: float | None
    ground_loss: float | None
    ground_damping_loss: float | None
    ground_stored: float | None
    ground_work: float | None
    cost_of_locomotion: float | None
    fall_time: float | None
    rise_time: float | None
    touchdown: dict | None
    liftoff: dict | None
    steps: int
    inputs: dict
    options: dict
    jacobian: list | None = None
    trajectory: dict | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        """Returns
        -------
        bool
            True when the stride completed.
        """
        return self.status == Status.OK.value

    @property
    def losses_exceed_energy(self) -> bool | None:
        """True when the stride's losses exceed the gait's whole mechanical energy
        E = speed^2/2 + height at the apex given (docs/model.md "Losses and cost of
        locomotion"): the losses are evaluated on the passive trajectory, and a gait
        that would lose more than it has is far outside the passive premise, whatever
        the status says. None when the losses were not computed.

        Returns
        -------
        bool or None
        """
        if self.leg_loss is None or self.ground_loss is None:
            return None
        energy = 0.5 * self.inputs["speed"] ** 2 + self.inputs["height"]
        return bool(self.leg_loss + self.ground_loss > energy)

    def to_dict(self, trajectory: bool = False) -> dict[str, Any]:
        """The result as JSON-ready data (the trajectory only on request).

        Parameters
        ----------
        trajectory : bool
            Include the samples.

        Returns
        -------
        dict
            Every field by name (lists for the samples).
        """
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "trajectory"}
        out["losses_exceed_energy"] = self.losses_exceed_energy
        if trajectory and self.trajectory is not None:
            out["trajectory"] = {k: np.asarray(v).tolist() for k, v in self.trajectory.items()}
        return out


def public_jacobian(out: np.ndarray, leg) -> list | None:
    """d(next height, next speed)/d(height, speed, angle [rad], stiffness) from the core's
    output (which differentiates by ln(stiffness)); None when it was not computed.

    Parameters
    ----------
    out : numpy.ndarray
        The core's output vector.
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg (its stiffness converts the last column).

    Returns
    -------
    list or None
        2 x 4 nested list.

    Examples
    --------
    >>> import numpy as np, segslip
    >>> public_jacobian(np.full(44, np.nan), segslip.StraightLeg(20.0)) is None
    True
    """
    matrix = out[st.O_JACOBIAN:st.O_JACOBIAN + 8].reshape(2, 4).copy()
    if not np.all(np.isfinite(matrix)):
        return None
    matrix[:, 3] /= leg.stiffness
    return matrix.tolist()


def _reason(status: Status, values: list, inputs: dict) -> str:
    if status is Status.OK:
        return status.message
    if status is Status.NO_TOUCHDOWN:
        return f"{status.message} (apex {inputs['height']:g} <= cos({inputs['touchdown_angle_deg']:g} deg))"
    return f"{status.message} (at stance time {values[st.O_EVENT_TIME]:.6g})"


def result_from_core(out: np.ndarray, leg, ground: Ground, inputs: dict, options: dict,
                     trajectory: dict | None = None) -> StrideResult:
    """Turn the core's output vector into a StrideResult (shared by both backends).

    Numbers undefined for the stride's status are None; e* = (Em* + Eg*) / stride length
    (paper eq. 17), Eg* counting the stored ground energy when ``ground.storage`` is
    ``lost`` (eq. 15, docs/model.md "Losses and cost of locomotion").

    Parameters
    ----------
    out : numpy.ndarray
        The core's output vector (``segslip._core.stance.N_OUT`` slots).
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg that ran.
    ground : Ground
        The ground that ran.
    inputs : dict
        ``height``, ``speed``, ``touchdown_angle_deg`` of the stride.
    options : dict
        Recorded as ``options`` (its ``jacobian`` key asks for the Jacobian).
    trajectory : dict, optional
        Samples to attach.

    Returns
    -------
    StrideResult
        The record.

    Examples
    --------
    >>> import numpy as np
    >>> import segslip
    >>> out = np.full(44, np.nan); out[0] = 1; out[25] = 0  # status 1 (no touchdown), 0 steps
    >>> inputs = {"height": 0.5, "speed": 1.0, "touchdown_angle_deg": 20.0}
    >>> result_from_core(out, segslip.StraightLeg(), segslip.Ground(), inputs, {}).status
    'no_touchdown'
    """
    values = out.tolist()
    code = int(values[st.O_STATUS])
    # every field at once, without the frozen __init__'s per-field object.__setattr__ (a
    # fifth of a single stride() call); the record stays immutable afterwards
    result = object.__new__(StrideResult)
    if code == st.OK:
        completed = _completed_fields(values, leg, ground, inputs, options, trajectory)
        if completed is not None:
            object.__setattr__(result, "__dict__", completed)  # the record itself, not a copy of it
            if options.get("jacobian"):
                completed["jacobian"] = public_jacobian(out, leg)
            _mark_unphysical(completed)
            return result
        code = Status.NON_FINITE.code  # a number overflowed: the general path reports none
    fields = result.__dict__
    status = _STATUS_BY_CODE[code]
    fall_time = values[st.O_FALL_TIME]
    touchdown = values[st.O_TOUCHDOWN:st.O_TOUCHDOWN + 4]
    liftoff = values[st.O_LIFTOFF:st.O_LIFTOFF + 4]
    fields["status"] = _STATUS_NAME[code]
    fields["reason"] = _STATUS_MESSAGE[code] if code in _OWN_REASON else _reason(status, values, inputs)
    fields["fall_time"] = fall_time if fall_time - fall_time == 0.0 else None
    fields["touchdown"] = (dict(zip(_STATE_KEYS, touchdown)) if sum(touchdown) - sum(touchdown) == 0.0
                           else None)  # a sum is NaN when any term is NaN or inf
    fields["liftoff"] = dict(zip(_STATE_KEYS, liftoff)) if sum(liftoff) - sum(liftoff) == 0.0 else None
    fields["steps"] = int(values[st.O_STEPS])
    fields["inputs"] = inputs
    fields["options"] = options
    fields["trajectory"] = trajectory
    fields["jacobian"] = None
    fields.update(_NO_NUMBERS)
    return result


def _mark_unphysical(fields: dict) -> None:
    """A completed stride whose losses exceed the gait's energy (``StrideResult.
    losses_exceed_energy``) is not ok: its status says so, its numbers stay (they show by
    how much)."""
    inputs = fields["inputs"]
    energy = 0.5 * inputs["speed"] ** 2 + inputs["height"]
    losses = fields["leg_loss"] + fields["ground_loss"]
    if losses > energy:
        fields["status"] = Status.LOSSES_EXCEED_ENERGY.value
        fields["reason"] = (f"{Status.LOSSES_EXCEED_ENERGY.message} (leg loss {fields['leg_loss']:.6g} + ground loss "
                            f"{fields['ground_loss']:.6g} > E = {energy:.6g})")


def _completed_fields(values: list, leg, ground: Ground, inputs: dict, options: dict,
                      trajectory: dict | None) -> dict | None:
    """The fast path of ``result_from_core`` for a completed stride whose numbers are all
    finite (the usual case): every field of the record (the Jacobian None), as one dict
    display with constant keys, the cheapest way CPython builds it; None sends the caller
    to the general path, which maps NaN to None."""
    (apex_height, apex_speed, fall_time, stance_time, rise_time, stride_time, stride_length, mean_speed,
     peak_force, min_length, knee, leg_loss, damping, stored, work, x, y, xd, yd, x_lo, y_lo, xd_lo,
     yd_lo) = values[_APEX_TO_LIFTOFF]  # the slots are contiguous (asserted below)
    mobility = values[_MOBILITY_SLOT]
    total = (apex_height + apex_speed + fall_time + stance_time + rise_time + stride_time + stride_length
             + mean_speed + peak_force + min_length + leg_loss + damping + stored + work + mobility)
    if not total - total == 0.0:  # a sum is NaN when any term is NaN or inf (the knee angle is
        return None  # NaN on a straight leg, so it is left out)
    ground_loss = damping + stored if ground.storage == "lost" else damping
    return {
        "status": _OK_NAME, "reason": _OK_MESSAGE, "apex_height": apex_height, "apex_speed": apex_speed,
        "stance_time": stance_time, "stride_time": stride_time, "stride_length": stride_length,
        "mean_speed": mean_speed, "peak_force": peak_force,
        "min_knee_angle_deg": math.degrees(knee) if knee == knee else None, "min_leg_length": min_length,
        "stance_mobility_integral": mobility if leg.segmented else None,
        "leg_loss": leg_loss, "ground_loss": ground_loss, "ground_damping_loss": damping,
        "ground_stored": stored, "ground_work": work, "cost_of_locomotion": (leg_loss + ground_loss) / stride_length,
        "fall_time": fall_time, "rise_time": rise_time,
        "touchdown": {"x": x, "y": y, "xd": xd, "yd": yd}, "liftoff": {"x": x_lo, "y": y_lo, "xd": xd_lo, "yd": yd_lo},
        "steps": int(values[_STEPS_SLOT]), "inputs": inputs, "options": options, "jacobian": None,
        "trajectory": trajectory,
    }


# the order of the slots _completed_fields unpacks in one go (module constants: no lookups per call)
_APEX_TO_LIFTOFF = slice(st.O_APEX_HEIGHT, st.O_LIFTOFF + 4)
_MOBILITY_SLOT = st.O_MOBILITY_INTEGRAL
_STEPS_SLOT = st.O_STEPS
assert (st.O_APEX_HEIGHT, st.O_APEX_SPEED, st.O_FALL_TIME, st.O_STANCE_TIME, st.O_RISE_TIME, st.O_STRIDE_TIME,
        st.O_STRIDE_LENGTH, st.O_MEAN_SPEED, st.O_PEAK_FORCE, st.O_MIN_LENGTH, st.O_MIN_KNEE_ANGLE, st.O_LEG_LOSS,
        st.O_GROUND_DAMPING_LOSS, st.O_GROUND_STORED, st.O_GROUND_WORK, st.O_TOUCHDOWN,
        st.O_LIFTOFF) == (*range(1, 17), 20)


# StrideResult fields read from one core slot each when the stride completed
_SLOT_FIELD_PAIRS = (
    ("apex_height", st.O_APEX_HEIGHT), ("apex_speed", st.O_APEX_SPEED), ("stance_time", st.O_STANCE_TIME),
    ("stride_time", st.O_STRIDE_TIME), ("stride_length", st.O_STRIDE_LENGTH), ("mean_speed", st.O_MEAN_SPEED),
    ("peak_force", st.O_PEAK_FORCE), ("min_knee_angle_deg", st.O_MIN_KNEE_ANGLE),
    ("min_leg_length", st.O_MIN_LENGTH), ("stance_mobility_integral", st.O_MOBILITY_INTEGRAL),
    ("leg_loss", st.O_LEG_LOSS), ("ground_damping_loss", st.O_GROUND_DAMPING_LOSS),
    ("ground_stored", st.O_GROUND_STORED), ("ground_work", st.O_GROUND_WORK), ("rise_time", st.O_RISE_TIME),
)
_SLOT_FIELDS = tuple(name for name, _ in _SLOT_FIELD_PAIRS)
_SLOTS = tuple(slot for _, slot in _SLOT_FIELD_PAIRS)
_STATE_KEYS = ("x", "y", "xd", "yd")
_SLOT_VALUES = operator.itemgetter(*_SLOTS)
_NO_NUMBERS = dict.fromkeys(_SLOT_FIELDS + ("ground_loss", "cost_of_locomotion"))


def _trajectory(leg, out: np.ndarray, rows: np.ndarray, height: float, speed: float,
                touchdown_angle: float) -> dict:
    """Samples of the whole stride for plots: falling flight, stance, rising flight."""
    p = leg._p
    fall_time = out[st.O_FALL_TIME]
    foot_x = out[st.O_FOOT_X]
    t_fall = np.linspace(0.0, fall_time, _FLIGHT_SAMPLES, endpoint=False)
    pieces_t = [t_fall]
    pieces_x = [speed * t_fall]
    pieces_y = [height - 0.5 * t_fall**2]
    pieces_l = [np.ones_like(t_fall)]
    pieces_ground = [np.zeros_like(t_fall)]
    stance = np.vstack([np.array([[0.0, -math.sin(touchdown_angle), math.cos(touchdown_angle),
                                   speed, -fall_time, 0.0]]), rows])
    pieces_t.append(fall_time + stance[:, 0])
    pieces_x.append(foot_x + stance[:, 1])
    pieces_y.append(stance[:, 2])
    pieces_l.append(np.hypot(stance[:, 1], stance[:, 2]))
    pieces_ground.append(stance[:, 5])
    if out[st.O_STATUS] == st.OK:
        rise = out[st.O_RISE_TIME]
        t_rise = np.linspace(0.0, rise, _FLIGHT_SAMPLES)[1:]
        x_lo, y_lo, xd_lo, yd_lo = out[st.O_LIFTOFF:st.O_LIFTOFF + 4]
        pieces_t.append(fall_time + out[st.O_STANCE_TIME] + t_rise)
        pieces_x.append(x_lo + xd_lo * t_rise)
        pieces_y.append(y_lo + yd_lo * t_rise - 0.5 * t_rise**2)
        pieces_l.append(np.ones_like(t_rise))
        pieces_ground.append(np.zeros_like(t_rise))
    length = np.concatenate(pieces_l)
    in_stance = np.zeros(length.size, dtype=bool)
    in_stance[t_fall.size:t_fall.size + stance.shape[0]] = True
    force = np.where(in_stance, np.array([core.leg_force(p, float(l)) for l in length]), 0.0)
    torque = np.where(in_stance, np.array([core.knee_torque(p, float(l)) for l in length]), 0.0)
    result = {
        "t": np.concatenate(pieces_t),
        "x": np.concatenate(pieces_x),
        "y": np.concatenate(pieces_y),
        "leg_length": np.minimum(length, 1.0),
        "stance": in_stance,
        "leg_force": force,
        "knee_torque": torque,
        "ground_deflection": np.concatenate(pieces_ground),
        "foot_x": np.full(length.size, foot_x),
    }
    if leg.segment_lengths is not None:
        result["knee_angle_deg"] = np.degrees([core.knee_angle(p, float(l)) for l in result["leg_length"]])
    return result


class ApexMap(NamedTuple):
    """The apex-to-apex map alone: what ``stride(..., losses=False)`` returns.

    The same stride as ``StrideResult`` reports, integrated without the loss integrals
    (about a third of the time; docs/model.md "Return map and fixed points", "Numerics"): the next apex
    and the status, nothing else.

    Attributes
    ----------
    status : str
        ``ok`` or the failure (``segslip.Status``).
    reason : str
        The status in words.
    apex_height, apex_speed : float or None
        The next apex [l0], [sqrt(g l0)]; None unless ok.
    steps : int
        Accepted integrator steps.
    jacobian : list or None
        With ``jacobian=True``: d(next height, next speed)/d(height, speed, touchdown angle
        [rad], stiffness), 2 x 4.

    Examples
    --------
    >>> import segslip
    >>> apex = segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0, losses=False)
    >>> apex.ok, round(apex.apex_height, 6)
    (True, 1.04616)
    """

    status: str
    reason: str
    apex_height: float | None
    apex_speed: float | None
    steps: int
    jacobian: list | None = None

    @property
    def ok(self) -> bool:
        """True when the stride completed.

        Returns
        -------
        bool
        """
        return self.status == "ok"

    def to_dict(self) -> dict[str, Any]:
        """The record as JSON-ready data.

        Returns
        -------
        dict
            Every field by name.
        """
        return dict(self._asdict())


_PACKED: dict = {}  # (ids of leg, ground, tolerances, flags) -> (leg, ground, tolerances, packed vector)
_PACKED_MAX = 64


def packed_for(leg, ground: Ground, tolerances: Tolerances, sensitivity: bool = False,
               losses: bool = True) -> np.ndarray:
    """``core_parameters`` remembered for the last few (leg, ground, tolerances): repeated
    single calls on one design skip the packing. The entry keeps its objects alive, so an
    id in the key cannot be reused while cached. The caller must not modify the vector.

    Parameters
    ----------
    leg, ground, tolerances, sensitivity, losses
        As ``core_parameters``.

    Returns
    -------
    numpy.ndarray
        The packed vector (shared: read it, do not write it).

    Examples
    --------
    >>> import segslip
    >>> leg, ground = segslip.StraightLeg(20.0), segslip.Ground()
    >>> packed_for(leg, ground, DEFAULT_TOLERANCES) is packed_for(leg, ground, DEFAULT_TOLERANCES)
    True
    """
    key = (id(leg), id(ground), id(tolerances), sensitivity, losses)
    hit = _PACKED.get(key)
    if hit is not None and hit[0] is leg and hit[1] is ground and hit[2] is tolerances:
        return hit[3]
    p = core_parameters(leg, ground, tolerances, sensitivity=sensitivity, losses=losses)
    if len(_PACKED) >= _PACKED_MAX:
        _PACKED.clear()
    _PACKED[key] = (leg, ground, tolerances, p)
    return p


_RECORDS: dict = {}  # ids of (leg, ground, tolerances) -> (those objects, their to_dict() records)


def _records_for(leg, ground: Ground, tolerances: Tolerances) -> tuple[dict, dict, dict]:
    """Fresh copies of ``leg.to_dict()``, ``ground.to_dict()`` and ``tolerances.to_dict()``
    for a result's options, from records remembered per design: a shallow copy, with each
    list value (e.g. knee attachments) copied too, is a full copy of these flat records."""
    key = (id(leg), id(ground), id(tolerances))
    hit = _RECORDS.get(key)
    if hit is None or hit[0] is not leg or hit[1] is not ground or hit[2] is not tolerances:
        leg_record = leg.to_dict()
        lists = tuple(name for name, value in leg_record.items() if isinstance(value, list))
        if len(_RECORDS) >= _PACKED_MAX:
            _RECORDS.clear()
        hit = _RECORDS[key] = (leg, ground, tolerances, leg_record, lists, ground.to_dict(), tolerances.to_dict())
    leg_record = dict(hit[3])
    for name in hit[4]:
        leg_record[name] = list(leg_record[name])
    return leg_record, dict(hit[5]), dict(hit[6])


_NO_TRAJECTORY = np.empty((0, st.N_TRAJ_COLS))  # the kernel writes no rows into it
_STATUS_BY_CODE = {member.code: member for member in Status}  # Status.from_code without its scan
_STATUS_NAME = {member.code: member.value for member in Status}
_STATUS_MESSAGE = {member.code: member.message for member in Status}
_OK_NAME = _STATUS_NAME[st.OK]
_OK_MESSAGE = _STATUS_MESSAGE[st.OK]
_OK_CODE = float(st.OK)
# statuses whose message is the whole reason (no event time to add)
_OWN_REASON = frozenset((st.OK, Status.NON_FINITE.code))


def _apex_map(out: np.ndarray, leg, height: float, angle_deg: float, jacobian: bool) -> ApexMap:
    code = int(out[st.O_STATUS])
    status = _STATUS_BY_CODE[code]
    if code == st.OK:
        return ApexMap(status.value, status.message, float(out[st.O_APEX_HEIGHT]), float(out[st.O_APEX_SPEED]),
                       int(out[st.O_STEPS]), public_jacobian(out, leg) if jacobian else None)
    reason = _reason(status, out.tolist(), {"height": height, "touchdown_angle_deg": angle_deg})
    return ApexMap(status.value, reason, None, None, int(out[st.O_STEPS]))


_DEFAULT_DESIGNS: dict = {}  # (id(leg), id(ground)) -> the design's constants for default-option strides
_LAST_DESIGN: dict = {}  # id(leg) -> the design last used with that leg (one id to look up per call)
_TO_DEGREES = 180.0 / math.pi  # math.degrees(x) is x * (180 / pi), bit for bit (CPython's mathmodule.c)
_TO_RADIANS = math.pi / 180.0  # and math.radians(x) is x * (pi / 180)
_new_result = object.__new__
_set_dict = object.__setattr__
_kernel = st.stride_kernel
_N_OUT = st.N_OUT
_SPARE_OUT: list = []  # output vectors finished default calls have read out (as many as ran at once)


def _output_vector() -> np.ndarray:
    """A spare output vector, or a new one (the kernel sets every slot before it runs,
    so a reused vector gives the same record): reusing it saves an allocation and keeps
    the vector in cache, for loops of calls. A pop, not a test then a pop: two
    threads may race for the last one."""
    try:
        return _SPARE_OUT.pop()
    except IndexError:
        return np.empty(_N_OUT)


def _default_design(leg, ground) -> tuple:
    """The constants of default-option strides (the losses, ``DEFAULT_TOLERANCES``, no
    Jacobian, no trajectory) of one (leg, ground as given), remembered by the objects'
    ids like ``packed_for`` (the entry keeps them alive, so an id cannot be reused while
    cached): the leg and the ground checked once, the packed vector, the options'
    records, the two leg facts the record needs and the apex-only packed vector."""
    key = (id(leg), id(ground))
    hit = _DEFAULT_DESIGNS.get(key)
    if hit is not None and hit[0] is leg and hit[1] is ground:
        _LAST_DESIGN[key[0]] = hit
        return hit
    check_leg(leg)
    resolved = check_ground(ground)
    p = packed_for(leg, resolved, DEFAULT_TOLERANCES)
    p_apex = packed_for(leg, resolved, DEFAULT_TOLERANCES, losses=False)
    leg_record, ground_record, tolerance_record = _records_for(leg, resolved, DEFAULT_TOLERANCES)
    lists = tuple(name for name, value in leg_record.items() if isinstance(value, list))
    if len(_DEFAULT_DESIGNS) >= _PACKED_MAX:
        _DEFAULT_DESIGNS.clear()
        _LAST_DESIGN.clear()
    hit = _DEFAULT_DESIGNS[key] = _LAST_DESIGN[key[0]] = (
        leg, ground, resolved, p, leg_record, lists, ground_record, tolerance_record, resolved.storage == "lost",
        not leg.segmented, p_apex)
    return hit


def _record_template() -> dict:
    """A completed record's fields, all None but the status and reason, in the class's
    field order: the attribute dict of an instance set field by field, which CPython keeps
    as a split table (values only, the keys shared by the class). A copy of it is a third
    of the memory of a dict display of the fields (288 against 832 bytes), and cheaper to
    fill; a result keeps its dict, so this is most of the memory a result holds."""
    proto = object.__new__(StrideResult)
    for item in dataclasses.fields(StrideResult):
        object.__setattr__(proto, item.name, None)
    object.__setattr__(proto, "status", _OK_NAME)
    object.__setattr__(proto, "reason", _OK_MESSAGE)
    return vars(proto)


_RECORD_TEMPLATE = _record_template()


def _default_stride(leg, height, speed, touchdown_angle, ground) -> StrideResult:
    """``stride()`` with its default options: the same checks, kernel call and record as
    the general path (``check_apex``, ``result_from_core``), with the per-call work cut to
    what a stride needs (one remembered design, the completed record filled in a copy of
    ``_RECORD_TEMPLATE``)."""
    design = _LAST_DESIGN.get(id(leg))
    if design is None or design[0] is not leg or design[1] is not ground:
        design = _default_design(leg, ground)  # checks the leg, then the ground (the general order)
    _, _, resolved, p, leg_record, lists, ground_record, tolerance_record, lost, straight, _ = design
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    out = _output_vector()
    _kernel(p, height, speed, angle_deg * _TO_RADIANS, out, _NO_TRAJECTORY, 0)
    leg_copy = leg_record.copy()  # fresh copies: a result's options are its own
    for name in lists:
        leg_copy[name] = list(leg_copy[name])
    options = {"leg": leg_copy, "ground": ground_record.copy(), "backend": "compiled",
               "tolerances": tolerance_record.copy(), "jacobian": False}
    inputs = {"height": height, "speed": speed, "touchdown_angle_deg": angle_deg}
    values = out.tolist()
    if values[0] != _OK_CODE:
        return result_from_core(out, leg, resolved, inputs, options)
    (apex_height, apex_speed, fall_time, stance_time, rise_time, stride_time, stride_length, mean_speed,
     peak_force, min_length, knee, leg_loss, damping, stored, work, x, y, xd, yd, x_lo, y_lo, xd_lo,
     yd_lo) = values[_APEX_TO_LIFTOFF]
    mobility = values[_MOBILITY_SLOT]
    total = (apex_height + apex_speed + fall_time + stance_time + rise_time + stride_time + stride_length
             + mean_speed + peak_force + min_length + leg_loss + damping + stored + work + mobility)
    if not total - total == 0.0:  # a NaN or inf among them: the general path maps it to None
        return result_from_core(out, leg, resolved, inputs, options)
    _SPARE_OUT.append(out)  # read out into values: the next call may reuse it
    ground_loss = damping + stored if lost else damping
    fields = _RECORD_TEMPLATE.copy()  # a split table: the values alone, the keys shared with the class
    fields["apex_height"] = apex_height
    fields["apex_speed"] = apex_speed
    fields["stance_time"] = stance_time
    fields["stride_time"] = stride_time
    fields["stride_length"] = stride_length
    fields["mean_speed"] = mean_speed
    fields["peak_force"] = peak_force
    fields["min_knee_angle_deg"] = knee * _TO_DEGREES if knee == knee else None
    fields["min_leg_length"] = min_length
    fields["stance_mobility_integral"] = None if straight else mobility
    fields["leg_loss"] = leg_loss
    fields["ground_loss"] = ground_loss
    fields["ground_damping_loss"] = damping
    fields["ground_stored"] = stored
    fields["ground_work"] = work
    fields["cost_of_locomotion"] = (leg_loss + ground_loss) / stride_length
    fields["fall_time"] = fall_time
    fields["rise_time"] = rise_time
    fields["touchdown"] = {"x": x, "y": y, "xd": xd, "yd": yd}
    fields["liftoff"] = {"x": x_lo, "y": y_lo, "xd": xd_lo, "yd": yd_lo}
    fields["steps"] = int(values[_STEPS_SLOT])
    fields["inputs"] = inputs
    fields["options"] = options
    if leg_loss + ground_loss > 0.5 * speed ** 2 + height:
        _mark_unphysical(fields)
    result = _new_result(StrideResult)
    _set_dict(result, "__dict__", fields)
    return result


def _default_apex_map(leg, height, speed, touchdown_angle, ground) -> ApexMap:
    """``stride(..., losses=False)`` with the other options at their defaults: the general
    path's checks and ``_apex_map`` record over the remembered design's apex-only vector."""
    design = _LAST_DESIGN.get(id(leg))
    if design is None or design[0] is not leg or design[1] is not ground:
        design = _default_design(leg, ground)  # checks the leg, then the ground (the general order)
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    out = _output_vector()
    _kernel(design[10], height, speed, angle_deg * _TO_RADIANS, out, _NO_TRAJECTORY, 0)
    apex_map = _apex_map(out, leg, height, angle_deg, False)  # Python numbers: out is free again
    _SPARE_OUT.append(out)
    return apex_map


def stride(leg, height: float, speed: float, touchdown_angle: float, ground: Ground | None = None,
           trajectory: bool = False, *, backend: str = "compiled", jacobian: bool = False,
           tolerances: Tolerances | None = None, losses: bool = True) -> StrideResult | ApexMap:
    """One stride from an apex state (docs/model.md "Bodies and phases", "Losses").

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    height, speed : float
        Apex height [l0] and forward speed [sqrt(g l0)].
    touchdown_angle : float
        Leg angle from the vertical at touchdown [deg], foot ahead, in [0, 90).
    ground : Ground, optional
        The compliant ground; None means ``Ground()`` (docs/model.md defaults:
        ``rg = 100 r``, ``zeta_g = 0.5``, stored energy lost).
    trajectory : bool
        Also return samples of t, x, y, leg length, knee angle, force, torque.
    backend : {"compiled", "scipy"}
        The numba DOP853 core or the solve_ivp reference.
    jacobian : bool
        (compiled) Also return d(next height, next speed)/d(height, speed, touchdown
        angle [rad], stiffness) from the variational equations, as a 2 x 4 nested list.
    tolerances : Tolerances, optional
        Error control of the compiled integrator (default ``Tolerances()``).
    losses : bool
        False: the apex map alone (compiled, no trajectory), returned as an ``ApexMap``;
        the same apex as the full stride to the integrator's tolerance (the loss
        integrals do not feed back into the motion; the full stride holds the hip at a
        tenth of the tolerance, docs/model.md "Numerics").

    Returns
    -------
    StrideResult or ApexMap
        Every stride output (``losses=True``) or the next apex only.

    Examples
    --------
    >>> import segslip
    >>> result = segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0)
    >>> result.status, round(result.apex_height, 6)
    ('ok', 1.04616)
    """
    if trajectory is False and jacobian is False and tolerances is None and backend == "compiled":
        if losses is True:
            return _default_stride(leg, height, speed, touchdown_angle, ground)
        if losses is False:
            return _default_apex_map(leg, height, speed, touchdown_angle, ground)
    check_leg(leg)
    ground = check_ground(ground)
    height, speed, angle_deg = check_apex(height, speed, touchdown_angle)
    if backend != "compiled":
        check.choice("backend", backend, BACKENDS)
    if tolerances is None:
        tolerances = DEFAULT_TOLERANCES
    elif not isinstance(tolerances, Tolerances):
        raise ValueError(f"tolerances must be a segslip.Tolerances, got {tolerances!r}")
    if jacobian is not False or trajectory is not False:  # the fast path skips the checks of plain defaults
        jacobian = check.boolean("jacobian", jacobian)
        trajectory = check.boolean("trajectory", trajectory)
    if jacobian and backend != "compiled":
        raise ValueError('jacobian=True needs backend="compiled" (the variational equations)')
    if losses is not True:
        if losses is not False:
            raise ValueError(f"losses must be True or False, got {losses!r}")
        if trajectory or backend != "compiled":
            raise ValueError('losses=False (the apex map alone) needs backend="compiled" and trajectory=False')
    angle = math.radians(angle_deg)
    p = packed_for(leg, ground, tolerances, sensitivity=jacobian, losses=losses)
    out = np.empty(st.N_OUT)
    if not losses:
        st.stride_kernel(p, height, speed, angle, out, _NO_TRAJECTORY, 0)
        return _apex_map(out, leg, height, angle_deg, jacobian)
    rows = None
    if backend == "compiled":
        if trajectory:
            buffer = np.empty((4096, st.N_TRAJ_COLS))
            rows = buffer[:st.stride_kernel(p, height, speed, angle, out, buffer, _DENSE_SAMPLES_PER_STEP)]
        else:
            st.stride_kernel(p, height, speed, angle, out, _NO_TRAJECTORY, 0)
    else:
        rows = stride_reference(p, height, speed, angle, out, dense_samples=400 if trajectory else 0,
                                leg=leg)
    leg_record, ground_record, tolerance_record = _records_for(leg, ground, tolerances)
    options = {
        "leg": leg_record,
        "ground": ground_record,
        "backend": backend,
        "tolerances": tolerance_record if backend == "compiled" else dict(_REFERENCE_TOLERANCES),
        "jacobian": jacobian,
    }
    inputs = {"height": height, "speed": speed, "touchdown_angle_deg": angle_deg}
    samples = None
    if trajectory and out[st.O_STATUS] != st.NO_TOUCHDOWN and rows is not None:
        samples = _trajectory(leg, out, rows, height, speed, angle)
    return result_from_core(out, leg, ground, inputs, options, samples)


def si_stride(robot, height: float, speed: float, touchdown_angle: float, leg=None, ground=None) -> dict:
    """One stride of ``robot`` (a ``segslip.Robot``) from an apex ``height`` [m] and ``speed`` [m/s].

    ``leg`` defaults to a straight leg of this robot's relative stiffness; a leg given
    must have touchdown stiffness equal to it. Returns the dimensionless result and its
    SI counterparts.

    Parameters
    ----------
    robot : Robot
        Mass, leg length, gravity and relative stiffness.
    height, speed : float
        Apex [m], [m/s].
    touchdown_angle : float
        [deg].
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg, optional
        Defaults to a straight leg of the robot's relative stiffness.
    ground : Ground, optional
        The compliant ground.

    Examples
    --------
    >>> import segslip
    >>> robot = segslip.Robot(mass=80.0, leg_length=1.0, stiffness=20.0 * 80.0 * 9.81)
    >>> sorted(segslip.si_stride(robot, 1.05, 1.6 * 9.81 ** 0.5, 27.0))
    ['dimensionless', 'si']
    """
    from ..model import Robot

    if not isinstance(robot, Robot):
        raise ValueError(f"robot must be a segslip.Robot, got {robot!r}")
    height = check.positive("height", height)
    speed = check.non_negative("speed", speed)
    r = robot.relative_stiffness
    if leg is not None:
        check_leg(leg)
    leg = StraightLeg(r) if leg is None else leg
    if not math.isclose(leg.touchdown_stiffness, r, rel_tol=1e-9):
        raise ValueError(f"leg touchdown stiffness {leg.touchdown_stiffness:g} differs from the robot's "
                         f"relative stiffness r = {r:g}")
    result = stride(leg, robot.from_si(height, "length"), robot.from_si(speed, "speed"),
                                  touchdown_angle, ground)
    si = None
    if result.ok:
        energy = result.leg_loss + result.ground_loss
        si = {
            "apex_height_m": robot.to_si(result.apex_height, "length"),
            "apex_speed_mps": robot.to_si(result.apex_speed, "speed"),
            "stance_time_s": robot.to_si(result.stance_time, "time"),
            "stride_time_s": robot.to_si(result.stride_time, "time"),
            "stride_length_m": robot.to_si(result.stride_length, "length"),
            "mean_speed_mps": robot.to_si(result.mean_speed, "speed"),
            "peak_force_n": robot.to_si(result.peak_force, "force"),
            "energy_per_stride_j": robot.to_si(energy, "energy"),
            "mean_power_w": robot.to_si(energy / result.stride_time, "power"),
            "specific_resistance": result.cost_of_locomotion,
        }
    return {"dimensionless": result, "si": si}
