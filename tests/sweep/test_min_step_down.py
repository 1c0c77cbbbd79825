"""A minimum step down in design (docs/model.md "Robustness in design"): ``min_step_down``
[l0] or ``min_step_down_m`` [m, with a robot] is a constraint of the index and the
optimiser, like ``require_stable``: a design whose gait does not survive the step for 50
strides is treated like a failed cell; when none survives, the "nothing admissible"
route says why and what to change.

Independent route: ``segslip.robustness`` on a leg built in the test from each design's
settings, its gait solved again by ``segslip.fixed_point``; which cells a threshold
excludes follows from those numbers, not from the sweep's. The unit identity: a minimum
in metres is the same minimum in leg lengths times the robot's leg length.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app
from segslip.sweep import SweepSpec, optimize, run_sweep, with_options

FIXED = {"stiffness": 20.0, "p1": 0.3, "p2": 0.6, "damping_ratio": 0.1, "speed": 1.5803, "height": 1.05}
AXES = {"segment_ratio": [0.7, 1.0, 1.4], "knee_angle": [100.0, 120.0, 140.0]}
ROBOT = {"mass": 20.0, "leg_length": 0.5, "leg_stiffness": 7848.0}
runner = CliRunner()


def _leg(segment_ratio, knee_angle):
    return segslip.LinearKneeLeg(20.0, segment_ratio=segment_ratio, knee_angle=knee_angle, attachment=(0.3, 0.6),
                                 damping_ratio=0.1)


def _step(segment_ratio, knee_angle):
    found = segslip.robustness(_leg(segment_ratio, knee_angle), speed=FIXED["speed"], height=FIXED["height"],
                               viability=False)
    assert found.ok
    return found.max_step_down


@pytest.fixture(scope="module")
def steps():
    return np.array([[_step(lam, phi) for phi in AXES["knee_angle"]] for lam in AXES["segment_ratio"]])


def test_index_excludes_exactly_the_designs_below_the_minimum(steps):
    threshold = 0.8
    below = steps < threshold
    assert below.any() and (~below).any()  # premise: the minimum splits this plane
    spec = SweepSpec.create(fixed=FIXED, axes=AXES, options={"min_step_down": threshold})
    data = run_sweep(spec, workers=1, progress=False).dataset
    np.testing.assert_array_equal(data.max_step_down.values, steps)  # the same route: equal exactly
    assert np.all(np.isnan(data.performance_index.values[below]))
    assert np.all(np.isfinite(data.performance_index.values[~below]))
    # the same index from an unconstrained sweep under the option (with_options), no new sweep
    plain = SweepSpec.create(fixed=FIXED, axes=AXES, options={"robustness": True, "robustness_heights": 8,
                                                               "robustness_angles": 5})
    _, again = with_options(plain, run_sweep(plain, workers=1, progress=False).dataset, min_step_down=threshold)
    np.testing.assert_array_equal(again.performance_index.values, data.performance_index.values)


def test_optimum_meets_the_minimum_and_metres_are_leg_lengths(steps):
    threshold = 0.8
    found = optimize(SweepSpec.create(fixed=FIXED, axes=AXES, options={"min_step_down": threshold}), workers=1)
    assert found.nothing_admissible is None and found.excluded_cells == int((steps < threshold).sum())
    best = found.grid_parameters
    i, j = AXES["segment_ratio"].index(best["segment_ratio"]), AXES["knee_angle"].index(best["knee_angle"])
    assert steps[i, j] >= threshold
    # the refined optimum's own step, by the public call on a leg built here
    assert found.max_step_down == _step(found.parameters["segment_ratio"], found.parameters["knee_angle"])
    assert found.max_step_down >= threshold
    in_metres = optimize(SweepSpec.create(fixed=FIXED, axes=AXES, robot=ROBOT,
                                          options={"min_step_down_m": threshold * ROBOT["leg_length"]}), workers=1)
    assert in_metres.parameters == found.parameters and in_metres.excluded_cells == found.excluded_cells


def test_nothing_admissible_says_the_largest_step_and_what_to_change(steps):
    spec = SweepSpec.create(fixed=FIXED, axes=AXES, robot=ROBOT, options={"min_step_down": 2.0})
    found = optimize(spec, workers=1)
    why = found.nothing_admissible
    assert why is not None and found.parameters == {}
    assert why["excluded_by"] == {"require_stable": 0, "min_step_down": 9}
    assert why["closest"]["max_step_down"] == steps.max()
    i, j = np.unravel_index(int(np.argmax(steps)), steps.shape)
    assert why["closest"]["parameters"] == {"segment_ratio": AXES["segment_ratio"][i], "knee_angle": AXES["knee_angle"][j]}
    line = why["line"]
    assert "min_step_down = 2 l0 (1 m)" in line and f"{steps.max():.4g} l0" in line and "lower min_step_down" in line


def test_cli_optimize_constraint_and_its_errors(tmp_path, steps):
    spec = tmp_path / "spec.toml"
    spec.write_text("[leg]\nstiffness = 20.0\np1 = 0.3\np2 = 0.6\ndamping_ratio = 0.1\n[gait]\nspeed = 1.5803\n"
                    "height = 1.05\n[axes]\nsegment_ratio = [0.7, 1.0, 1.4]\nknee_angle = [100.0, 120.0, 140.0]\n")
    shown = runner.invoke(app, ["optimize", str(spec), "--processes", "1", "--min-step-down", "0.8", "--json"])
    assert shown.exit_code == 0, shown.output
    nothing = runner.invoke(app, ["optimize", str(spec), "--processes", "1", "--min-step-down", "2"])
    assert nothing.exit_code == 3 and "lower min_step_down" in nothing.output
    for flags, words in ((["--min-step-down", "-0.1"], "--min-step-down"),
                         (["--min-step-down", "6"], "[0, 5]"),
                         (["--min-step-down-m", "0.1"], "needs the robot"),
                         (["--min-step-down", "0.1", "--min-step-down-m", "0.1", "--mass", "20", "--leg-length",
                           "0.5", "--leg-stiffness", "7848"], "not both")):
        bad = runner.invoke(app, ["optimize", str(spec), "--processes", "1", *flags])
        assert bad.exit_code == 2 and words in bad.output, bad.output
        assert len(bad.output.strip().splitlines()) == 1


def test_spec_keys_name_themselves():
    with pytest.raises(ValueError, match=r"\[constraints\] min_step_down must be in \[0, 5\], got -1"):
        SweepSpec.from_dict({"constraints": {"min_step_down": -1}})
    with pytest.raises(ValueError, match=r"\[constraints\] min_step_down_m is in SI and needs the robot"):
        SweepSpec.from_dict({"constraints": {"min_step_down_m": 0.01}})
    with pytest.raises(ValueError, match="not both"):
        SweepSpec.from_dict({"robot": ROBOT, "constraints": {"min_step_down": 0.01, "min_step_down_m": 0.01}})
    with pytest.raises(ValueError, match=r"^\[options\] min_step_down is a constraint: give it in \[constraints\]$"):
        SweepSpec.from_dict({"options": {"min_step_down": 0.01}})
    spec = SweepSpec.from_dict({"robot": ROBOT, "constraints": {"min_step_down_m": 0.01}})
    assert math.isclose(segslip.sweep.step_threshold(spec), 0.02, rel_tol=1e-15)  # 0.01 m / 0.5 m, one division
