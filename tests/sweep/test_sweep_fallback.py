"""A sweep equals per-point ``fixed_point`` also where ``fixed_point`` falls back on the
thorough search (its first-gait search converges on no gait there).

Independent route: the public ``segslip.fixed_point`` call at each point, the leg built
by ``segslip.LinearKneeLeg`` from the point's values (not by the sweep's point builder),
its result built by the per-point Python route; compared bit for bit (the same compiled
searches with the same arguments on the same numbers), whatever the chunk size.
"""

import math

import numpy as np
import pytest

import segslip
from segslip.sweep import SweepSpec, run_sweep

# the study's linear knee plane with the knee normalisation (segslip.studies.paper): at
# lambda = 1.7329 the first-gait search finds no gait at phi0 = 115 deg where the thorough
# search does, the thorough search ends not_converged at 140 deg, the first-gait search
# answers at 110 deg, and lambda = 1 has no gait (tests/gaits/test_batch_fallback.py)
FIXED = {"stiffness": 20.0, "p1": 0.3, "p2": 0.6, "damping_ratio": 0.1, "normalization": "knee",
         "speed": 1.6, "height": 1.05}
RATIOS = [1.0, 1.732862107887866]
KNEES = [110.0, 115.0, 140.0]
GAIT_OUTPUTS = ("touchdown_angle_deg", "eigenvalue", "residual")
STRIDE_OUTPUTS = ("leg_loss", "stride_length", "stride_time", "peak_force", "apex_height", "apex_speed")


def _spec():
    # counted (count_solutions): the stored n_solutions is compared with fixed_point's count
    return SweepSpec.create("linear-knee", fixed=FIXED, axes={"segment_ratio": RATIOS, "knee_angle": KNEES},
                            options={"count_solutions": True})


@pytest.fixture(scope="module")
def singles():
    """fixed_point at each point, indexed like the grid."""
    return {(i, j): segslip.fixed_point(segslip.LinearKneeLeg(20.0, ratio, knee, attachment=(0.3, 0.6),
                                                              damping_ratio=0.1, normalization="knee"),
                                        speed=1.6, height=1.05, count_solutions=True)
            for i, ratio in enumerate(RATIOS) for j, knee in enumerate(KNEES)}


def test_the_plane_has_a_gait_only_the_thorough_search_finds(singles):
    """Premise: fixed_point answers one point by its first-gait search, one by its
    thorough fallback with a gait, one with not_converged, and the lambda = 1 points
    with no gait."""
    assert singles[(1, 0)].ok and singles[(1, 0)].options.get("search") == "first"
    assert singles[(1, 1)].ok and singles[(1, 1)].options.get("search") != "first"
    assert singles[(1, 2)].status == "not_converged"
    assert all(singles[(0, j)].status == "no_fixed_point" for j in range(len(KNEES)))


@pytest.mark.parametrize("chunk_size", [1, 3])
def test_sweep_points_equal_fixed_point_including_its_fallback(singles, chunk_size):
    """Every stored point: the status, the gait (NaN where the status is not ok, the
    store's fill), its counts and its stride equal fixed_point's, bit for bit."""
    data = run_sweep(_spec(), None, workers=1, chunk_size=chunk_size, progress=False).dataset
    for (i, j), single in singles.items():
        point = data.isel(segment_ratio=i, knee_angle=j)
        assert segslip.Status.from_code(int(point.status)).value == single.status
        assert int(point.n_solutions) == single.n_solutions and int(point.iterations) == single.iterations
        for name in GAIT_OUTPUTS + STRIDE_OUTPUTS:
            got = float(point[name])
            if not single.ok:
                assert math.isnan(got), name
            else:
                assert got == getattr(single if name in GAIT_OUTPUTS else single.stride, name), (name, i, j)
