"""Every number a stride reports against an independent derivation of the same stride.

Independent route (tests/conftest.py ``independent_stride``): docs/model.md's force laws,
normalisation, damping rules and ground constants re-derived in the test from the leg's
input parameters; scipy's ``solve_ivp`` (DOP853, rtol 1e-12) on the test's own stance
equations; the deepest compression as a scipy event at the radial-velocity zero
crossing; the peak force from a 20001-sample scan of F(l(t)) refined by a bounded
search; the losses and the stance mobility integral as ``scipy.integrate.quad`` of the
damper power (and of l1 l2 sin phi) along the dense trajectory; the ground as its own
ODE driven by F(t). No segslip function computes any expected value here.
"""

import math

import pytest
from conftest import RUNNING_APEX, independent_stride

from segslip import Ground, LinearKneeLeg, RotationalKneeLeg, StraightLeg, stride

# Both sides integrate the hip to ~1e-11 (compiled rtol 1e-11, scipy 1e-12): the apex,
# times and lengths agree to ~1e-12; 1e-9 leaves margin over legs and gaits.
STATE_TOL = 1e-9
# Loss integrals are error-controlled at loss_rtol = 1e-9 in the compiled core (measured
# differences <= 2e-9 relative); 1e-7 relative leaves margin.
LOSS_RTOL = 1e-7
# The energy left in the ground at liftoff is a residual ~5 % of the ground loss; its
# error is bounded relative to that loss (measured <= 1e-9 of it).
STORED_TOL_OF_GROUND_LOSS = 1e-7

EXACT_KEYS = ("apex_height", "apex_speed", "stance_time", "fall_time", "rise_time", "stride_time",
              "stride_length", "mean_speed", "min_leg_length")
LOSS_KEYS = ("leg_loss", "ground_damping_loss", "ground_work", "ground_loss", "cost_of_locomotion")

LEGS = {
    "straight": StraightLeg(20.0, damping_ratio=0.1),
    "straight-direct": StraightLeg(14.0, damping="direct", damper=0.9),
    "linear": LinearKneeLeg(20.0, 1.3, 100.0, attachment=(0.3, 0.7), damping_ratio=0.1),
    "linear-knee-norm": LinearKneeLeg(60.0, 0.8, 115.0, attachment=(0.6, 0.9), damping_ratio=0.15,
                                      normalization="knee"),
    "linear-knee-damping": LinearKneeLeg(25.0, 1.0, 110.0, attachment=(0.9, 0.4), damping_ratio=0.2,
                                         damping="knee"),
    "linear-direct": LinearKneeLeg(20.0, 1.1, 105.0, attachment=(0.5, 0.8), damping="direct", damper=3.0),
    "rotational": RotationalKneeLeg(20.0, 0.8, 100.0, damping_ratio=0.1),
    "rotational-knee-norm": RotationalKneeLeg(6.0, 1.2, 120.0, damping_ratio=0.1, normalization="knee"),
    "rotational-knee-damping": RotationalKneeLeg(30.0, 1.0, 95.0, damping_ratio=0.1, damping="knee"),
    "rotational-direct": RotationalKneeLeg(20.0, 1.0, 105.0, damping="direct", damper=0.05),
}
GROUNDS = {"default": None, "soft-lightly-damped": Ground(20.0, 0.2), "stiff-returned": Ground(400.0, 0.9, "returned")}


