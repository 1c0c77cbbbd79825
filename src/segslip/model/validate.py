"""Argument checks shared by the parameter objects: one clear ValueError per bad value,
naming the parameter, its value and the valid range."""

from __future__ import annotations

import math
from collections.abc import Iterable


def real(name: str, value: object) -> float:
    """A finite real number (bool rejected: ``True`` is not a stiffness)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(value, "__float__"):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    number = float(value)  # type: ignore[arg-type]
    if not math.isfinite(number):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return number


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
