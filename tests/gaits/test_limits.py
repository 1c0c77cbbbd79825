"""Bounds on the work one gait call may ask for: refused up front by name, before any
array is allocated (issue: ``scan_points=100000`` ran past 30 s, ``step=1e-9`` asked for
656 GiB). Route: the limit is read from ``segslip.gaits.LIMITS`` and the request is
sized in the test from its own arithmetic."""

import pytest

import segslip
from segslip.gaits import LIMITS, fixed_point, stability_windows


def test_scan_points_over_the_limit_are_refused_by_name():
    with pytest.raises(ValueError, match=r"scan_points .*20000.*LIMITS\['scan_points'\]"):
        fixed_point(segslip.StraightLeg(), speed=1.6, height=1.05, scan_points=LIMITS["scan_points"] + 1)


def test_stability_step_too_fine_is_refused_before_allocation():
    step = 1e-9
    angles = round((89.0 - 1.0) / step) + 1  # 8.8e10 angles: ~650 GiB of roots if allocated
    assert angles > LIMITS["stability_angles"]
    with pytest.raises(ValueError, match=r"step 1e-09 .*stability_angles"):
        stability_windows(segslip.StraightLeg(), speed=1.6, height=1.05, step=step)


def test_sample_counts_over_the_limit_are_refused_by_name():
    """Route: the limit read from ``segslip.model.validate.MAX_SAMPLES``."""
    from segslip.cost import peak_internal_forces
    from segslip.model import validate

    leg = segslip.LinearKneeLeg()
    gait = fixed_point(leg, speed=1.6, height=1.05)
    with pytest.raises(ValueError, match="samples must be in"):
        peak_internal_forces(leg, gait, samples=validate.MAX_SAMPLES + 1)
    with pytest.raises(ValueError, match="num must be in"):
        leg.force_length_curve(num=10**12)
