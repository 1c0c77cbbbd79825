"""CLI: the robot in SI on fixedpoint, stride, sweep and optimize (issue 12, item 2).

Independent routes: the conversions are written here from their definitions (docs/model.md
"Units": speed in sqrt(g l0), lengths in l0, time sqrt(l0/g), force m g, energy m g l0,
power m g sqrt(g l0), r = k l0/(m g)), and the numbers they are applied to come from the
library's API called with those converted values (``fixed_point``, ``stride``), or from
the fixed-point identity (a periodic gait's apex speed is the speed asked for).
"""

import json
import math

import pytest
from typer.testing import CliRunner

from segslip import LinearKneeLeg, StraightLeg, stride
from segslip.cli import app
from segslip.gaits import fixed_point

runner = CliRunner()
MASS, LEG, K, G = 20.0, 0.5, 7848.0, 9.81  # the tutorial's robot
ROBOT_FLAGS = ("--mass", "20", "--leg-length", "0.5", "--leg-stiffness", "7848")
R = K * LEG / (MASS * G)  # 20.000 to rounding
SPEED_UNIT, TIME_UNIT = math.sqrt(G * LEG), math.sqrt(LEG / G)
FORCE_UNIT, ENERGY_UNIT, POWER_UNIT = MASS * G, MASS * G * LEG, MASS * G * math.sqrt(G * LEG)
# segslip's units are products of powers, the test's written otherwise: each side rounds
# up to 3 times, a converted value once more, so both agree to 8 eps < 2e-15 relative
RTOL = 2e-15


def run(*args):
    return runner.invoke(app, list(args))


