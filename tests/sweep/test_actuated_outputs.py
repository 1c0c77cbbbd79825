"""The sweep's actuated outputs and the index ranked by what the motors pay (issue 25
item 3): the stored values are the public ``actuated_gait``'s for the same designs."""

import math

import numpy as np
import pytest

import segslip
from segslip.sweep import SweepSpec, run_sweep

AXES = {"segment_ratio": [0.7, 1.0, 1.4], "knee_angle": [100.0, 120.0]}


@pytest.fixture(scope="module")
def plane():
    spec = SweepSpec.create("linear-knee", axes=AXES, options={"actuated": True, "actuator": "leg_thrust"})
    return spec, run_sweep(spec, None, workers=1).dataset


def test_each_cell_is_the_public_actuated_gait(plane):
    """Identity of two routes: the sweep's stored numbers and ``segslip.actuated_gait``
    on the same leg, apex and actuator (the same solve from the same first guess)."""
    spec, data = plane
    for i, ratio in enumerate(AXES["segment_ratio"]):
        for j, knee in enumerate(AXES["knee_angle"]):
            gait = segslip.actuated_gait(segslip.LinearKneeLeg(20.0, ratio, knee, damping_ratio=0.1),
                                         actuator="leg_thrust")
            assert gait.ok and int(data["actuated_status"][i, j]) == 0
            # the same compiled solve; only the passive gait's losses, read from the store
            # as float64, could differ, by rounding
            assert float(data["actuated_cost"][i, j]) == pytest.approx(gait.actuated_cost, rel=1e-9)
            assert float(data["actuator_magnitude"][i, j]) == pytest.approx(gait.magnitude, rel=1e-8)
            assert float(data["actuator_peak"][i, j]) == pytest.approx(gait.peak_actuator, rel=1e-8)
            assert float(data["actuated_spectral_radius"][i, j]) == pytest.approx(gait.spectral_radius, rel=1e-6)
            assert bool(data["actuated_stable"][i, j]) == gait.stable
    attrs = __import__("json").loads(data.attrs["options"])
    assert attrs["actuated"] is True and attrs["actuator"] == "leg_thrust" and attrs["regeneration_efficiency"] == 0.0


def test_ranking_by_the_actuated_cost():
    """The index with cost = "actuated" is eq. 19 with actuated_cost in e*'s place
    (written here from its definition), and its best cell can differ from e*'s."""
    spec = SweepSpec.create("linear-knee", axes=AXES, options={"cost": "actuated"})
    data = run_sweep(spec, None, workers=1).dataset
    assert "actuated_cost" in data  # cost = "actuated" stores what it ranks by
    cost, omega = data["actuated_cost"].values, data["mobility"].values
    expected = -1.0 * omega / np.nanmax(omega) + 1.0 * cost / np.nanmin(cost)
    np.testing.assert_allclose(data["performance_index"].values, expected, rtol=1e-12)  # the formula, rounding


def test_a_ground_without_damper_is_refused_with_the_actuated_outputs():
    with pytest.raises(ValueError, match="ground_damping_ratio must be > 0 with the actuated outputs"):
        SweepSpec.create("straight", fixed={"ground_damping_ratio": 0.0}, axes={"stiffness": [10.0, 20.0]},
                         options={"actuated": True})


def test_a_design_without_passive_gait_has_a_named_actuated_status():
    """Route: docs/model.md: a rotational knee at phi0 = 150 deg and r = 20 has no running
    gait, so no actuated search starts there."""
    spec = SweepSpec.create("rotational-knee", axes={"knee_angle": [110.0, 150.0]}, options={"actuated": True})
    data = run_sweep(spec, None, workers=1).dataset
    codes = data["actuated_status"].values
    assert codes[0] == 0 and segslip.Status.from_code(int(codes[1])).value == "no_fixed_point"
    assert math.isnan(float(data["actuated_cost"][1]))


def test_bad_actuator_options_name_the_key():
    with pytest.raises(ValueError, match=r"\[options\] actuator must be one of"):
        SweepSpec.from_dict({"leg": {"kind": "straight"}, "axes": {"stiffness": [10, 20]},
                             "options": {"actuated": True, "actuator": "jet"}})
    with pytest.raises(ValueError, match=r"\[options\] cost must be one of 'passive', 'actuated'"):
        SweepSpec.from_dict({"leg": {"kind": "straight"}, "axes": {"stiffness": [10, 20]},
                             "options": {"cost": "motor"}})


def test_explore_maps_the_actuated_outputs_of_a_store(plane):
    """The explorer's map quantities come from the declared outputs: a store with the
    actuated outputs offers their maps, each the stored values (knee_angle x segment_ratio)."""
    from segslip.explore._plane import plane_from_dataset

    _spec, data = plane
    shown = plane_from_dataset(data)
    for quantity, variable in (("actuated cost", "actuated_cost"), ("actuator peak", "actuator_peak")):
        np.testing.assert_array_equal(shown.values[quantity], data[variable].values.T)  # the same numbers


def test_optimize_ranks_by_what_the_motors_pay():
    """Route: the refined optimum under cost = "actuated" is a design whose reported cost
    is ``segslip.actuated_gait``'s actuated_cost there (the same solve), and no grid cell
    has a lower actuated cost under the objective cost_of_locomotion."""
    from segslip.sweep import optimize

    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [0.8, 1.0, 1.25], "knee_angle": [100.0, 115.0]},
                            options={"cost": "actuated", "actuator": "leg_thrust"})
    found = optimize(spec, "cost_of_locomotion", workers=1)
    leg = segslip.LinearKneeLeg(20.0, found.parameters["segment_ratio"], found.parameters["knee_angle"],
                                damping_ratio=0.1)
    gait = segslip.actuated_gait(leg, actuator="leg_thrust")
    # the same compiled solve from the same passive start: equal to rounding of the store
    assert found.cost_of_locomotion == pytest.approx(gait.actuated_cost, rel=1e-9)
    assert found.options["cost"] == "actuated"
    grid = run_sweep(spec, None, workers=1).dataset
    assert found.cost_of_locomotion <= float(np.nanmin(grid["actuated_cost"].values)) + 1e-12
