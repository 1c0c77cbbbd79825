"""SI units <-> dimensionless (docs/model.md "Units")."""

import math

import segslip

import pytest

from segslip import Robot, StraightLeg, stride

ROUNDING = 1e-15  # one multiplication and one division: a few ulps


def test_relative_stiffness_and_time_scale_closed_forms():
    """Route: eqs. 7-10 written out in the test (r = k l0/(m g), s = sqrt(l0/g), ...)."""
    robot = Robot(mass=80.0, leg_length=1.0, stiffness=20000.0)
    assert robot.relative_stiffness == pytest.approx(20000.0 * 1.0 / (80.0 * 9.81), rel=ROUNDING)
    assert robot.time_scale == pytest.approx(math.sqrt(1.0 / 9.81), rel=ROUNDING)
    assert robot.unit("speed") == pytest.approx(math.sqrt(9.81 * 1.0), rel=ROUNDING)
    assert robot.unit("power") == pytest.approx(80.0 * 9.81 * math.sqrt(9.81), rel=ROUNDING)
    # b* = b / m * sqrt(l0 / g)  (eq. 10)
    assert robot.from_si(300.0, "damping") == pytest.approx(300.0 / 80.0 * math.sqrt(1.0 / 9.81), rel=ROUNDING)
    # stiffness unit m g / l0: k in units of it is r
    assert robot.from_si(20000.0, "stiffness") == pytest.approx(robot.relative_stiffness, rel=ROUNDING)


MOON = 1.62  # m/s^2: a gravity other than the default, so g enters every check


def test_si_units_are_the_physical_quantities_of_the_robot():
    """Route: each SI quantity from its physical definition for a robot on the Moon, by
    hand in the test: a spring of k N/m deflected d metres pushes with k d newtons; a
    torque is a force times a length; a rotational stiffness is a torque per radian; a
    mass-spring oscillates at sqrt(k/m); kinetic energy is m v^2 / 2; power is energy
    per time. (No round trip through the converter.)"""
    mass, length, k = 23.7, 0.43, 5100.0
    robot = Robot(mass=mass, leg_length=length, stiffness=k, gravity=MOON)
    r = robot.relative_stiffness
    assert r == pytest.approx(k * length / (mass * MOON), rel=ROUNDING)
    deflection = 0.02  # m
    dimensionless_force = r * (deflection / length)  # F* = r (1 - l), l = 1 - d/l0
    assert robot.to_si(dimensionless_force, "force") == pytest.approx(k * deflection, rel=4 * ROUNDING)
    assert robot.to_si(dimensionless_force, "torque") == pytest.approx(k * deflection * length, rel=4 * ROUNDING)
    # a knee spring of c N m/rad twisted 0.1 rad exerts 0.1 c N m: c* = c / (m g l0)
    c_si = 150.0
    c_star = robot.from_si(c_si, "rotational_stiffness")
    assert c_star == pytest.approx(c_si / (mass * MOON * length), rel=ROUNDING)
    assert robot.to_si(c_star * 0.1, "torque") == pytest.approx(0.1 * c_si, rel=4 * ROUNDING)
    # the dimensionless angular frequency sqrt(r) is sqrt(k/m) rad/s in SI
    assert 1.0 / robot.to_si(1.0 / math.sqrt(r), "time") == pytest.approx(math.sqrt(k / mass), rel=4 * ROUNDING)
    speed = 1.3  # m/s
    kinetic = 0.5 * robot.from_si(speed, "speed") ** 2
    assert robot.to_si(kinetic, "energy") == pytest.approx(0.5 * mass * speed**2, rel=4 * ROUNDING)
    assert robot.to_si(kinetic, "power") == pytest.approx(0.5 * mass * speed**2 / robot.time_scale, rel=4 * ROUNDING)
    assert robot.to_si(1.0, "acceleration") == MOON
    # b* = b / m * sqrt(l0 / g) (eq. 10), and zeta from b* = 2 zeta sqrt(r)
    b = 40.0
    assert robot.from_si(b, "damping") == pytest.approx(b / mass * math.sqrt(length / MOON), rel=4 * ROUNDING)
    assert robot.damping_ratio_of(b) == pytest.approx(b / (2.0 * math.sqrt(k * mass)), rel=4 * ROUNDING)


