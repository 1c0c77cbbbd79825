"""``segslip check-passive`` with a robot: the apex in SI, the actuator's work per stride
and mean power in J and W, and a reason on every row that is not ok (issue 28 item 5).

Independent routes: the units from their definitions (energy m g l0, power
m g sqrt(g l0), written here); the actuated stride's own energy balance (a periodic
gait's actuator work equals its losses); the Python API at the converted apex.
"""

import json
import math

import pytest
from typer.testing import CliRunner

from segslip import LinearKneeLeg
from segslip.cli import app
from segslip.cost import passive_check

runner = CliRunner()
MASS, LEG, K, G = 20.0, 0.5, 7848.0, 9.81
ROBOT = ["--mass", "20", "--leg-length", "0.5", "--leg-stiffness", "7848"]
DESIGN = ["--leg", "linear-knee", "--segment-ratio", "0.956", "--knee-angle", "105.9"]


def test_work_and_power_in_si_from_the_unit_definitions():
    result = runner.invoke(app, ["check-passive", *DESIGN, *ROBOT, "--speed-mps", "3.5", "--height-m", "0.525",
                                 "--zetas", "0.1", "--ground-stiffness-ratios", "100", "--actuators", "hip_torque",
                                 "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    (row,) = data["rows"]
    assert row["status"] == "ok" and row["reason"]
    energy, power = MASS * G * LEG, MASS * G * math.sqrt(G * LEG)
    # one multiplication by the unit each: equal to the rounding of that product
    assert row["actuator_work_j"] == pytest.approx(row["actuator_work"] * energy, rel=1e-12)
    assert row["mean_actuator_power_w"] == pytest.approx(row["actuator_work"] / row["stride_time"] * power, rel=1e-12)
    assert data["options"]["speed"] == pytest.approx(3.5 / math.sqrt(G * LEG), rel=1e-12)
    # the same check through the API at the converted apex: the same numbers
    leg = LinearKneeLeg(K * LEG / (MASS * G), 0.956, 105.9, damping_ratio=0.1)
    check = passive_check(leg, data["options"]["speed"], data["options"]["height"])
    assert check.actuated["positive_work"] == pytest.approx(row["actuator_work"], rel=1e-9)
    # periodic: the actuator replaces what the damper and the ground took (the balance's 1e-9)
    gait = check.actuated
    losses = gait["leg_loss"] + gait["ground_damping_loss"] + gait["ground_stored"] + gait["leg_spring_at_liftoff"]
    assert gait["positive_work"] - gait["negative_work"] == pytest.approx(losses, rel=1e-9)
    text = runner.invoke(app, ["check-passive", *DESIGN, *ROBOT, "--speed-mps", "3.5", "--height-m", "0.525",
                               "--zetas", "0.1", "--ground-stiffness-ratios", "100", "--actuators", "hip_torque"]).stdout
    assert "[J], [W]" in text and f"{row['mean_actuator_power_w']:.6g}" in text


def test_a_row_that_is_not_ok_says_why():
    """The designer's case of issue 28 (the 12 kg robot's rounded design, whose smallest
    passive gait has eigenvalue -705): the row is not ok, and its reason is printed."""
    result = runner.invoke(app, ["check-passive", "--leg", "linear-knee", "--mass", "12", "--leg-length", "0.45",
                                 "--leg-stiffness", "9000", "--segment-ratio", "1.0553", "--knee-angle", "93.51",
                                 "--speed-mps", "2.5", "--height-m", "0.43264", "--zetas", "0.1",
                                 "--ground-stiffness-ratios", "100", "--actuators", "leg_thrust"])
    assert result.exit_code == 0, result.output
    last = result.stdout.strip().splitlines()[-1]
    assert last.startswith("# leg_thrust, zeta 0.1, rg/r 100: not_converged: the actuated lossy gait did not become "
                           "periodic")
    assert "eigenvalue -705" in last
