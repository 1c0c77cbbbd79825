"""Outcome of a computation: a status enum whose members carry their message.

A numerical failure (no touchdown, the leg folds, the hip hits the ground, ...) is a
result, never an exception: batch calls return one of these per item. The integer codes
are the compiled core's (``segslip._core.stance``) and the codes stored by sweeps.
"""

from __future__ import annotations

import enum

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
