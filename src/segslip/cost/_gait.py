"""What the cost functions read from a gait: a ``StrideResult`` or a ``FixedPoint`` of
``segslip.gaits`` (which wraps its stride), and the passive fixed point they evaluate."""

from __future__ import annotations

from typing import Any

from ..gaits import fixed_point
from ..model import Ground, Status

def _field(gait: Any, name: str):
    """A stride field of a StrideResult or of a fixed point (which may wrap a stride)."""
    if hasattr(gait, name):
        return getattr(gait, name)
    inner = getattr(gait, "stride", None)
    if inner is not None and hasattr(inner, name):
        return getattr(inner, name)
    raise ValueError(f"gait must carry the stride field {name!r} (a StrideResult or a FixedPoint), got {gait!r}")


def _gait_ok(gait: Any) -> bool:
    status = _field(gait, "status")
    return str(status) == Status.OK.value


def _storage_of(gait: Any) -> str | None:
    options = getattr(gait, "options", None) or {}
    ground = options.get("ground") if isinstance(options, dict) else None
    if isinstance(ground, dict):
        return ground.get("storage")
    return None


def find_fixed_point(leg, speed: float, height: float, ground: Ground | None = None):
    """The passive fixed point at apex (height, speed), or None when there is none.

    The touchdown angle is solved (docs/model.md "Return map and fixed points").

    Parameters
    ----------
    leg : StraightLeg | LinearKneeLeg | RotationalKneeLeg
        The leg.
    speed, height : float
        Apex speed [sqrt(g l0)] and height [l0].
    ground : Ground, optional
        The compliant ground (default ``Ground()``).

    Returns
    -------
    FixedPoint or None
        The gait of ``segslip.gaits.fixed_point``, or None when its status is not ok.

    Examples
    --------
    >>> import segslip
    >>> gait = segslip.cost.find_fixed_point(segslip.StraightLeg(20.0), 1.6, 1.05)
    >>> round(gait.touchdown_angle_deg, 3)
    27.08
    """
    found = fixed_point(leg, speed=speed, height=height, ground=ground)
    return found if _gait_ok(found) else None
