"""SI units <-> the dimensionless model (docs/model.md "Units", paper eqs. 3-10).

Lengths in the free leg length l0, mass in the body mass m, time in s = sqrt(l0/g),
force in m g, energy in m g l0; relative stiffness r = k l0 / (m g); damping
b* = b / m * sqrt(l0 / g).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import validate as check

#: quantity -> (exponent of mass, of length, of gravity) of its unit in SI
_DIMENSIONS = {
    "length": (0, 1, 0),
    "time": (0, 0.5, -0.5),
    "speed": (0, 0.5, 0.5),
    "acceleration": (0, 0, 1),
    "force": (1, 0, 1),
    "energy": (1, 1, 1),
    "power": (1, 0.5, 1.5),
    "stiffness": (1, -1, 1),  # N/m
    "damping": (1, -0.5, 0.5),  # N s/m
    "rotational_stiffness": (1, 1, 1),  # N m/rad
    "torque": (1, 1, 1),
    "specific_resistance": (0, 0, 0),
    "mass": (1, 0, 0),
}
QUANTITIES = tuple(_DIMENSIONS)


@dataclass(frozen=True)
class Robot:
    """A robot in SI: body mass [kg], free leg length [m], leg stiffness [N/m], gravity [m/s^2]."""

    mass: float
    leg_length: float
    stiffness: float
    gravity: float = 9.81

    def __post_init__(self) -> None:
        for name in ("mass", "leg_length", "stiffness", "gravity"):
            object.__setattr__(self, name, check.positive(name, getattr(self, name)))

    @property
    def relative_stiffness(self) -> float:
        """r = k l0 / (m g) (eq. 8)."""
        return self.stiffness * self.leg_length / (self.mass * self.gravity)

    @property
    def time_scale(self) -> float:
        """s = sqrt(l0 / g) [s] (eq. 7)."""
        return math.sqrt(self.leg_length / self.gravity)

    def unit(self, quantity: str) -> float:
        """The SI value of one dimensionless unit of ``quantity``."""
        check.choice("quantity", quantity, QUANTITIES)
        m_exp, l_exp, g_exp = _DIMENSIONS[quantity]
        return self.mass**m_exp * self.leg_length**l_exp * self.gravity**g_exp

    def to_si(self, value, quantity: str):
        """Dimensionless -> SI."""
        return value * self.unit(quantity)

    def from_si(self, value, quantity: str):
        """SI -> dimensionless."""
        return value / self.unit(quantity)

    def damping_ratio_of(self, damping: float) -> float:
        """zeta of a leg damper b [N s/m]: b* = 2 zeta sqrt(r) (eq. 10)."""
        return self.from_si(damping, "damping") / (2.0 * math.sqrt(self.relative_stiffness))
