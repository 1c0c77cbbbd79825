"""Rows C1-C3 of docs/validation.md: design under a robot's limits (docs/model.md
"Constraints in design").

Independent routes: an O(n^2) dominance check written here over every cell (the front);
the store filtered here by its own numbers and eq. 19 recomputed here over the cells that
pass, then the refined optimum's knee torque from ``segslip.fixed_point`` and
``segslip.cost.peak_knee_torque`` on a leg built here (a limit); a robot whose units are
powers of two, so a limit in N m and a torque times its unit compare exactly (SI).
"""

from __future__ import annotations

import numpy as np
import pytest

import segslip
from _page import check_row
from segslip.sweep import SweepSpec, optimize, pareto_front, run_sweep

FIXED = {"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1, "speed": 1.5803, "height": 1.05}
AXES = {"segment_ratio": {"start": 0.5, "stop": 2.0, "num": 20, "scale": "log"},
        "knee_angle": {"start": 80.0, "stop": 150.0, "num": 20}}


@pytest.fixture(scope="module")
def plane():
    spec = SweepSpec.create(fixed={**FIXED, "stiffness": 20.0}, axes=AXES, options={"internal_loads": True})
    return spec, run_sweep(spec, workers=1, progress=False).dataset


def test_front_against_a_dominance_check(plane):
    """C1: the front in e*, mobility and knee torque, cell for cell."""
    spec, data = plane
    columns = np.stack([data.cost_of_locomotion.values.ravel(), -data.mobility.values.ravel(),
                        data.peak_knee_torque.values.ravel()], axis=1)
    cells = np.flatnonzero(np.all(np.isfinite(columns), axis=1))
    values = columns[cells]
    mine = set()
    for a in range(len(values)):
        if not any(np.all(values[b] <= values[a]) and np.any(values[b] < values[a]) for b in range(len(values))
                   if b != a):
            mine.add(int(cells[a]))
    ratios, angles = list(spec.axes[0].values), list(spec.axes[1].values)
    front = {ratios.index(row["segment_ratio"]) * len(angles) + angles.index(row["knee_angle"])
             for row in pareto_front(data, "cost,mobility,knee_torque").rows}
    check_row("C1", len(front), len(cells), len(front ^ mine))


def test_a_knee_torque_limit_against_filtering(plane):
    """C2: under max_knee_torque = the plane's median peak, the optimiser's best cell is
    the best PI cell among those the test's own filter keeps, and the refined optimum's
    torque (public calls) is within the limit."""
    spec, data = plane
    torque = data.peak_knee_torque.values
    limit = float(np.nanmedian(torque))
    keep = torque <= limit
    cost = np.where(keep, data.cost_of_locomotion.values, np.nan)
    omega = np.where(keep, data.mobility.values, np.nan)
    index = -omega / np.nanmax(omega) + cost / np.nanmin(cost)  # eq. 19, signed, default weights
    i, j = np.unravel_index(int(np.nanargmin(index)), index.shape)
    found = optimize(spec, workers=1, max_knee_torque=limit)
    same = found.grid_parameters == {"segment_ratio": spec.axes[0].values[i], "knee_angle": spec.axes[1].values[j]}
    leg = segslip.LinearKneeLeg(20.0, found.parameters["segment_ratio"], found.parameters["knee_angle"],
                                attachment=(0.3, 0.6), damping_ratio=0.1)
    peak = segslip.cost.peak_knee_torque(leg, segslip.fixed_point(leg, speed=FIXED["speed"], height=FIXED["height"]))
    check_row("C2", int(not same), max(peak / limit - 1.0, 0.0))


def test_a_limit_in_si_excludes_exactly_by_the_unit():
    """C3: a 2 kg, 0.5 m robot in g = 8 m/s^2 (m g l0 = 8 N m) and a limit in N m: the
    cells the index leaves out are those whose torque times 8 exceeds it."""
    robot = segslip.Robot(mass=2.0, leg_length=0.5, leg_stiffness=640.0, gravity=8.0)  # r = 640 * 0.5 / 16 = 20
    probe = run_sweep(SweepSpec.create(fixed=FIXED, axes=AXES, robot=robot, options={"internal_loads": True}),
                      workers=1, progress=False).dataset
    limit = 8.0 * float(np.nanmedian(probe.peak_knee_torque.values))
    limited = run_sweep(SweepSpec.create(fixed=FIXED, axes=AXES, robot=robot,
                                         options={"max_knee_torque_nm": limit}), workers=1, progress=False).dataset
    torque = probe.peak_knee_torque.values
    over = torque * 8.0 > limit
    differ = int(np.sum(np.isnan(limited.performance_index.values) != (over | ~np.isfinite(torque))))
    check_row("C3", int(over.sum()), differ)
