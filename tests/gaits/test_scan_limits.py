"""Every count a gait call sizes its work by is checked up front (issue 22, item 11):
one ValueError naming the parameter and its valid range, from one validator, instead
of a numba SystemError (negative), a false "no gait" (0-2 points) or a hang (10^9).

Independent route: the bounds are read from ``segslip.gaits.LIMITS`` (the declaration),
not from the messages; the calls must fail before any stride runs, so each test is fast.
"""

import re

import pytest

import segslip
from segslip.gaits import LIMITS

LEG = segslip.StraightLeg(20.0)
CALLS = {
    "eigenvalue_map": lambda n: segslip.eigenvalue_map(LEG, [24.0], [1.6], scan_points=n),
    "stability_windows": lambda n: segslip.stability_windows(LEG, energy=2.33, scan_points=n),
    "fixed_point": lambda n: segslip.fixed_point(LEG, speed=1.6, height=1.05, scan_points=n),
}


@pytest.mark.parametrize("call", sorted(CALLS))
@pytest.mark.parametrize("value", [-5, 0, 1, 2, 10**9, 2.5, "9", True, None])
def test_scan_points_out_of_range(call, value):
    if value is None and call == "fixed_point":
        return  # None is fixed_point's own default (the first-gait search)
    pattern = rf"^scan_points must be an integer in \[3, {LIMITS['scan_points']}\], got {re.escape(repr(value))} "
    with pytest.raises(ValueError, match=pattern):
        CALLS[call](value)


def test_scipy_scan_has_its_own_smaller_cap():
    cap = LIMITS["scan_points_scipy"]
    assert cap < LIMITS["scan_points"]
    with pytest.raises(ValueError, match=rf"^scan_points must be an integer in \[3, {cap}\], got 20000 .*scipy"):
        segslip.fixed_point(LEG, speed=1.6, height=1.05, scan_points=20000, backend="scipy")


@pytest.mark.parametrize("value", [10**9, 1, -3, 3.0])
def test_family_max_points_capped_in_the_api(value):
    with pytest.raises(ValueError, match=rf"^max_points must be an integer in \[2, {LIMITS['max_points']}\]"):
        segslip.family(LEG, "speed", 1.5, 1.7, height=1.05, max_points=value)


def test_cli_max_points_cap_is_the_same_declaration():
    from segslip.cli._options import LIMITS as CLI_LIMITS
    assert CLI_LIMITS["max_points"].high == LIMITS["max_points"]
