"""Argument checks shared by the parameter objects: one clear ValueError per bad value,
naming the parameter, its value and the valid range."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

from .options import Setting, _is_boolean, real_number

SETTING_BOOL = Setting("flag", False, "leg", "a switch", kind="bool")


def real(name: str, value: object) -> float:
    """A finite real number (Python's and numpy's bools refused: ``True`` is not a
    stiffness; a longer array refused by name)."""
    return real_number(name, value)


def boolean(name: str, value: object) -> bool:
    """True or False (Python's or numpy's), nothing else: ``"yes"`` is refused."""
    return SETTING_BOOL.check(value, name)


def positive(name: str, value: object) -> float:
    number = real(name, value)
    if number <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r} (valid range: (0, inf))")
    return number


def non_negative(name: str, value: object) -> float:
    number = real(name, value)
    if number < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r} (valid range: [0, inf))")
    return number


def in_range(
    name: str,
    value: object,
    low: float,
    high: float,
    *,
    low_open: bool = True,
    high_open: bool = True,
) -> float:
    number = real(name, value)
    above = number > low if low_open else number >= low
    below = number < high if high_open else number <= high
    if not (above and below):
        interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
        raise ValueError(f"{name} must be in {interval}, got {value!r}")
    return number


def choice(name: str, value: object, options: Iterable[str]) -> str:
    options = tuple(options)
    if value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}; got {value!r}")
    return str(value)


#: most samples one curve or peak search may take (each is a force-law evaluation);
#: read at call time, so raising it here raises it everywhere
MAX_SAMPLES = 1_000_000


def samples(name: str, value: object) -> int:
    """A sample count: an integer in [2, MAX_SAMPLES], refused by name before any array
    is allocated."""
    if _is_boolean(value) or not float(real(name, value)).is_integer():
        raise ValueError(f"{name} must be an integer sample count, got {value!r}")
    count = int(value)  # type: ignore[arg-type]
    if not 2 <= count <= MAX_SAMPLES:
        raise ValueError(f"{name} must be in [2, {MAX_SAMPLES}], got {value!r} (raise "
                         "segslip.model.validate.MAX_SAMPLES for more)")
    return count


#: most continuation steps one branch of a family may take (``segslip.family`` and the
#: command line's ``--max-points``): each is a Newton solve of a gait
MAX_FAMILY_POINTS = 100_000


def count(name: str, value: object, low: int, high: int, why: str = "") -> int:
    """An integer in [low, high], refused by name (bools, floats, strings and numpy
    arrays too) before any work is sized by it; ``why`` ends the message (what the
    bound is for, or how to raise it)."""
    number = None
    if not _is_boolean(value) and type(value).__module__ in ("builtins", "numpy") and hasattr(value, "__index__") \
            and getattr(value, "shape", ()) == ():
        number = int(value)  # type: ignore[call-overload]
    if number is None or not low <= number <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}" + (f" ({why})" if why else ""))
    return number


def mapping(name: str, value: object) -> dict:
    """A mapping of names to values as a new dict ({} for None), or a one-line ValueError."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(f"{name} must be a mapping of setting names to values (a dict), got {value!r}")
    return dict(value)


def floats(name: str, value: object):
    """``value`` as a numpy float array (a number or an array of them), or a one-line
    ValueError naming ``name``: None, strings and objects that are not numbers refused."""
    import numpy as np

    if value is None or isinstance(value, (str, bytes)):
        raise ValueError(f"{name} must be a real number or an array of them, got {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        shown = repr(value)
        raise ValueError(f"{name} must be a real number or an array of them, got "
                         f"{shown if len(shown) <= 80 else shown[:77] + '...'}") from None