def test_fixedpoint_with_a_robot_is_the_api_fixed_point_at_the_converted_gait():
    """`fixedpoint` with robot flags and the apex in SI gives the fixed point of
    ``fixed_point(LinearKneeLeg(r), speed=v/sqrt(g l0), height=h/l0)``, the conversions
    done here. The angle agrees to 1e-9 deg: the inputs differ by at most an ulp (two
    routes of rounding), which moves the solved angle by ~1e-14 deg, and both Newton
    solves stop at residual <= 1e-12 in height (~1e-10 deg)."""
    result = run("fixedpoint", *ROBOT_FLAGS, "--speed-mps", "3.5", "--height-m", "0.525", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    api = fixed_point(LinearKneeLeg(R), speed=3.5 / SPEED_UNIT, height=0.525 / LEG)
    assert api.ok and data["status"] == "ok"
    assert abs(data["touchdown_angle_deg"] - api.touchdown_angle_deg) <= 1e-9
    assert math.isclose(data["eigenvalue"], api.eigenvalue, rel_tol=1e-7)  # finite-difference eigenvalue
    # SI companions: the printed dimensionless value times the unit from the definitions
    for si_key, key, unit in (("stride_time_s", "stride_time", TIME_UNIT), ("stance_time_s", "stance_time", TIME_UNIT),
                              ("stride_length_m", "stride_length", LEG), ("peak_force_n", "peak_force", FORCE_UNIT),
                              ("leg_loss_j", "leg_loss", ENERGY_UNIT), ("apex_height_m", "apex_height", LEG),
                              ("peak_knee_torque_nm", "peak_knee_torque", ENERGY_UNIT)):
        assert math.isclose(data[si_key], data[key] * unit, rel_tol=RTOL), si_key
    loss = data["leg_loss"] + data["ground_loss"]
    assert math.isclose(data["energy_per_stride_j"], loss * ENERGY_UNIT, rel_tol=RTOL)
    assert math.isclose(data["mean_power_w"], loss / data["stride_time"] * POWER_UNIT, rel_tol=RTOL)
    # the fixed point's identity: its apex speed is the speed asked for (1e-11: its tolerance)
    assert math.isclose(data["apex_speed_mps"], 3.5, rel_tol=1e-11)
    # the design in SI: segment lengths in mm from the leg's own (l0 = 500 mm)
    l1, l2 = LinearKneeLeg(R).segment_lengths
    assert math.isclose(data["thigh_mm"], l1 * 500.0, rel_tol=RTOL)
    assert math.isclose(data["spring_shank_end_mm"], 0.6 * l2 * 500.0, rel_tol=RTOL)


def test_fixedpoint_without_a_robot_prints_no_si_keys():
    """Without robot flags the output is the dimensionless one only."""
    data = json.loads(run("fixedpoint", "--leg", "straight", "--json").output)
    assert not [key for key in data if key.endswith(("_m", "_s", "_j", "_w", "_n", "_mps", "_mm"))]


def test_stride_with_a_robot_matches_the_api_stride_and_the_units():
    """`stride` with the apex in SI is ``stride`` at the converted apex (the straight
    leg of r = k l0/(m g)); its SI keys are its values times the units."""
    result = run("stride", "--leg", "straight", *ROBOT_FLAGS, "--speed-mps", "3.5", "--height-m", "0.525",
                 "--touchdown-angle", "27", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    api = stride(StraightLeg(R), 0.525 / LEG, 3.5 / SPEED_UNIT, 27.0)
    # one ulp of input (the two roundings of the conversion) moves a stride by ~1e-15
    assert math.isclose(data["apex_height"], api.apex_height, rel_tol=1e-12)
    assert math.isclose(data["stride_time_s"], data["stride_time"] * TIME_UNIT, rel_tol=RTOL)
    assert math.isclose(data["apex_speed_mps"], data["apex_speed"] * SPEED_UNIT, rel_tol=RTOL)
    assert data["mass_kg"] == MASS and data["leg_stiffness_n_per_m"] == K


@pytest.mark.parametrize("args,message", [
    (("--mass", "-1", "--leg-length", "0.5", "--leg-stiffness", "7848"), "--mass must be > 0, got -1"),
    (("--mass", "20", "--leg-length", "0", "--leg-stiffness", "7848"), "--leg-length: leg_length must be > 0"),
    (("--speed-mps", "3.5",), ("--speed-mps: speed_mps is in m/s and needs the robot: --mass, --leg-length and "
                               "--leg-stiffness")),
    ((*ROBOT_FLAGS, "--speed", "1.5", "--speed-mps", "3.5"), "give either --speed or --speed-mps"),
    ((*ROBOT_FLAGS, "--height-m", "0.5", "--height", "1.0"), "give either --height or --height-m"),
    (("--mass", "20"), "--mass is given but the robot also needs leg_length, leg_stiffness"),
    ((*ROBOT_FLAGS, "--stiffness", "25"), "--stiffness = 25 disagrees with the robot's --leg-stiffness"),
])
def test_bad_robot_flags_are_one_line_exit_2(args, message):
    """Bad robot input on `fixedpoint`: exit 2, one line on stderr naming the flag typed."""
    result = run("fixedpoint", *args)
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.output


ROBOT_SPEC = """
[robot]
mass = 20.0
leg_length = 0.5
leg_stiffness = 7848.0
[leg]
kind = "linear-knee"
[gait]
speed_mps = 3.5
height_m = 0.525
[axes]
knee_angle = [100.0, 110.0]
"""


def test_sweep_spec_with_a_bad_robot_is_one_line_exit_2(tmp_path):
    """`[robot] leg_length = 0` in a spec, an SI gait without a robot, and a flag giving
    a value the spec gives otherwise: exit 2, one line naming the TOML key or the flag."""
    bad = tmp_path / "bad.toml"
    bad.write_text(ROBOT_SPEC.replace("leg_length = 0.5", "leg_length = 0"))
    result = run("sweep", str(bad), "--out", str(tmp_path / "s.zarr"))
    assert result.exit_code == 2 and "[robot] leg_length must be > 0, got 0" in result.output, result.output
    assert len(result.output.strip().splitlines()) == 1
    no_robot = tmp_path / "no_robot.toml"
    no_robot.write_text(ROBOT_SPEC[ROBOT_SPEC.index("[leg]"):])
    result = run("optimize", str(no_robot))
    assert result.exit_code == 2 and "[gait] speed_mps is in m/s and needs a robot" in result.output, result.output
    dimensionless = tmp_path / "dimensionless.toml"
    dimensionless.write_text(ROBOT_SPEC.replace("speed_mps = 3.5", "speed = 1.58"))
    result = run("optimize", str(dimensionless), "--speed-mps", "3.0")
    assert result.exit_code == 2, result.output
    assert "give either [gait] speed or --speed-mps: speed_mps, not both" in result.output


def test_robot_flags_give_a_spec_its_robot(tmp_path):
    """A spec without [robot] run with the robot flags is the spec with that [robot]
    table: the same canonical spec (so the same hash and store)."""
    from segslip.cli._given import given_values
    from segslip.cli._sweep import _load_spec
    from segslip.sweep import load_spec

    with_robot, without = tmp_path / "with.toml", tmp_path / "without.toml"
    with_robot.write_text(ROBOT_SPEC)
    without.write_text(ROBOT_SPEC[ROBOT_SPEC.index("[leg]"):])
    given = given_values({"mass": "20", "leg_length": "0.5", "leg_stiffness": "7848"})
    assert _load_spec(str(without), given).canonical_json() == load_spec(with_robot).canonical_json()


def test_optimize_reports_the_optimum_in_si(tmp_path):
    """`optimize --json` with a robot adds "si": the optimum's segments and spring ends
    from the leg built at the optimum (l0 = 500 mm), the knee spring from its constant
    (r_k m g / l0), the touchdown angle of ``fixed_point`` at the optimum, the mean power
    from its losses (definitions written here)."""
    path = tmp_path / "robot.toml"
    path.write_text(ROBOT_SPEC)
    result = run("optimize", str(path), "--processes", "1", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    si, knee = data["si"], data["parameters"]["knee_angle"]
    leg = LinearKneeLeg(R, 1.0, knee)
    l1, l2 = leg.segment_lengths
    assert math.isclose(si["thigh_mm"], l1 * 500.0, rel_tol=RTOL) and math.isclose(si["shank_mm"], l2 * 500.0,
                                                                                    rel_tol=RTOL)
    assert math.isclose(si["spring_thigh_end_mm"], 0.3 * l1 * 500.0, rel_tol=RTOL)
    assert math.isclose(si["knee_spring_n_per_m"], leg.spring_constant * MASS * G / LEG, rel_tol=RTOL)
    assert math.isclose(si["knee_damper_ns_per_m"], leg.damper_coefficient * MASS * math.sqrt(G / LEG), rel_tol=RTOL)
    gait = fixed_point(leg, speed=3.5 / SPEED_UNIT, height=0.525 / LEG)
    assert abs(si["touchdown_angle_deg"] - gait.touchdown_angle_deg) <= 1e-9  # as in the fixedpoint test
    loss = gait.stride.leg_loss + gait.stride.ground_loss
    # the two gaits agree to the solver's tolerance; the power to 1e-9 relative
    assert math.isclose(si["mean_power_w"], loss / gait.stride.stride_time * POWER_UNIT, rel_tol=1e-9)
    assert si["peak_knee_torque_nm"] > 0.0 and si["speed_mps"] == pytest.approx(3.5, rel=1e-15)
    table = run("optimize", str(path), "--processes", "1")
    assert "optimum thigh_mm" in table.output and "optimum mean_power_w" in table.output


# ---- loads, stability and family take the robot too


def test_loads_with_a_robot_are_the_dimensionless_loads_times_their_units():
    """`loads` with robot flags and the apex in SI gives the rows of the dimensionless
    command at the converted apex (the same loads, to the ulp the two conversions may
    differ by), and each load in SI is that row times m g (forces) or m g l0 (torques)."""
    angles = ("--knee-angles", "60,110,170")
    robot = run("loads", *ROBOT_FLAGS, "--speed-mps", "3.5", "--height-m", "0.525", *angles, "--json")
    plain = run("loads", "--stiffness", repr(R), "--speed", repr(3.5 / SPEED_UNIT), "--height", repr(0.525 / LEG),
                *angles, "--json")
    assert robot.exit_code == 0 and plain.exit_code == 0, robot.output + plain.output
    rows, expected = json.loads(robot.output)["rows"], json.loads(plain.output)["rows"]
    assert len(rows) == 3 and all(row["status"] == "ok" for row in rows)
    for row, other in zip(rows, expected):
        # an ulp in the apex moves the peak loads by ~1e-15 relative; 1e-9 leaves room
        # for the gait's own solve (its residual 1e-12) landing an ulp apart
        assert math.isclose(row["peak_knee_torque"], other["peak_knee_torque"], rel_tol=1e-9)
        for si_key, key, unit in (("peak_leg_force_n", "peak_leg_force", FORCE_UNIT),
                                  ("peak_knee_torque_nm", "peak_knee_torque", ENERGY_UNIT),
                                  ("peak_thigh_axial_n", "peak_thigh_axial", FORCE_UNIT),
                                  ("peak_shank_axial_n", "peak_shank_axial", FORCE_UNIT),
                                  ("peak_spring_force_n", "peak_spring_force", FORCE_UNIT),
                                  ("peak_knee_joint_force_n", "peak_knee_joint_force", FORCE_UNIT)):
            assert math.isclose(row[si_key], row[key] * unit, rel_tol=RTOL), si_key
    data = json.loads(robot.output)
    assert data["units"]["peak_knee_torque_nm"] == "N m" and data["robot"]["mass_kg"] == MASS


def test_a_rotational_knee_spring_load_is_a_torque_in_si(tmp_path):
    """The rotational knee's spring carries a torque: its SI column is N m (m g l0), in
    the JSON and in the CSV's header."""
    out = tmp_path / "loads.csv"
    result = run("loads", "--leg", "rotational-knee", *ROBOT_FLAGS, "--knee-angles", "110", "--out", str(out),
                 "--json")
    assert result.exit_code == 0, result.output
    row = json.loads(result.output)["rows"][0]
    assert "peak_spring_force_n" not in row
    assert math.isclose(row["peak_spring_torque_nm"], row["peak_spring_force"] * ENERGY_UNIT, rel_tol=RTOL)
    header = out.read_text().splitlines()[0].split(",")
    assert "peak_spring_torque_nm [N m]" in header and "peak_knee_joint_force_n [N]" in header


def test_stability_with_a_robot_is_the_scan_at_the_converted_apex():
    """The self-stable windows of a robot at an SI apex are those of the dimensionless
    scan at the converted apex (1e-9 deg: an ulp in the apex moves a window edge far
    less), and the energy in J is the dimensionless energy times m g l0."""
    scan = ("--leg", "straight", "--from", "10", "--to", "40", "--step", "1", "--json")
    robot = run("stability", *ROBOT_FLAGS, "--speed-mps", "3.5", "--height-m", "0.525", *scan)
    plain = run("stability", "--stiffness", repr(R), "--speed", repr(3.5 / SPEED_UNIT), "--height",
                repr(0.525 / LEG), *scan)
    assert robot.exit_code == 0 and plain.exit_code == 0, robot.output + plain.output
    data, other = json.loads(robot.output), json.loads(plain.output)
    assert data["windows"] and len(data["windows"]) == len(other["windows"])
    for window, expected in zip(data["windows"], other["windows"]):
        assert (window["from_deg"], window["to_deg"]) == pytest.approx((expected["from_deg"], expected["to_deg"]),
                                                                       abs=1e-9)
        for edge in ("from_apex", "to_apex"):
            assert window[edge] == pytest.approx(expected[edge], abs=1e-9)
    assert math.isclose(data["energy_j"], data["energy"] * ENERGY_UNIT, rel_tol=RTOL)
    assert data["mass_kg"] == MASS


def test_family_with_a_robot_adds_each_rows_si_values(tmp_path):
    """A family's table with a robot: the rows of the dimensionless family at the
    converted fixed apex, and each SI column the row's value times its unit."""
    out, plain_out = tmp_path / "f.json", tmp_path / "g.json"
    common = ("family", "--leg", "straight", "--vary", "speed", "--from", "1.5", "--to", "1.7", "--max-points", "4")
    robot = run(*common, *ROBOT_FLAGS, "--height-m", "0.525", "--out", str(out))
    plain = run(*common, "--stiffness", repr(R), "--height", repr(0.525 / LEG), "--out", str(plain_out))
    assert robot.exit_code == 0 and plain.exit_code == 0, robot.output + plain.output
    table, other = json.loads(out.read_text()), json.loads(plain_out.read_text())
    assert table["meta"]["robot"]["leg_stiffness_n_per_m"] == K
    assert len(table["rows"]) == len(other["rows"]) >= 2
    for row, expected in zip(table["rows"], other["rows"]):
        assert row["touchdown_angle_deg"] == pytest.approx(expected["touchdown_angle_deg"], abs=1e-9)
        for si_key, key, unit in (("apex_speed_mps", "apex_speed", SPEED_UNIT), ("apex_height_m", "apex_height", LEG),
                                  ("stride_time_s", "stride_time", TIME_UNIT),
                                  ("stride_length_m", "stride_length", LEG), ("peak_force_n", "peak_force", FORCE_UNIT)):
            assert math.isclose(row[si_key], row[key] * unit, rel_tol=RTOL), si_key


@pytest.mark.parametrize("command", [("loads",), ("stability",), ("family", "--vary", "speed", "--from", "1.5",
                                                                  "--to", "1.7", "--out", "f.csv")])
def test_an_si_apex_without_a_robot_is_refused_on_every_command(command):
    result = run(*command, "--speed-mps", "3.5")
    assert result.exit_code == 2
    assert "--speed-mps" in result.output and "needs the robot" in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_a_robot_flag_over_a_spec_warns_in_one_line_naming_the_kept_key(tmp_path):
    """In a real process (the script's own warning display): --leg-length over a spec
    whose [gait] height_m was chosen for its own robot prints one warning line naming
    the key, the value kept and what it now means (0.525 m / 0.45 m, the definition of
    the length unit), and the command still runs."""
    import subprocess
    import sys
    from pathlib import Path

    spec = tmp_path / "spec.toml"
    spec.write_text('[robot]\nmass = 20.0\nleg_length = 0.5\nleg_stiffness = 7848.0\n[leg]\nkind = "straight"\n'
                    "[gait]\nspeed_mps = 3.5\nheight_m = 0.525\n[axes]\ndamping_ratio = [0.1, 0.2]\n")
    script = Path(sys.executable).with_name("segslip")
    process = subprocess.run([str(script), "optimize", str(spec), "--leg-length", "0.45", "--speed-mps", "3.5",
                              "--processes", "1", "--json", "--objective", "cost_of_locomotion"], capture_output=True, text=True,
                             timeout=300)
    assert process.returncode == 0, process.stderr
    lines = process.stderr.strip().splitlines()
    assert lines == [f"segslip: warning: [gait] height_m = 0.525 m is the spec's, kept for the robot given over it: "
                     f"height {0.525 / 0.45:.4g} leg lengths instead of the spec's {0.525 / 0.5:.4g}; set it with "
                     "[gait] height_m (--height-m on the command line)"]
