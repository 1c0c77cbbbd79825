"""Shared fixtures. Warnings raised by segslip itself are errors (pyproject filterwarnings)."""

import math

import pytest

import segslip


def total_energy(apex_height: float, apex_speed: float) -> float:
    """Mechanical energy at an apex, E = xd^2/2 + y (docs/model.md "Return map")."""
    return 0.5 * apex_speed**2 + apex_height


@pytest.fixture(params=["straight", "linear-knee", "rotational-knee"])
def any_leg(request):
    """One leg of each kind, at a running gait that completes (r = 20)."""
    if request.param == "straight":
        return segslip.StraightLeg(20.0, damping_ratio=0.1)
    if request.param == "linear-knee":
        return segslip.LinearKneeLeg(20.0, 1.3, 100.0, attachment=(0.3, 0.7), damping_ratio=0.1)
    return segslip.RotationalKneeLeg(20.0, 0.8, 100.0, damping_ratio=0.1)


RUNNING_APEX = {"height": 1.05, "speed": 1.6, "touchdown_angle": 25.0}
DEG = math.pi / 180.0
