"""Energy per stride and cost of locomotion (docs/model.md "Losses and cost of
locomotion", paper eqs. 13-17)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..model import Robot, Status
from ..stride_map import cost_of_locomotion, ground_loss  # noqa: F401  (eqs. 17 and 15: re-exported by segslip.cost)
from ._gait import _field, _storage_of

# --------------------------------------------------------------------------- cost
@dataclass(frozen=True)
class CostRecord:
    """Energy per stride and cost of locomotion of one gait (eqs. 13-17).

    ``leg_loss`` is Em* (eq. 13, the damper on the spring's own coordinate),
    ``ground_damping_loss`` and ``ground_stored`` the two parts of Eg* (eqs. 14-15;
    ``ground_loss`` counts the stored part when the storage option is ``lost``),
    ``total_loss`` E* = Em* + Eg*, ``cost_of_locomotion`` e* = E*/(T* v*) (eq. 17).
    ``si`` (with a ``Robot``) holds the SI values and the specific resistance
    e = P/(m g v) (eq. 16) computed from them.

    Attributes
    ----------
    status : str
        The gait's status; every number is None unless ``ok``.
    leg_loss, ground_damping_loss, ground_stored, ground_loss, total_loss : float or None
        Energies per stride [m g l0] (eqs. 13-15).
    stride_length, stride_time, mean_speed : float or None
        [l0], [sqrt(l0/g)], [sqrt(g l0)].
    cost_of_locomotion : float or None
        e* (eq. 17).
    ground_storage : str or None
        The ground's storage option.
    si : dict or None
        SI values (with a Robot).

    Examples
    --------
    >>> import segslip
    >>> record = segslip.cost_of(segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 27.0))
    >>> record.total_loss == record.leg_loss + record.ground_loss
    True
    """

    status: str
    leg_loss: float | None
    ground_damping_loss: float | None
    ground_stored: float | None
    ground_loss: float | None
    total_loss: float | None
    stride_length: float | None
    stride_time: float | None
    mean_speed: float | None
    cost_of_locomotion: float | None
    ground_storage: str | None
    si: dict | None = None

    def to_dict(self) -> dict:
        """Returns
        -------
        dict
            Every field by name.
        """
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def cost_of(gait: Any, robot: Robot | None = None) -> CostRecord:
    """The cost record of a gait (docs/model.md "Losses and cost of locomotion").

    A failed gait gives a record with its status and every number None.

    Parameters
    ----------
    gait : StrideResult or FixedPoint
        The gait (a fixed point carries its stride).
    robot : Robot, optional
        For the SI values and the specific resistance (eq. 16).

    Returns
    -------
    CostRecord
        The energies and e*.

    Examples
    --------
    >>> import segslip
    >>> gait = segslip.fixed_point(segslip.StraightLeg(20.0), speed=1.6, height=1.05)
    >>> record = segslip.cost_of(gait)
    >>> abs(record.cost_of_locomotion - record.total_loss / record.stride_length) < 1e-15
    True
    """
    if robot is not None and not isinstance(robot, Robot):
        raise ValueError(f"robot must be a segslip.Robot or None, got {robot!r}")
    status = str(_field(gait, "status"))
    storage = _storage_of(gait)
    if status != Status.OK.value:
        return CostRecord(status, None, None, None, None, None, None, None, None, None, storage)
    leg_loss = float(_field(gait, "leg_loss"))
    damping = float(_field(gait, "ground_damping_loss"))
    stored = float(_field(gait, "ground_stored"))
    ground_loss = float(_field(gait, "ground_loss"))
    total = leg_loss + ground_loss
    length = float(_field(gait, "stride_length"))
    time = float(_field(gait, "stride_time"))
    speed = length / time
    cost = cost_of_locomotion(leg_loss, ground_loss, length)  # = E* / (T* v*), eq. 17
    si = None
    if robot is not None:
        energy_j = robot.to_si(total, "energy")
        time_s = robot.to_si(time, "time")
        speed_mps = robot.to_si(speed, "speed")
        power_w = energy_j / time_s
        si = {
            "leg_loss_j": robot.to_si(leg_loss, "energy"),
            "ground_loss_j": robot.to_si(ground_loss, "energy"),
            "energy_per_stride_j": energy_j,
            "stride_time_s": time_s,
            "stride_length_m": robot.to_si(length, "length"),
            "mean_speed_mps": speed_mps,
            "mean_power_w": power_w,
            "specific_resistance": power_w / (robot.mass * robot.gravity * speed_mps),  # eq. 16
        }
    return CostRecord(status, leg_loss, damping, stored, ground_loss, total, length, time, speed, cost,
                      storage, si)
