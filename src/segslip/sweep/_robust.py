"""The robustness outputs of a sweep (docs/model.md "Robustness in design"):
``max_step_down``, ``max_step_up``, ``viability_measure`` and ``viable_fraction`` of each
design's gait, by ``segslip.robustness``'s own route (``gaits.gait_steps`` and
``gaits.viability_at``), so a cell equals that call for the same design and gait.

A sweep's chunks run in worker processes, so the viability kernel runs on one core here
(the same numbers as on all: every cell of the map is computed on its own).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from .._core import stance as st
from ..gaits import gait_steps, viability_at
from ..model import build_ground, build_leg, options
from ..stride_map import DEFAULT_TOLERANCES
from ._outputs import OPTIONAL_OUTPUTS, fill_value
from ._spec import ROBUSTNESS_SCAN

#: the outputs one call gives
ROBUSTNESS_OUTPUTS = ("max_step_down", "max_step_up", "viability_measure", "viable_fraction")


def robustness_grid(spec) -> tuple[int, np.ndarray]:
    """(apex-height count, touchdown angles [deg]) of the robustness outputs' viability grid.

    Examples
    --------
    >>> from segslip.sweep import SweepSpec
    >>> count, angles = robustness_grid(SweepSpec.create(options={"robustness": True}))
    >>> count, angles.size, float(angles[0]), float(angles[-1])
    (60, 81, -10.0, 70.0)
    """
    opts = spec.option_values
    low, high = ROBUSTNESS_SCAN["angles"]
    return int(opts["robustness_heights"]), np.linspace(low, high, int(opts["robustness_angles"]))


def robustness_outputs(spec, points: Sequence[Mapping[str, Any]], rows: np.ndarray,
                       data: Mapping[str, np.ndarray], *, viability: bool = True) -> dict[str, np.ndarray]:
    """The robustness of each ok design's gait (an ``OPTIONAL_COMPUTE`` function).

    For each point with a gait: the leg and ground built from its settings
    (``segslip.model.build_leg``/``build_ground``, as ``point_rows``), the gait's apex
    (the point's speed and height) and touchdown angle (the sweep's solution), then the
    steps (``ROBUSTNESS_SCAN``) and the viability kernel at the gait's energy on the
    spec's ``robustness_heights`` x ``robustness_angles`` grid.

    Parameters
    ----------
    spec : SweepSpec
    points : sequence of mapping
        Each point's settings.
    rows : numpy.ndarray
        Unused (the lossless map needs its own packing: ``packed_for(..., losses=False)``).
    data : mapping
        The points' standard outputs (``status``, ``touchdown_angle_deg``).
    viability : bool
        Also the kernel (False: the steps alone, NaN measure and fraction; the optimiser's
        ``min_step_down`` needs only the step).

    Returns
    -------
    dict of str to numpy.ndarray
        ``ROBUSTNESS_OUTPUTS``, NaN where the design has no gait.
    """
    status = np.asarray(data["status"])
    angles_deg = np.asarray(data["touchdown_angle_deg"], dtype=float)
    found = {name: np.full(len(points), fill_value(OPTIONAL_OUTPUTS[name].dtype)) for name in ROBUSTNESS_OUTPUTS}
    heights, angles = robustness_grid(spec)
    ground_names = tuple(options.defaults("ground"))
    grounds: dict = {}
    for i, values in enumerate(points):
        if int(status[i]) != st.OK:
            continue
        given = {"leg": spec.kind, **{k: v for k, v in values.items() if v is not None}}
        leg = build_leg(given)
        key = tuple(given.get(name) for name in ground_names)
        ground = grounds.get(key)
        if ground is None:
            ground = grounds[key] = build_ground(given)
        speed, height = float(values["speed"]), float(values["height"])
        down, up = gait_steps(leg, ground, DEFAULT_TOLERANCES, height, speed, float(angles_deg[i]),
                              ROBUSTNESS_SCAN["strides"], ROBUSTNESS_SCAN["step_tolerance"],
                              ROBUSTNESS_SCAN["step_down_limit"])
        found["max_step_down"][i] = down[0]
        found["max_step_up"][i] = up[0]
        if viability:
            energy = 0.5 * speed * speed + height  # as FixedPoint.energy
            measure, share = viability_at(leg, energy, height, ground, DEFAULT_TOLERANCES, heights, angles,
                                          parallel=False)
            found["viability_measure"][i] = measure
            found["viable_fraction"][i] = share
    return found
