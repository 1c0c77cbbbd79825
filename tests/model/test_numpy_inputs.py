"""numpy scalars, bools and arrays are handled like their Python twins, and every
refusal names its parameter (issue: ``np.bool_(True)`` was taken as 1.0 where ``True``
is refused; arrays raised "only 0-dimensional arrays" naming nothing).

Route: each numpy value is compared with its Python twin through the same call."""

import numpy as np
import pytest

import segslip


@pytest.mark.parametrize("python, numpy_value", [(True, np.bool_(True)), (False, np.False_)])
def test_numpy_bools_are_refused_like_python_bools(python, numpy_value):
    for value in (python, numpy_value):
        with pytest.raises(ValueError, match="stiffness must be a real number"):
            segslip.StraightLeg(value)
        with pytest.raises(ValueError, match="height must be a real number"):
            segslip.stride(segslip.StraightLeg(), value, 1.6, 25.0)


def test_numpy_scalars_equal_their_python_twins():
    twin = segslip.stride(segslip.StraightLeg(np.float32(20.0)), np.array(1.05), np.float64(1.6), np.int64(25))
    plain = segslip.stride(segslip.StraightLeg(20.0), 1.05, 1.6, 25.0)
    assert twin.apex_height == plain.apex_height and twin.apex_speed == plain.apex_speed


def test_arrays_are_refused_by_name():
    with pytest.raises(ValueError, match=r"height must be a single real number, got an array of shape \(2,\)"):
        segslip.stride(segslip.StraightLeg(), np.array([1.0, 1.1]), 1.6, 25.0)


def test_switches_take_only_bools_and_functions_only_legs():
    with pytest.raises(ValueError, match="jacobian must be true or false"):
        segslip.stride(segslip.StraightLeg(), 1.05, 1.6, 25.0, jacobian="yes")
    assert segslip.stride(segslip.StraightLeg(), 1.05, 1.6, 25.0, jacobian=np.True_).jacobian is not None
    with pytest.raises(ValueError, match="leg must be"):
        segslip.mobility_of(None, None)
