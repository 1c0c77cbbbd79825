"""A sweep's results in SI when its spec has a robot (docs/model.md "Units"): the SI
companions of the stored outputs, and the optimum's design in SI.

The companions are computed per chunk from the dimensionless outputs of the same points
(one multiplication by the robot's unit each, ``segslip.model.units.si_companions``), so
they are stored, hashed and verified like every other output (``OPTIONAL_OUTPUTS``), and a
reader of the store needs no robot arithmetic of its own.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ..cost import peak_knee_torque
from ..gaits import fixed_point
from ..model import build_ground, build_leg
from ..model.units import design_in_si, si_companions
from ._outputs import SI_OUTPUTS


def si_outputs(spec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
               data: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The SI companions of a block's standard outputs (an ``OPTIONAL_COMPUTE`` function).

    Parameters
    ----------
    spec : SweepSpec
        A spec with a robot.
    points, rows
        Unused (the companions follow from the outputs alone).
    data : mapping
        The points' standard outputs and the optional ones before these (NaN where the
        status is not ok, and so are their companions).

    Returns
    -------
    dict of str to numpy.ndarray
        The names of ``SI_OUTPUTS`` the spec stores.
    """
    found = si_companions(spec.robot, {name: np.asarray(values) for name, values in data.items()})
    return {name: np.asarray(found[name], dtype=float) for name in SI_OUTPUTS if name in spec.outputs}


def _finite(value) -> float | None:
    return None if value is None or not math.isfinite(float(value)) else float(value)


def optimum_in_si(spec, result) -> dict[str, float | None] | None:
    """The optimum of ``segslip.sweep.optimize`` as a robot designer builds it: segment
    lengths and spring ends from the knee [mm], the knee spring [N/m] (rotational knee:
    [N m/rad]) and damper [N s/m] ([N m s/rad]), the touchdown angle [deg], the peak knee
    torque [N m] and the mean power [W] of its gait, and the gait's speed and apex height.

    The gait is solved again at the optimum (``segslip.gaits.fixed_point`` at the spec's
    speed and height), so the loads and the power belong to the design reported.

    Parameters
    ----------
    spec : SweepSpec
        The spec optimised (its ``robot`` gives the units).
    result : OptimumResult
        The optimum.

    Returns
    -------
    dict or None
        None when the spec has no robot or the optimum has no design.

    Examples
    --------
    >>> from segslip.sweep import SweepSpec
    >>> optimum_in_si(SweepSpec.create(axes={"knee_angle": [100.0, 120.0]}), None) is None
    True
    """
    robot = spec.robot
    if robot is None or result is None or not result.grid_parameters:
        return None
    point = {**spec.fixed_values, **result.grid_parameters, **result.parameters}
    values = {"leg": spec.kind, **{k: v for k, v in point.items() if v is not None}}
    leg, ground = build_leg(values), build_ground(values)
    out: dict[str, float | None] = dict(design_in_si(robot, leg))
    gait = fixed_point(leg, speed=point["speed"], height=point["height"], ground=ground)
    out["speed_mps"] = robot.to_si(point["speed"], "speed")
    out["height_m"] = robot.to_si(point["height"], "length")
    if not gait.ok:
        out.update(touchdown_angle_deg=None, peak_knee_torque_nm=None, mean_power_w=None, energy_per_stride_j=None)
        return out
    stride = gait.stride
    out["touchdown_angle_deg"] = _finite(gait.touchdown_angle_deg)
    torque = peak_knee_torque(leg, gait) if leg.segment_lengths is not None else None
    companions = si_companions(robot, {"leg_loss": stride.leg_loss, "ground_loss": stride.ground_loss,
                                       "stride_time": stride.stride_time, "peak_knee_torque": torque})
    out["peak_knee_torque_nm"] = _finite(companions["peak_knee_torque_nm"])
    out["mean_power_w"] = _finite(companions["mean_power_w"])
    out["energy_per_stride_j"] = _finite(companions["energy_per_stride_j"])
    return out
