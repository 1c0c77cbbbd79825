"""The records a stride reports: ``StrideResult`` (a full stride) and ``ApexMap`` (the
apex map alone), built from the core's output vector through its table
(``segslip._core.layouts.STRIDE_OUTPUTS``: which slot is which field, where it is defined).
"""

from __future__ import annotations

import dataclasses
import math
import operator
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from .._core import stance as st
from .._core.layouts import STRIDE_OUTPUTS, indices
from ..model import Ground, Status, StatusRecord
from ._losses import cost_of_locomotion, ground_loss

# the keys a stride reports on every surface (CLI table and JSON, fixed points' to_dict)
STRIDE_KEYS = ("status", "reason", "apex_height", "apex_speed", "stance_time", "stride_time", "stride_length",
               "mean_speed", "peak_force", "min_knee_angle_deg", "leg_loss", "ground_loss",
               "cost_of_locomotion", "losses_exceed_energy")

@dataclass(frozen=True)
class StrideResult(StatusRecord):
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
        completed = completed_fields(values, leg.segmented, ground.storage == "lost")
        if completed is not None:
            completed["inputs"] = inputs
            completed["options"] = options
            completed["trajectory"] = trajectory
            if options.get("jacobian"):
                completed["jacobian"] = public_jacobian(out, leg)
            object.__setattr__(result, "__dict__", completed)  # the record itself, not a copy of it
            _mark_unphysical(completed)
            return result
        code = Status.NON_FINITE.code  # a number overflowed: the general path reports none
    fields = result.__dict__
    status = _STATUS_BY_CODE[code]
    touchdown = values[st.O_TOUCHDOWN:st.O_TOUCHDOWN + 4]
    liftoff = values[st.O_LIFTOFF:st.O_LIFTOFF + 4]
    fields["status"] = _STATUS_NAME[code]
    fields["reason"] = _STATUS_MESSAGE[code] if code in _OWN_REASON else _reason(status, values, inputs)
    for name, slot in REACHED_FIELDS:
        value = values[slot]
        fields[name] = value if value - value == 0.0 else None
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


# The fields of StrideResult read from one core slot each (``layouts.STRIDE_OUTPUTS``, its
# ``field`` column): (name, slot) in slot order
_SLOT_OF = indices("", STRIDE_OUTPUTS)
_NUMBER_COLUMNS = tuple(column for column in STRIDE_OUTPUTS if column.field)
assert all(column.width == 1 for column in _NUMBER_COLUMNS)
assert all(column.field.endswith("_deg") for column in _NUMBER_COLUMNS if column.unit == "rad")
#: (field, slot) defined only on a completed stride
OK_FIELDS = tuple((c.field, _SLOT_OF[c.name]) for c in _NUMBER_COLUMNS if c.when == "ok")
#: (field, slot) defined whenever the stride got that far (any status)
REACHED_FIELDS = tuple((c.field, _SLOT_OF[c.name]) for c in _NUMBER_COLUMNS if c.when == "reached")
#: fields only knee legs have (None on a straight leg)
KNEE_FIELDS = tuple(c.field for c in _NUMBER_COLUMNS if c.per == "knee")
#: fields the core holds in rad and the record reports in degrees
DEGREE_FIELDS = tuple(c.field for c in _NUMBER_COLUMNS if c.unit == "rad")
#: fields derived from the slots' fields (eqs. 15 and 17)
DERIVED_FIELDS = ("ground_loss", "cost_of_locomotion")
_OK_NAMES = tuple(name for name, _ in OK_FIELDS)
_STATE_KEYS = ("x", "y", "xd", "yd")
_NO_NUMBERS = dict.fromkeys(_OK_NAMES + DERIVED_FIELDS)


def _fast_columns(segmented: bool) -> tuple:
    """The (names, value getter) of the numbers a completed stride of a straight
    (``segmented`` False) or knee leg reports: every number field of the table but, on a
    straight leg, the knee legs' own."""
    chosen = [(name, slot) for name, slot in OK_FIELDS + REACHED_FIELDS
              if segmented or name not in KNEE_FIELDS]
    return tuple(name for name, _ in chosen), operator.itemgetter(*(slot for _, slot in chosen))


_FAST_COLUMNS = {False: _fast_columns(False), True: _fast_columns(True)}


def completed_fields(values: list, segmented: bool, storage_lost: bool) -> dict | None:
    """The fields of a completed stride's record (``values``: its output vector as a list)
    when every number it reports is finite (the usual case), else None (the caller's
    general path maps NaN to None): the numbers of ``OK_FIELDS`` and ``REACHED_FIELDS``,
    eqs. 15 and 17, the hip states and the step count, in a copy of the record's attribute
    dict (``_record_template``: the keys shared with the class). ``inputs``, ``options``
    and ``trajectory`` are the caller's to set (None here)."""
    names, getter = _FAST_COLUMNS[segmented]
    numbers = getter(values)
    total = sum(numbers)
    if not total - total == 0.0:  # a sum is NaN when any term is NaN or inf
        return None
    fields = _RECORD_TEMPLATE.copy()  # a split table: the values alone, the keys shared with the class
    fields.update(zip(names, numbers))
    for name in DEGREE_FIELDS:
        if segmented or name not in KNEE_FIELDS:
            fields[name] = math.degrees(fields[name])
    fields["ground_loss"] = ground_loss(fields["ground_damping_loss"], fields["ground_stored"], storage_lost)
    fields["cost_of_locomotion"] = cost_of_locomotion(fields["leg_loss"], fields["ground_loss"],
                                                      fields["stride_length"])
    x, y, xd, yd = values[_TOUCHDOWN]
    fields["touchdown"] = {"x": x, "y": y, "xd": xd, "yd": yd}
    x, y, xd, yd = values[_LIFTOFF]
    fields["liftoff"] = {"x": x, "y": y, "xd": xd, "yd": yd}
    fields["steps"] = int(values[_STEPS_SLOT])
    return fields


_TOUCHDOWN = slice(st.O_TOUCHDOWN, st.O_TOUCHDOWN + 4)
_LIFTOFF = slice(st.O_LIFTOFF, st.O_LIFTOFF + 4)
_STEPS_SLOT = st.O_STEPS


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
        return self.status == Status.OK.value

    def to_dict(self) -> dict[str, Any]:
        """The record as JSON-ready data.

        Returns
        -------
        dict
            Every field by name.
        """
        return dict(self._asdict())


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
# every field the table names is a field of the record (declared in StrideResult: its
# order is the JSON's); a row whose field is missing there fails here, by name
_MISSING = sorted({c.field for c in _NUMBER_COLUMNS} - set(_RECORD_TEMPLATE))
assert not _MISSING, f"layouts.STRIDE_OUTPUTS fields missing from StrideResult: {_MISSING}"
