"""Which gait a request with several returns (the ``root`` setting), the roots it lists,
and the apex a stability window applies to (issue 28 item 3).

Independent routes: ``fixed_points`` (the thorough search, every root sorted by
touchdown angle) for the roots and the choice among them; the gait's own return map
(``segslip.stride`` from its apex maps to the same apex) and the energy identity
E = height + speed^2/2 for the window's apexes.
"""

import json

import pytest
from typer.testing import CliRunner

import segslip
from segslip.cli import app

# the designer's case of issue 28: the optimiser's design rounded (lambda 1.0553, phi0
# 93.51) for the 12 kg robot of a 0.45 m, 9,000 N/m leg at 2.5 m/s and a 0.43264 m apex
ROBOT = segslip.Robot(12.0, 0.45, 9000.0)
LEG = segslip.LinearKneeLeg(ROBOT.relative_stiffness, 1.0553, 93.51, attachment=(0.3, 0.6), damping_ratio=0.1)
APEX = {"speed": ROBOT.from_si(2.5, "speed"), "height": ROBOT.from_si(0.43264, "length")}


def test_each_root_choice_is_the_one_the_thorough_list_names():
    every = segslip.fixed_points(LEG, **APEX)
    assert len(every) == 2 and not every[0].stable and every[1].stable  # the case: an unstable root first
    smallest = segslip.fixed_point(LEG, **APEX)
    stable = segslip.fixed_point(LEG, **APEX, root="stable")
    closest = segslip.fixed_point(LEG, **APEX, root="closest", root_near=every[1].touchdown_angle_deg + 0.1)
    # the same search solved the same root: equal to the solver's round-off
    assert smallest.touchdown_angle_deg == pytest.approx(every[0].touchdown_angle_deg, abs=1e-9)
    assert stable.touchdown_angle_deg == closest.touchdown_angle_deg == every[1].touchdown_angle_deg
    assert abs(stable.eigenvalue) < 1.0 and stable.stable
    for point, root in ((smallest, "smallest"), (stable, "stable"), (closest, "closest")):
        assert point.root == root and point.options["root"] == root
        assert [r["touchdown_angle_deg"] for r in point.roots] == [p.touchdown_angle_deg for p in every]
        assert [r["eigenvalue"] for r in point.roots] == [p.eigenvalue for p in every]
    assert "root='stable': the first self-stable one (root 2" in stable.reason


def test_no_stable_root_is_no_fixed_point_naming_every_root():
    leg = segslip.StraightLeg(20.0)
    every = segslip.fixed_points(leg, speed=1.6, height=1.05)
    assert every and not any(p.stable for p in every)  # the default straight gait is not self-stable
    point = segslip.fixed_point(leg, speed=1.6, height=1.05, root="stable")
    assert point.status == "no_fixed_point" and point.touchdown_angle_deg is None
    assert f"{every[0].touchdown_angle_deg:.4f} deg (eigenvalue {every[0].eigenvalue:.4g})" in point.reason


@pytest.mark.parametrize("keywords, named", [
    ({"root": "closest"}, "root_near"),
    ({"root": "largest"}, "root must be one of"),
    ({"root_near": 20.0}, "root_near applies only with root='closest'"),
    ({"root": "closest", "root_near": 120.0}, "root_near must be in [0, 90)"),
])
def test_bad_root_settings_are_refused_by_name(keywords, named):
    with pytest.raises(ValueError, match=named.replace("(", r"\(").replace("[", r"\[").replace(")", r"\)")):
        segslip.fixed_point(LEG, **APEX, **keywords)


def test_the_cli_picks_the_root_and_lists_them_all():
    runner = CliRunner()
    base = ["fixedpoint", "--leg", "linear-knee", "--mass", "12", "--leg-length", "0.45", "--leg-stiffness", "9000",
            "--segment-ratio", "1.0553", "--knee-angle", "93.51", "--speed-mps", "2.5", "--height-m", "0.43264",
            "--json"]
    every = segslip.fixed_points(LEG, **APEX)
    smallest = json.loads(runner.invoke(app, base).stdout)
    stable = json.loads(runner.invoke(app, [*base, "--root", "stable"]).stdout)
    # the CLI builds the same leg from the robot (r = k l0/(m g)): the same roots to round-off
    assert smallest["touchdown_angle_deg"] == pytest.approx(every[0].touchdown_angle_deg, abs=1e-9)
    assert stable["eigenvalue"] == pytest.approx(every[1].eigenvalue, rel=1e-9)
    assert stable["root"] == "stable" and len(stable["roots"]) == 2
    refused = runner.invoke(app, [*base, "--root", "closest"])
    assert refused.exit_code == 2 and "--root-near" in refused.output and "\n" not in refused.output.strip()


def test_a_stability_window_states_the_apex_of_its_edges():
    leg = segslip.StraightLeg(25.5)
    report = segslip.stability_windows(leg, energy=2.274, angles=(10.0, 40.0), step=1.0)
    assert len(report.windows) == 1 and len(report.apexes) == 1
    for angle, apex in zip(report.windows[0], report.apexes[0]):
        # on the energy level: E = height + speed^2 / 2 (1e-12: the solve's residual)
        assert apex["apex_height"] + 0.5 * apex["apex_speed"] ** 2 == pytest.approx(2.274, abs=1e-12)
        # a gait: the stride from this apex at this angle returns to it (the solver's 1e-11 residual)
        stride = segslip.stride(leg, apex["apex_height"], apex["apex_speed"], angle)
        assert stride.apex_height == pytest.approx(apex["apex_height"], abs=1e-9)
    text = CliRunner().invoke(app, ["stability", "--leg", "straight", "--stiffness", "25.5", "--energy", "2.274",
                                    "--from", "10", "--to", "40", "--step", "1"]).stdout
    low, high = (a["apex_height"] for a in report.apexes[0])
    assert f"apex height {low:.4f} - {high:.4f} l0" in text
