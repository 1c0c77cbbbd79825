"""Outcome of a computation: a status enum whose members carry their message.

A numerical failure (no touchdown, the leg folds, the hip hits the ground, ...) is a
result, never an exception: batch calls return one of these per item. The integer codes
are the compiled core's (``segslip._core.stance``) and the codes stored by sweeps.
"""

from __future__ import annotations

import enum
import math

import numpy as np

from .._core import stance as _codes


class Status(enum.Enum):
    """Result status; ``.value`` is the stable name, ``.code`` the integer code."""

    OK = ("ok", _codes.OK, "the stride completed: touchdown, stance and liftoff")
    NO_TOUCHDOWN = (
        "no_touchdown",
        _codes.NO_TOUCHDOWN,
        "the apex is at or below the touchdown height cos(touchdown angle): the foot never lands",
    )
    HIP_HITS_GROUND = ("hip_hits_ground", _codes.HIP_HITS_GROUND, "the hip reached the ground during stance")
    LEG_FOLDED = (
        "leg_folded",
        _codes.LEG_FOLDED,
        "the knee folds to 0 deg during stance (leg length |l1 - l2|), or a rotational knee closes on"
        " its fold too fast to stop",
    )
    LEG_OVEREXTENDED = (
        "leg_overextended",
        _codes.LEG_OVEREXTENDED,
        "the knee straightened past 180 deg during stance (leg longer than l1 + l2)",
    )
    LIFTOFF_DESCENDING = (
        "liftoff_descending",
        _codes.LIFTOFF_DESCENDING,
        "the leg returned to its free length with the hip moving down: no apex follows",
    )
    BOUNCES_BACKWARD = (
        "bounces_backward",
        _codes.BOUNCES_BACKWARD,
        "the runner left the ground moving backwards (forward speed <= 0 at liftoff)",
    )
    NO_LIFTOFF = ("no_liftoff", _codes.NO_LIFTOFF, "the stance did not end within the time bound")
    STEP_SIZE_UNDERFLOW = (
        "step_size_underflow",
        _codes.STEP_SIZE_UNDERFLOW,
        "the integrator's step size underflowed (a singular force law)",
    )
    NO_FIXED_POINT = ("no_fixed_point", 100, "no periodic gait exists for this request")
    NOT_CONVERGED = ("not_converged", 101, "the Newton iteration did not converge")
    NO_ACTUATED_GAIT = (
        "no_actuated_gait",
        104,
        "no magnitude of the actuator within its bounds makes the lossy runner return to the same apex",
    )
    # the stride completed, but what it reports is not physically valid: never "ok"
    LOSSES_EXCEED_ENERGY = (
        "losses_exceed_energy",
        102,
        "the stride's losses (leg + ground) exceed the gait's whole mechanical energy E = speed^2/2 + height:"
        " far outside the passive premise the losses are evaluated on",
    )
    NON_FINITE = (
        "non_finite",
        103,
        "the stride completed but a number it reports is not finite (an overflow in double precision)",
    )

    def __init__(self, label: str, code: int, message: str) -> None:
        self._label = label
        self.code = code
        self.message = message

    @property
    def value(self) -> str:  # type: ignore[override]
        return self._label

    @property
    def ok(self) -> bool:
        return self is Status.OK

    def __str__(self) -> str:
        return self._label

    @classmethod
    def from_code(cls, code: int) -> "Status":
        for member in cls:
            if member.code == int(code):
                return member
        raise ValueError(f"unknown status code {code}")

    @classmethod
    def from_name(cls, name: str) -> "Status":
        for member in cls:
            if member._label == name:
                return member
        raise ValueError(f"unknown status name {name!r}")

    @classmethod
    def table(cls) -> dict[int, str]:
        """Code -> name table (stored with every sweep)."""
        return {member.code: member._label for member in cls}


def physical_status(code: int, leg_loss: float, ground_loss: float, energy: float, *numbers: float) -> "Status":
    """The status of a completed stride or gait once its numbers are read: ``ok`` only
    when it is physically valid (docs/model.md "Bodies and phases", failures).

    A core status other than ok is returned as it is. An ok one becomes ``non_finite``
    when the losses, the energy or any of ``numbers`` (e*, the apex, ...) is not finite,
    and ``losses_exceed_energy`` when ``leg_loss + ground_loss > energy``.

    Examples
    --------
    >>> physical_status(0, 0.4, 0.1, 2.3, 0.14).value
    'ok'
    >>> physical_status(0, 0.4, 5.1, 2.3, 1.98).value
    'losses_exceed_energy'
    >>> physical_status(0, 0.4, math.nan, 2.3).value
    'non_finite'
    """
    if int(code) != _codes.OK:
        return Status.from_code(code)
    total = leg_loss + ground_loss + energy
    for number in numbers:
        total += number
    if not total - total == 0.0:  # NaN when any term is NaN or inf
        return Status.NON_FINITE
    if leg_loss + ground_loss > energy:
        return Status.LOSSES_EXCEED_ENERGY
    return Status.OK


def physical_codes(codes, leg_loss, ground_loss, energy, *numbers) -> np.ndarray:
    """``physical_status`` on arrays: the codes, with each ok entry whose numbers are not
    finite set to ``non_finite`` and each whose losses exceed its energy to
    ``losses_exceed_energy`` (a new int64 array; the batch calls and the sweeps use it).

    Examples
    --------
    >>> physical_codes([0, 0, 1], [0.4, 0.4, np.nan], [0.1, 5.1, np.nan], [2.3, 2.3, 2.3]).tolist()
    [0, 102, 1]
    """
    codes = np.array(codes, dtype=np.int64)
    leg_loss, ground_loss, energy = (np.asarray(a, dtype=float) for a in (leg_loss, ground_loss, energy))
    ok = codes == _codes.OK
    finite = np.isfinite(leg_loss) & np.isfinite(ground_loss) & np.isfinite(energy)
    for values in numbers:
        finite &= np.isfinite(np.asarray(values, dtype=float))
    with np.errstate(invalid="ignore"):
        exceed = leg_loss + ground_loss > energy
    codes[ok & ~finite] = Status.NON_FINITE.code
    codes[ok & finite & exceed] = Status.LOSSES_EXCEED_ENERGY.code
    return codes


class StatusRecord:
    """The base of every result record whose ``status`` field holds a ``Status`` name:
    the one definition of what ``ok`` means for a record."""

    __slots__ = ()
    status: str

    @property
    def ok(self) -> bool:
        """Returns
        -------
        bool
            True when the status is ``ok``: the computation completed and is physically valid.
        """
        return self.status == Status.OK.value