def _compare(leg, apex, ground):
    result = stride(leg, apex["height"], apex["speed"], apex["touchdown_angle"], ground)
    assert result.ok, result.reason
    expected = independent_stride(leg, apex["height"], apex["speed"], apex["touchdown_angle"], ground)
    for key in EXACT_KEYS:
        assert getattr(result, key) == pytest.approx(expected[key], rel=0, abs=STATE_TOL), key
    # F(l) has slope -r at most ~60 here, and l_min agrees to 1e-9: F to ~1e-7 absolute
    assert result.peak_force == pytest.approx(expected["peak_force"], rel=1e-8, abs=1e-7)
    for key in LOSS_KEYS:
        assert getattr(result, key) == pytest.approx(expected[key], rel=LOSS_RTOL, abs=1e-15), key
    assert abs(result.ground_stored - expected["ground_stored"]) <= STORED_TOL_OF_GROUND_LOSS * expected["ground_loss"]
    if leg.kind == "straight":
        assert result.min_knee_angle_deg is None and result.stance_mobility_integral is None
    else:
        # acos is well conditioned away from 0 and 180 deg: l_min to 1e-9 gives phi to ~1e-7 deg
        assert result.min_knee_angle_deg == pytest.approx(expected["min_knee_angle_deg"], abs=1e-6)
        assert result.stance_mobility_integral == pytest.approx(expected["stance_mobility_integral"], rel=LOSS_RTOL)
    return result, expected


@pytest.mark.parametrize("name", LEGS)
def test_stride_outputs_equal_the_independent_model(name):
    """Route: ``independent_stride`` (module docstring) for every leg kind and every
    normalisation and damping rule, at the shared running apex."""
    _compare(LEGS[name], RUNNING_APEX, None)


@pytest.mark.parametrize("ground", GROUNDS)
@pytest.mark.parametrize("name", ["straight", "linear", "rotational"])
def test_ground_options_reach_the_losses(name, ground):
    """Route: ``independent_stride`` with rg = ratio r and bg* = 2 zeta_g sqrt(rg)
    computed in the test, for non-default ground stiffness, damping and storage."""
    _compare(LEGS[name], {"height": 1.1, "speed": 2.0, "touchdown_angle": 28.0}, GROUNDS[ground])


def test_min_leg_length_is_the_radial_velocity_zero():
    """Route: the scipy event l_dot = 0 of ``independent_stride`` locates the deepest
    compression; the trajectory's dense samples never go below it either (and one
    within 1e-6 of it exists, since samples are ~1e-3 apart in time and l_dot = 0 there)."""
    leg = LEGS["linear"]
    result = stride(leg, **RUNNING_APEX, trajectory=True)
    expected = independent_stride(leg, **RUNNING_APEX)
    assert result.min_leg_length == pytest.approx(expected["min_leg_length"], abs=STATE_TOL)
    samples = result.trajectory["leg_length"][result.trajectory["stance"]]
    assert samples.min() >= expected["min_leg_length"] - STATE_TOL
    assert samples.min() - expected["min_leg_length"] < 1e-5  # (dt ~ 3e-3)^2 * l'' / 2 with l'' ~ 10
    # the knee angle there, by the law of cosines in the test (acos conditioning: 1e-6 deg)
    l1, l2 = leg.segment_lengths
    phi = math.degrees(math.acos((l1**2 + l2**2 - expected["min_leg_length"] ** 2) / (2 * l1 * l2)))
    assert result.min_knee_angle_deg == pytest.approx(phi, abs=1e-6)


def test_scipy_backend_reports_the_same_derived_outputs():
    """Route: ``independent_stride`` again, now for the scipy backend's peak force, minimum
    leg length and knee angle, stride length and mobility integral (outputs the backend
    comparison did not cover)."""
    leg = LEGS["rotational"]
    result = stride(leg, **RUNNING_APEX, backend="scipy")
    expected = independent_stride(leg, **RUNNING_APEX)
    for key in ("min_leg_length", "stride_length"):
        assert getattr(result, key) == pytest.approx(expected[key], abs=STATE_TOL), key
    assert result.peak_force == pytest.approx(expected["peak_force"], rel=1e-8)
    assert result.min_knee_angle_deg == pytest.approx(expected["min_knee_angle_deg"], abs=1e-6)
    assert result.stance_mobility_integral == pytest.approx(expected["stance_mobility_integral"], rel=LOSS_RTOL)
