"""Robustness of one gait (``segslip.robustness``, docs/model.md "Robustness of one gait").

Independent routes, none of them the function's own code:

* the steps against a loop of public ``segslip.stride`` calls (the apex map alone,
  ``losses=False``) written here, from the stepped apex: just inside ``max_step_down``
  (and ``max_step_up``) every one of the 50 strides completes; at the bracket's failed
  end and 2e-4 l0 beyond the bound the runner fails within 50 strides;
* ``steps_to_recover`` against the same loop from the 1 % higher apex, and against the
  eigenvalue's geometric decay, log(1e-6 / (0.01 h)) / log|eig|, to an order of magnitude;
* an unstable gait (the default straight leg's, eigenvalue 1.045) recovers never: inf;
* ``measure`` between the measures of ``segslip.viability`` at the grid heights around
  the gait's, ``viable_fraction`` its attribute;
* a request with no gait is a record with a status and a reason; bad input a ValueError
  naming the parameter and its valid range.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import segslip

GAIT = {"speed": 1.6, "height": 1.05}


@pytest.fixture(scope="module")
def linear_knee():
    return segslip.robustness(segslip.LinearKneeLeg(20.0), **GAIT, viability=False)


@pytest.fixture(scope="module")
def straight():
    return segslip.robustness(segslip.StraightLeg(20.0), **GAIT, viability=False)


def strides_completed(leg, height, speed, angle_deg, strides=50):
    """Strides completed from one apex, each from the apex the one before reached, by
    public ``segslip.stride`` calls."""
    for k in range(strides):
        result = segslip.stride(leg, height, speed, angle_deg, losses=False)
        if result.status != "ok" or not math.isfinite(result.apex_height):
            return k
        height, speed = result.apex_height, result.apex_speed
    return strides


@pytest.mark.parametrize("kind", ["straight", "linear-knee", "rotational-knee"])
def test_steps_against_a_loop_of_strides(kind):
    leg = {"straight": segslip.StraightLeg(20.0), "linear-knee": segslip.LinearKneeLeg(20.0),
           "rotational-knee": segslip.RotationalKneeLeg(20.0)}[kind]
    result = segslip.robustness(leg, **GAIT, viability=False)
    assert result.ok and result.strides == 50
    h, v, angle = result.apex_height, result.apex_speed, result.touchdown_angle_deg
    for sign, bound, bracket in ((1.0, result.max_step_down, result.step_down_bracket),
                                 (-1.0, result.max_step_up, result.step_up_bracket)):
        assert bound > 0.0 and bracket[0] == bound and 0.0 < bracket[1] - bracket[0] <= 1e-4
        assert strides_completed(leg, h + sign * bound, v, angle) == 50  # just inside: keeps running
        assert strides_completed(leg, h + sign * bracket[1], v, angle) < 50  # the failed end
        assert strides_completed(leg, h + sign * (bound + 2e-4), v, angle) < 50  # just beyond
    assert not result.step_down_at_limit and not result.step_up_at_limit
    assert result.step_down_failure in {s.value for s in segslip.Status}


def test_the_default_gaits_numbers(straight, linear_knee):
    # values of this model (docs/model.md "Robustness of one gait"): both gaits sit near
    # the fold of their touchdown angle's gaits in energy, so a step up (less energy)
    # of a few thousandths of l0 leaves no gait to return to
    assert straight.max_step_down == pytest.approx(0.8567, abs=2e-4)
    assert linear_knee.max_step_down == pytest.approx(0.7637, abs=2e-4)
    assert 0.0 < straight.max_step_up < 0.002 and 0.0 < linear_knee.max_step_up < 0.005


def test_steps_to_recover_against_a_loop_and_the_eigenvalue(linear_knee):
    result = linear_knee
    assert result.stable and math.isfinite(result.steps_to_recover) and result.recover_note == ""
    leg = segslip.LinearKneeLeg(20.0)
    h0, energy = result.apex_height, result.energy
    height = 1.01 * h0
    speed = math.sqrt(2.0 * (energy - height))
    k = 0
    while abs(height - h0) > 1e-6:
        step = segslip.stride(leg, height, speed, result.touchdown_angle_deg, losses=False)
        assert step.status == "ok"
        height, speed = step.apex_height, step.apex_speed
        k += 1
        assert k < 10_000
    assert result.steps_to_recover == k
    estimate = math.log(1e-6 / (0.01 * h0)) / math.log(abs(result.eigenvalue))
    assert 0.3 < result.steps_to_recover / estimate < 3.0


def test_an_unstable_gait_never_recovers(straight):
    assert straight.stable is False and abs(straight.eigenvalue) >= 1.0
    assert straight.steps_to_recover == math.inf
    assert "unstable" in straight.recover_note
    assert straight.to_dict()["steps_to_recover"] == "inf"


def test_to_dict_is_json_and_records_the_options(linear_knee):
    data = json.loads(json.dumps(linear_knee.to_dict()))
    assert data["status"] == "ok" and data["steps_to_recover"] == linear_knee.steps_to_recover
    assert data["options"]["step_tolerance"] == 1e-4 and data["options"]["map"] == "apex map (losses=False)"
    assert data["options"]["leg"] == segslip.LinearKneeLeg(20.0).to_dict()
    assert "gait" not in data and data["measure"] is None  # viability=False


def test_measure_between_the_grid_heights_around_the_gait():
    leg = segslip.RotationalKneeLeg(20.0)
    result = segslip.robustness(leg, **GAIT, viability_heights=60, viability_angles=41)
    data = segslip.viability(leg, energy=result.energy, heights=60, touchdown_angles=41)
    heights, measure = data.height.values, data.measure.values
    k = int(np.searchsorted(heights, result.apex_height)) - 1
    assert heights[k] <= result.apex_height <= heights[k + 1]
    assert min(measure[k], measure[k + 1]) <= result.measure <= max(measure[k], measure[k + 1])
    assert result.viable_fraction == data.attrs["viable_fraction"]
    assert result.options["viability"] is True


def test_a_robot_gives_metres():
    robot = segslip.Robot(mass=80.0, leg_length=0.9, leg_stiffness=80.0 * 9.81 / 0.9 * 20.0)
    leg = segslip.StraightLeg(robot.relative_stiffness)
    result = segslip.robustness(leg, **GAIT, robot=robot, viability=False)
    assert result.max_step_down_m == pytest.approx(0.9 * result.max_step_down, rel=1e-12)
    assert result.max_step_up_m == pytest.approx(0.9 * result.max_step_up, rel=1e-12)
    assert result.options["robot"]["leg_length_m"] == 0.9


def test_no_gait_is_a_record_not_an_exception():
    result = segslip.robustness(segslip.LinearKneeLeg(20.0), speed=1.6, height=50.0)
    assert result.status == "no_fixed_point" and not result.ok and result.reason
    assert result.max_step_down is None and result.steps_to_recover is None and result.measure is None
    assert json.loads(json.dumps(result.to_dict()))["status"] == "no_fixed_point"


def test_strides_change_the_bound():
    leg = segslip.LinearKneeLeg(20.0)
    few = segslip.robustness(leg, **GAIT, strides=3, viability=False)
    assert few.strides == 3
    assert strides_completed(leg, few.apex_height + few.max_step_down, few.apex_speed,
                             few.touchdown_angle_deg, 3) == 3


@pytest.mark.parametrize("keyword, value, words", [
    ("strides", 0, "strides must be an integer in [1, 100000]"),
    ("strides", 2.5, "strides must be an integer in [1, 100000]"),
    ("strides", True, "strides must be an integer"),
    ("step_tolerance", 0.0, "step_tolerance must be in (0, 0.1]"),
    ("step_tolerance", float("nan"), "step_tolerance"),
    ("step_down_limit", -1.0, "step_down_limit must be in (0, 100]"),
    ("viability", "yes", "viability"),
    ("robot", "robot", "robot must be a segslip.Robot"),
])
def test_bad_input_names_the_parameter(keyword, value, words):
    with pytest.raises(ValueError, match=None) as error:
        segslip.robustness(segslip.StraightLeg(20.0), **GAIT, **{keyword: value})
    assert words in str(error.value) and "\n" not in str(error.value)


def test_a_step_at_the_search_range_end_is_reported_at_limit():
    result = segslip.robustness(segslip.LinearKneeLeg(20.0), **GAIT, step_down_limit=0.01, viability=False)
    assert result.max_step_down == 0.01 and result.step_down_at_limit
    assert result.step_down_bracket == (0.01, None) and result.step_down_failure is None
    assert json.loads(json.dumps(result.to_dict()))["step_down_bracket"] == [0.01, None]
