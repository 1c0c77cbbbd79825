"""SI units <-> dimensionless (docs/model.md "Units")."""

import math

import segslip

import pytest

from segslip import Robot, StraightLeg, stride
from segslip.model import QUANTITIES

ROUNDING = 1e-15  # one multiplication and one division: a few ulps


def test_relative_stiffness_and_time_scale_closed_forms():
    robot = Robot(mass=80.0, leg_length=1.0, stiffness=20000.0)
    assert robot.relative_stiffness == pytest.approx(20000.0 * 1.0 / (80.0 * 9.81), rel=ROUNDING)
    assert robot.time_scale == pytest.approx(math.sqrt(1.0 / 9.81), rel=ROUNDING)
    assert robot.unit("speed") == pytest.approx(math.sqrt(9.81 * 1.0), rel=ROUNDING)
    assert robot.unit("power") == pytest.approx(80.0 * 9.81 * math.sqrt(9.81), rel=ROUNDING)
    # b* = b / m * sqrt(l0 / g)  (eq. 10)
    assert robot.from_si(300.0, "damping") == pytest.approx(300.0 / 80.0 * math.sqrt(1.0 / 9.81), rel=ROUNDING)
    # stiffness unit m g / l0: k in units of it is r
    assert robot.from_si(20000.0, "stiffness") == pytest.approx(robot.relative_stiffness, rel=ROUNDING)


@pytest.mark.parametrize("quantity", QUANTITIES)
def test_round_trips_are_exact_to_rounding(quantity):
    robot = Robot(mass=23.7, leg_length=0.43, stiffness=5100.0, gravity=9.80665)
    for value in (1e-3, 0.7, 12.5, 3e4):
        assert robot.to_si(robot.from_si(value, quantity), quantity) == pytest.approx(value, rel=4 * ROUNDING)


def test_robots_of_equal_r_run_the_same_dimensionless_stride_scaled():
    # two robots with the same r = k l0 / (m g) but different size: identical dimensionless
    # strides; SI times scale with sqrt(l0 / g), lengths with l0, energies with m g l0
    small = Robot(mass=20.0, leg_length=0.5, stiffness=20.0 * 20.0 * 9.81 / 0.5)
    large = Robot(mass=80.0, leg_length=1.2, stiffness=20.0 * 80.0 * 9.81 / 1.2)
    assert small.relative_stiffness == pytest.approx(large.relative_stiffness, rel=1e-14)
    leg = StraightLeg(small.relative_stiffness, damping_ratio=0.1)
    a = segslip.si_stride(small, 1.05 * 0.5, 1.6 * math.sqrt(9.81 * 0.5), 25.0, leg=leg)
    b = segslip.si_stride(large, 1.05 * 1.2, 1.6 * math.sqrt(9.81 * 1.2), 25.0, leg=leg)
    direct = stride(leg, 1.05, 1.6, 25.0)
    for result in (a, b):
        assert result["dimensionless"].apex_height == pytest.approx(direct.apex_height, abs=1e-12)
    ratio_time = math.sqrt(1.2 / 0.5)
    assert b["si"]["stance_time_s"] / a["si"]["stance_time_s"] == pytest.approx(ratio_time, rel=1e-10)
    assert b["si"]["stride_length_m"] / a["si"]["stride_length_m"] == pytest.approx(1.2 / 0.5, rel=1e-10)
    energy_ratio = (80.0 * 1.2) / (20.0 * 0.5)
    assert b["si"]["energy_per_stride_j"] / a["si"]["energy_per_stride_j"] == pytest.approx(energy_ratio, rel=1e-9)
    # specific resistance P/(m g v) is dimensionless: the same for both, and equals e*
    assert a["si"]["specific_resistance"] == pytest.approx(direct.cost_of_locomotion, rel=1e-9)
    si = a["si"]
    assert si["mean_power_w"] / (20.0 * 9.81 * si["mean_speed_mps"]) == pytest.approx(direct.cost_of_locomotion, rel=1e-9)


def test_robot_rejects_bad_values_and_mismatched_legs():
    with pytest.raises(ValueError, match="mass"):
        Robot(mass=0.0, leg_length=1.0, stiffness=1.0)
    with pytest.raises(ValueError, match="leg_length"):
        Robot(mass=1.0, leg_length=float("nan"), stiffness=1.0)
    with pytest.raises(ValueError, match="quantity"):
        Robot(1.0, 1.0, 1.0).unit("temperature")
    robot = Robot(mass=20.0, leg_length=0.5, stiffness=7848.0)
    with pytest.raises(ValueError, match="touchdown stiffness"):
        segslip.si_stride(robot, 0.5, 2.0, 25.0, leg=StraightLeg(5.0))
