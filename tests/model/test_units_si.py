"""A robot from its settings, a gait in SI converted once, results and designs in SI
(segslip.model.units: robot_from_settings, model_values, si_companions, design_in_si).

Independent routes: closed forms in SI written here from docs/model.md ("Units",
"Stiffness normalisation", "Dampers"): a straight leg's damper b = 2 zeta sqrt(k m); the
rotational knee spring c = k (l1 l2 sin phi0 / l0)^2 (its touchdown stiffness is k), its
reflected damper beta = 2 zeta sqrt(k m) (l1 l2 sin phi0 / l0)^2 (dphi/dl = l/(l1 l2 sin phi));
any knee leg under the reflected rule has damper / spring = 2 zeta sqrt(m / k), whatever
its geometry.
"""

import math

import pytest

from segslip.model import (LinearKneeLeg, Robot, RotationalKneeLeg, StraightLeg, design_in_si, model_values,
                           robot_from_settings, si_companions)

MASS, LENGTH, K, ZETA = 20.0, 0.5, 7848.0, 0.1
ROBOT = Robot(MASS, LENGTH, K)
R = ROBOT.relative_stiffness
# a closed form and segslip's unit arithmetic each round a few times: 1e-13 relative is
# far above that (~1e-15) and far below any modelling difference
RTOL = 1e-13


def test_straight_leg_in_si_is_the_robots_spring_and_its_damper_closed_form():
    """The straight leg's spring is k again; its damper b = 2 zeta sqrt(k m)."""
    design = design_in_si(ROBOT, StraightLeg(R, damping_ratio=ZETA))
    assert set(design) == {"leg_spring_n_per_m", "leg_damper_ns_per_m"}
    assert math.isclose(design["leg_spring_n_per_m"], K, rel_tol=RTOL)
    assert math.isclose(design["leg_damper_ns_per_m"], 2 * ZETA * math.sqrt(K * MASS), rel_tol=RTOL)


def test_rotational_knee_in_si_closed_forms():
    """c = k (l1 l2 sin phi0 / l0)^2 [N m/rad] and beta = 2 zeta sqrt(k m) (same lever)^2
    [N m s/rad], the segment lengths in mm from the leg's own fractions of l0."""
    leg = RotationalKneeLeg(R, 1.3, 115.0, damping_ratio=ZETA)
    design = design_in_si(ROBOT, leg)
    l1, l2 = (x * LENGTH for x in leg.segment_lengths)
    lever = (l1 * l2 * math.sin(math.radians(115.0)) / LENGTH) ** 2
    assert math.isclose(design["knee_spring_nm_per_rad"], K * lever, rel_tol=RTOL)
    assert math.isclose(design["knee_damper_nms_per_rad"], 2 * ZETA * math.sqrt(K * MASS) * lever, rel_tol=RTOL)
    assert math.isclose(design["thigh_mm"], l1 * 1000.0, rel_tol=RTOL)
    assert math.isclose(design["thigh_mm"] / design["shank_mm"], 1.3, rel_tol=RTOL)


@pytest.mark.parametrize("ratio,knee,attachment", [(1.0, 110.0, (0.3, 0.6)), (0.7, 85.0, (0.8, 0.2))])
def test_linear_knee_damper_over_spring_is_independent_of_geometry(ratio, knee, attachment):
    """Reflected rule: b_k / k_k = 2 zeta sqrt(m / k) [s] for any geometry; spring ends
    are p1 l1 and p2 l2 from the knee, in mm."""
    leg = LinearKneeLeg(R, ratio, knee, attachment=attachment, damping_ratio=ZETA)
    design = design_in_si(ROBOT, leg)
    assert math.isclose(design["knee_damper_ns_per_m"] / design["knee_spring_n_per_m"],
                        2 * ZETA * math.sqrt(MASS / K), rel_tol=RTOL)
    assert math.isclose(design["spring_thigh_end_mm"], attachment[0] * design["thigh_mm"], rel_tol=RTOL)
    assert math.isclose(design["spring_shank_end_mm"], attachment[1] * design["shank_mm"], rel_tol=RTOL)


def test_si_companions_of_a_stride_dictionary():
    """Each companion is its value times the unit from the definitions; None stays None
    (a failed stride); energy per stride and mean power follow the losses."""
    values = {"stride_time": 1.7, "stride_length": 2.7, "peak_force": 4.4, "leg_loss": 0.4, "ground_loss": 0.01,
              "apex_speed": None}
    out = si_companions(ROBOT, values)
    assert math.isclose(out["stride_time_s"], 1.7 * math.sqrt(LENGTH / 9.81), rel_tol=RTOL)
    assert math.isclose(out["stride_length_m"], 2.7 * LENGTH, rel_tol=RTOL)
    assert math.isclose(out["peak_force_n"], 4.4 * MASS * 9.81, rel_tol=RTOL)
    assert out["apex_speed_mps"] is None
    assert math.isclose(out["energy_per_stride_j"], 0.41 * MASS * 9.81 * LENGTH, rel_tol=RTOL)
    assert math.isclose(out["mean_power_w"], 0.41 / 1.7 * MASS * 9.81 * math.sqrt(9.81 * LENGTH), rel_tol=RTOL)


def test_model_values_converts_once_and_sets_r():
    """speed_mps / sqrt(g l0), height_m / l0, r = k l0 / (m g); the SI names and the
    robot's settings are not passed on."""
    robot = robot_from_settings({"mass": MASS, "leg_length": LENGTH, "leg_stiffness": K, "gravity": 9.81})
    assert robot == ROBOT
    out = model_values({"speed_mps": 3.5, "height_m": 0.525, "mass": MASS, "knee_angle": 100.0}, robot)
    assert set(out) == {"speed", "height", "stiffness", "knee_angle"}
    assert math.isclose(out["speed"], 3.5 / math.sqrt(9.81 * LENGTH), rel_tol=1e-15)
    assert math.isclose(out["stiffness"], K * LENGTH / (MASS * 9.81), rel_tol=1e-15)
    assert robot_from_settings({}) is None and model_values({"speed": 1.6}, None) == {"speed": 1.6}


@pytest.mark.parametrize("values,message", [
    ({"speed_mps": 3.5}, "speed_mps is in m/s and needs a robot"),
    ({"height": 1.0, "height_m": 0.5}, "give either height or height_m, not both"),
    ({"stiffness": 19.0}, "stiffness = 19 disagrees with the robot's leg_stiffness"),
    ({"leg": "rotational-knee", "normalization": "knee"}, "cannot give a rotational knee spring's own constant"),
])
def test_model_values_refuses_by_name(values, message):
    """Bad input names the settings involved."""
    robot = None if "speed_mps" in values else ROBOT
    with pytest.raises(ValueError, match=message):
        model_values(values, robot)
