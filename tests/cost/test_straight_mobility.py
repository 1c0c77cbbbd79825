"""A straight leg has no mobility under every option (eq. 18 needs two segments).

Route: the definition itself. A straight leg's thigh and shank are NaN, so omega is
undefined (NaN in arrays, None for one gait) wherever it is taken; the core's stance
integral of a straight leg is 0, which once leaked through as omega = 0."""

import numpy as np
import pytest

import segslip
from segslip.cost import OMEGA_AT, OMEGA_UNITS, mobility_array


@pytest.mark.parametrize("omega_at", OMEGA_AT)
@pytest.mark.parametrize("omega_units", OMEGA_UNITS)
def test_straight_leg_mobility_is_undefined(omega_at, omega_units):
    data = {"thigh_length": np.array([np.nan]), "shank_length": np.array([np.nan]), "status": np.array([0]),
            "min_leg_length": np.array([0.9]), "stance_mobility_integral": np.array([0.0]),
            "stance_time": np.array([0.3])}
    assert np.isnan(mobility_array(data, np.array([np.nan]), omega_at, omega_units)).all()
    leg = segslip.StraightLeg()
    gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
    assert segslip.mobility_of(leg, gait, omega_at, omega_units) is None
