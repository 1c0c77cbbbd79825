"""Every sweep point equals the per-point route, bit for bit, whatever the chunk size and
the number of workers.

Independent routes: (1) the compiled first-gait search run on that point alone
(``segslip.gaits.fixed_point_batch`` with one row, the leg built by
``segslip.RotationalKneeLeg`` from the point's values, not by the sweep's
point builder): the same floating-point operations on the same numbers, so no
tolerance; (2) the public ``segslip.fixed_point`` call at the point: the same status and
the same touchdown angle within 1e-9 deg (issue requirement; both run the same search
on the same stride, so they agree far closer).

The sweep evaluates no point from another's result (no warm start): a neighbour could
predict the interval of the first root, but proving that no smaller root exists needs
the scan and the failure-boundary probes below it, which is the search itself
(``segslip._core.firstgait``).
"""

import numpy as np
import pytest

import segslip
from segslip import gaits
from segslip.stride_map import DEFAULT_TOLERANCES, core_parameters
from segslip.sweep import SweepSpec, run_sweep

FIXED = {"damping_ratio": 0.1, "speed": 1.6, "height": 1.05}
RATIOS = [0.8, 1.0, 1.3]
# rotational knees: phi0 = 134-136 deg puts the gait within 1 deg of the hip_hits_ground
# boundary (tests/gaits/test_fast_fixed_point.py), 150 deg has no gait (docs/model.md)
KNEES = [100.0, 134.0, 136.0, 150.0]
# the per-point route's numbers compared bit for bit with the stored outputs
SOLVER_OUTPUTS = {"status": "status", "touchdown_angle": "touchdown_angle_deg", "eigenvalue": "eigenvalue",
                  "residual": "residual", "iterations": "iterations", "evaluations": "evaluations",
                  "n_solutions": "n_solutions"}


def _spec():
    # counted (count_solutions): n_solutions is among the outputs compared
    return SweepSpec.create("rotational-knee", fixed=FIXED, axes={"segment_ratio": RATIOS, "knee_angle": KNEES},
                            options={"count_solutions": True})


def _leg(ratio, knee):
    return segslip.RotationalKneeLeg(20.0, ratio, knee, damping_ratio=0.1)


@pytest.fixture(scope="module")
def per_point():
    """Each point solved alone: {output name: array of the grid's shape}."""
    shape = (len(RATIOS), len(KNEES))
    result = {name: np.empty(shape) for name in SOLVER_OUTPUTS.values()}
    for i, ratio in enumerate(RATIOS):
        for j, knee in enumerate(KNEES):
            p = core_parameters(_leg(ratio, knee), segslip.Ground(), DEFAULT_TOLERANCES, sensitivity=True)
            one = gaits.fixed_point_batch(p[None, :], np.array([1.6]), np.array([1.05]), parallel=False,
                                          count_solutions=True)
            ok = one["status"][0] == 0
            for key, name in SOLVER_OUTPUTS.items():
                value = float(one[key][0])
                if key == "touchdown_angle":
                    value = np.degrees(value)
                if not ok and key in ("touchdown_angle", "eigenvalue", "residual"):
                    value = np.nan  # the store's fill where status != ok
                result[name][i, j] = value
    return result


def test_the_plane_has_gaits_and_failures(per_point):
    """The cases cover both: points with a gait (some beside a failure boundary) and knees without one."""
    status = per_point["status"]
    assert (status == 0).any() and (status != 0).any()


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("chunk_size", [1, 7, 64, len(RATIOS) * len(KNEES)])
def test_sweep_equals_the_per_point_route(per_point, chunk_size, workers):
    data = run_sweep(_spec(), None, workers=workers, chunk_size=chunk_size, progress=False).dataset
    for name, expected in per_point.items():
        np.testing.assert_array_equal(data[name].values.astype(float), expected, err_msg=name)


def test_sweep_equals_single_fixed_point_calls(per_point):
    """The public single call: same status name, angle within 1e-9 deg (the issue's
    requirement; the same search on the same stride gives the same root)."""
    data = run_sweep(_spec(), None, workers=1, chunk_size=5, progress=False).dataset
    for i, ratio in enumerate(RATIOS):
        for j, knee in enumerate(KNEES):
            point = gaits.fixed_point(_leg(ratio, knee), speed=1.6, height=1.05)
            status = segslip.Status.from_code(int(data.status.values[i, j])).value
            assert status == point.status, (ratio, knee)
            if point.ok:
                assert abs(data.touchdown_angle_deg.values[i, j] - point.touchdown_angle_deg) <= 1e-9
