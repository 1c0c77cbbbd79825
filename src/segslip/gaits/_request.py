"""Gait requests: which unknown is solved from which given numbers (docs/model.md
"Return map and fixed points", paper eqs. 11-12).

The passive map conserves ``E = speed^2/2 + height``, so one condition ``next height =
height`` is solved for one unknown, in one of the modes:

* ``speed`` and ``height`` given (or either with ``energy``): solve the touchdown angle;
* ``touchdown_angle`` and ``energy``: solve the apex height (speed = sqrt(2 (E - h)));
* ``touchdown_angle`` and ``speed``: solve the apex height;
* ``touchdown_angle`` and ``height``: solve the apex speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._core import fixedpoint as fpc
from ..model import validate as check

MODE_NAMES = {
    fpc.MODE_ANGLE: "touchdown_angle",
    fpc.MODE_HEIGHT_AT_ENERGY: "apex_height",
    fpc.MODE_HEIGHT_AT_SPEED: "apex_height",
    fpc.MODE_SPEED: "apex_speed",
}
HEIGHT_SPAN = 4.0  # scanned apex heights above the touchdown height (mode: angle and speed)
SPEED_MAX = 10.0  # scanned apex speeds (mode: angle and height), in sqrt(g l0)
_EDGE = 1e-9


# ---------------------------------------------------------------- requests

@dataclass(frozen=True)
class GaitRequest:
    """A resolved request (docs/model.md "Return map and fixed points"): the mode, the two
    given numbers (a, b) of ``segslip._core.fixedpoint.gait_state`` and the scanned range
    of the unknown (internal units: angles in radians).

    Attributes
    ----------
    mode : int
        ``MODE_ANGLE``, ``MODE_HEIGHT_AT_ENERGY``, ``MODE_HEIGHT_AT_SPEED`` or ``MODE_SPEED``.
    a, b : float
        The given numbers of the mode.
    lower, upper : float
        The unknown's scanned range.
    given : dict
        The keywords as given.
    infeasible : str or None
        Why no gait can exist, when the request says so by itself.

    Examples
    --------
    >>> request = resolve_request(speed=1.6, height=1.05)
    >>> request.unknown, request.state(0.5)
    ('touchdown_angle', (1.05, 1.6, 0.5))
    """

    mode: int
    a: float
    b: float
    lower: float
    upper: float
    given: dict
    infeasible: str | None = None

    @property
    def unknown(self) -> str:
        """The solved quantity's name (``MODE_NAMES``).

        Returns
        -------
        str
            ``touchdown_angle``, ``apex_height`` or ``apex_speed``.
        """
        return MODE_NAMES[self.mode]

    def state(self, x: float) -> tuple[float, float, float]:
        """The apex state at a value of the unknown.

        Parameters
        ----------
        x : float
            The unknown (touchdown angle [rad], apex height or apex speed).

        Returns
        -------
        tuple of float
            (height, speed, touchdown angle [rad]).
        """
        return fpc.gait_state(self.mode, float(x), self.a, self.b)


def resolve_request(*, speed=None, height=None, touchdown_angle=None, energy=None) -> GaitRequest:
    """Check the gait keywords and pick the docs/model.md mode ("Return map and fixed points").

    Parameters
    ----------
    speed, height, touchdown_angle, energy : float, optional
        Two of them: ``speed`` and ``height`` (or one of them with ``energy``) solve the
        touchdown angle [deg]; ``touchdown_angle`` with one of the others solves the other
        apex coordinate.

    Returns
    -------
    GaitRequest
        The mode, given numbers and range; ``infeasible`` set when the request names an
        impossible gait (e.g. an energy below the touchdown height).

    Raises
    ------
    ValueError
        A bad combination or value, naming the keyword.

    Examples
    --------
    >>> resolve_request(touchdown_angle=30.0, energy=0.8).infeasible is not None
    True
    """
    given = {k: v for k, v in dict(speed=speed, height=height, touchdown_angle=touchdown_angle,
                                  energy=energy).items() if v is not None}
    if speed is not None:
        speed = check.non_negative("speed", speed)
    if height is not None:
        height = check.positive("height", height)
    if energy is not None:
        energy = check.positive("energy", energy)
    if touchdown_angle is None:
        others = [k for k in ("speed", "height", "energy") if k in given]
        if len(others) != 2:
            raise ValueError("without touchdown_angle give exactly two of speed, height, energy "
                             f"(the touchdown angle is solved); got {', '.join(others) or 'none'}")
        if energy is not None and speed is not None:
            height = energy - 0.5 * speed * speed
            if height <= 0.0:
                raise ValueError(f"energy must exceed speed^2/2 = {0.5 * speed * speed:g} so that the apex "
                                 f"height is > 0, got energy={energy!r}")
        elif energy is not None:
            if energy < height:
                raise ValueError(f"energy must be >= height = {height:g} (speed^2 >= 0), got energy={energy!r}")
            speed = math.sqrt(2.0 * (energy - height))
        lower, upper = fpc.angle_range(height)
        return GaitRequest(fpc.MODE_ANGLE, height, speed, lower, upper, given)
    angle_deg = check.in_range("touchdown_angle", touchdown_angle, 0.0, 90.0, low_open=False)
    angle = math.radians(angle_deg)
    others = [k for k in ("speed", "height", "energy") if k in given]
    if len(others) != 1:
        raise ValueError("with touchdown_angle give exactly one of speed, height, energy "
                         f"(the other apex coordinate is solved); got {', '.join(others) or 'none'}")
    touchdown_height = math.cos(angle)
    if energy is not None:
        infeasible = None
        if energy <= touchdown_height:
            infeasible = (f"the energy {energy:g} does not exceed the touchdown height cos({angle_deg:g} deg) = "
                          f"{touchdown_height:.6g}: every apex at this energy ends in no_touchdown")
        return GaitRequest(fpc.MODE_HEIGHT_AT_ENERGY, angle, energy, touchdown_height + _EDGE, energy - _EDGE,
                           given, infeasible)
    if speed is not None:
        return GaitRequest(fpc.MODE_HEIGHT_AT_SPEED, angle, speed, touchdown_height + _EDGE,
                           touchdown_height + HEIGHT_SPAN, given)
    return GaitRequest(fpc.MODE_SPEED, angle, height, 1e-6, SPEED_MAX, given,
                       None if height > touchdown_height else
                       f"the apex height {height:g} is not above the touchdown height cos({angle_deg:g} deg) = "
                       f"{touchdown_height:.6g}: every stride ends in no_touchdown")