def test_si_stride_with_another_gravity_against_the_independent_model():
    """Route: ``independent_stride`` (tests/conftest.py) gives the dimensionless stride;
    the SI numbers are then formed by hand from m, l0 and g = 1.62 (times in sqrt(l0/g),
    energies in m g l0, power = energy per stride time)."""
    from conftest import independent_stride

    mass, length = 30.0, 0.6
    robot = Robot(mass=mass, leg_length=length, stiffness=20.0 * mass * MOON / length, gravity=MOON)
    leg = StraightLeg(robot.relative_stiffness, damping_ratio=0.1)
    height_m, speed_mps = 1.05 * length, 1.6 * math.sqrt(MOON * length)
    result = segslip.si_stride(robot, height_m, speed_mps, 25.0, leg=leg)["si"]
    expected = independent_stride(leg, 1.05, 1.6, 25.0)
    seconds = math.sqrt(length / MOON)
    energy = expected["leg_loss"] + expected["ground_loss"]
    # independent model agrees to ~1e-12 on times and lengths, ~1e-9 on losses
    assert result["stance_time_s"] == pytest.approx(expected["stance_time"] * seconds, rel=1e-10)
    assert result["stride_length_m"] == pytest.approx(expected["stride_length"] * length, rel=1e-10)
    assert result["mean_speed_mps"] == pytest.approx(expected["mean_speed"] * math.sqrt(MOON * length), rel=1e-10)
    assert result["peak_force_n"] == pytest.approx(expected["peak_force"] * mass * MOON, rel=1e-8)
    assert result["energy_per_stride_j"] == pytest.approx(energy * mass * MOON * length, rel=1e-7)
    power = energy * mass * MOON * length / (expected["stride_time"] * seconds)
    assert result["mean_power_w"] == pytest.approx(power, rel=1e-7)
    # specific resistance P / (m g v) (eq. 16) from the SI numbers, against e* of the model
    assert power / (mass * MOON * result["mean_speed_mps"]) == pytest.approx(expected["cost_of_locomotion"], rel=1e-7)


def test_robots_of_equal_r_run_the_same_dimensionless_stride_scaled():
    """Route: dynamic similarity: robots of equal r share one dimensionless stride, so SI
    ratios between them are the ratios of their unit scales, formed in the test."""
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
    """Route: constructed invalid inputs; the error names the parameter."""
    with pytest.raises(ValueError, match="mass"):
        Robot(mass=0.0, leg_length=1.0, stiffness=1.0)
    with pytest.raises(ValueError, match="leg_length"):
        Robot(mass=1.0, leg_length=float("nan"), stiffness=1.0)
    with pytest.raises(ValueError, match="quantity"):
        Robot(1.0, 1.0, 1.0).unit("temperature")
    robot = Robot(mass=20.0, leg_length=0.5, stiffness=7848.0)
    with pytest.raises(ValueError, match="touchdown stiffness"):
        segslip.si_stride(robot, 0.5, 2.0, 25.0, leg=StraightLeg(5.0))


def test_robot_takes_the_settings_names_and_keeps_the_old_keyword():
    """Route: the names of ``segslip.model.options.ROBOT_SETTINGS`` (what the CLI flags and
    the spec's ``[robot]`` keys are built from) against Robot's keywords; the alias gives
    an equal robot, and giving both names, or neither, is refused naming them."""
    from segslip.model.options import ROBOT_SETTINGS

    values = {"mass": 12.0, "leg_length": 0.45, "leg_stiffness": 9000.0, "gravity": 9.81}
    robot = Robot(**{name: values[name] for name in ROBOT_SETTINGS})
    assert robot.settings() == values
    assert Robot(mass=12.0, leg_length=0.45, stiffness=9000.0) == robot
    assert robot.stiffness == robot.leg_stiffness == 9000.0
    assert robot.relative_stiffness == 9000.0 * 0.45 / (12.0 * 9.81)  # eq. 8, the same operations
    # a missing or doubled value is a bad value, refused as every other is (ValueError, one line)
    with pytest.raises(ValueError, match="leg_stiffness or its alias stiffness"):
        Robot(12.0, 0.45, leg_stiffness=9000.0, stiffness=9000.0)
    with pytest.raises(ValueError, match="leg_stiffness"):
        Robot(12.0, 0.45)
    with pytest.raises(ValueError, match="leg_stiffness"):
        Robot(12.0, 0.45, leg_stiffness=-1.0)
