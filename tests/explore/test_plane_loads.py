"""The map's peak knee torque: the sweeps' compiled peak search (``peak_loads_array``)
on each cell's leg, checked against a brute-force scan of the leg's own torque law."""

import numpy as np
import pytest

from segslip.explore._plane import plane_from_dataset
from segslip.model import Status
from segslip.sweep import SweepSpec, run_sweep


@pytest.fixture(scope="module")
def small_plane():
    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": {"start": 0.6, "stop": 1.8, "num": 3},
                                                 "knee_angle": {"start": 80.0, "stop": 150.0, "num": 3}})
    return run_sweep(spec, workers=1).dataset


def test_peak_knee_torque_is_the_largest_torque_over_the_stance(small_plane):
    plane = plane_from_dataset(small_plane)
    data = small_plane.transpose("knee_angle", "segment_ratio")
    status = np.asarray(data["status"].values)
    checked = 0
    for row, angle in enumerate(plane.knee_angles):
        for column, ratio in enumerate(plane.segment_ratios):
            peak = plane.values["peak knee torque"][row, column]
            if status[row, column] != Status.OK.code:
                assert np.isnan(peak)
                continue
            leg = plane.controls.leg(float(ratio), float(angle))
            shortest = float(data["min_leg_length"].values[row, column])
            # the stance sweeps l over [shortest, 1]; 20,001 samples resolve the curve's
            # maximum to ~1e-8 relative (its second derivative is O(1) there)
            scanned = float(np.max(np.abs(leg.knee_torque(np.linspace(shortest, 1.0, 20001)))))
            assert peak >= scanned * (1.0 - 1e-12)  # the refined peak is never below a sample
            assert peak == pytest.approx(scanned, rel=1e-7)
            checked += 1
    assert checked >= 6


def test_a_stored_peak_is_used_as_it_is(small_plane):
    """A sweep with internal_loads stores peak_knee_torque; the map shows that variable
    (the same function on the same inputs) rather than computing it again."""
    stored = small_plane.assign(peak_knee_torque=small_plane["cost_of_locomotion"] * 0.0 + 7.0)
    plane = plane_from_dataset(stored)
    ok = np.isfinite(plane.values["e*"])
    assert np.all(plane.values["peak knee torque"][ok] == 7.0)
