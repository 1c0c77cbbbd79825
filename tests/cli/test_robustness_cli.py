"""``segslip robustness`` (docs/model.md "Robustness of one gait").

Independent routes: ``segslip.robustness`` called here on a leg built in the test (the
command builds its own from the flags); the robot's metres converted here by hand (steps
times the leg length); bad input exits 2 with one line.
"""

from __future__ import annotations

import json
import math

import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app

runner = CliRunner()


def test_json_is_the_api_record():
    result = runner.invoke(app, ["robustness", "--leg", "linear-knee", "--no-viability", "--json"])
    assert result.exit_code == 0, result.output
    shown = json.loads(result.output)
    api = segslip.robustness(segslip.LinearKneeLeg(20.0), speed=1.6, height=1.05, viability=False)
    assert shown["max_step_down"] == api.max_step_down and shown["max_step_up"] == api.max_step_up
    assert shown["steps_to_recover"] == api.steps_to_recover and shown["strides"] == 50
    assert shown["measure"] is None


def test_table_with_the_kernel_and_strides():
    result = runner.invoke(app, ["robustness", "--leg", "straight", "--strides", "10"])
    assert result.exit_code == 0, result.output
    rows = dict(line.split(None, 1) if len(line.split(None, 1)) == 2 else (line.strip(), "")
                for line in result.output.splitlines())
    api = segslip.robustness(segslip.StraightLeg(20.0), speed=1.6, height=1.05, strides=10)
    assert float(rows["max_step_down"]) == pytest.approx(api.max_step_down, rel=1e-9)
    assert float(rows["measure"]) == pytest.approx(api.measure, rel=1e-9)
    assert rows["steps_to_recover"] == "inf" and rows["strides"] == "10"


def test_robot_steps_in_metres():
    flags = ["--mass", "80", "--leg-length", "0.9", "--leg-stiffness", "17000"]
    result = runner.invoke(app, ["robustness", "--leg", "linear-knee", *flags, "--no-viability", "--json"])
    assert result.exit_code == 0, result.output
    shown = json.loads(result.output)
    assert shown["max_step_down_m"] == pytest.approx(0.9 * shown["max_step_down"], rel=1e-12)
    assert shown["max_step_up_m"] == pytest.approx(0.9 * shown["max_step_up"], rel=1e-12)
    assert shown["leg_length_m"] == 0.9 and math.isfinite(shown["max_step_down"])


def test_no_gait_exits_3_with_the_reason():
    result = runner.invoke(app, ["robustness", "--height", "50", "--no-viability", "--json"])
    assert result.exit_code == 3
    shown = json.loads(result.output)
    assert shown["status"] == "no_fixed_point" and shown["reason"]


@pytest.mark.parametrize("flags", [["--strides", "0"], ["--strides", "2.5"], ["--strides", "100000"],
                                   ["--speed", "nan"]])
def test_bad_input_exits_2_with_one_line(flags):
    result = runner.invoke(app, ["robustness", *flags])
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines() if result.stderr else result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("segslip: error: ")
    assert flags[0] in lines[0]
