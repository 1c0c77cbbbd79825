"""CLI: segslip fixedpoint / family / stability (JSON keys, exit codes, files).

Independent route for the numbers: the stride command's engine (``segslip.stride``)
maps each printed fixed point to itself."""

import csv
import json

import pytest
from typer.testing import CliRunner

from segslip import StraightLeg, stride
from segslip.cli import app
from segslip.stride_map import STRIDE_KEYS

runner = CliRunner()
POINT_KEYS = set(STRIDE_KEYS) | {"touchdown_angle_deg", "apex_height", "apex_speed", "energy", "eigenvalue",
                                 "stable", "residual", "speed_mismatch", "iterations", "n_solutions", "root", "roots",
                                 # issue 4's cost keys
                                 "ground_stored", "mobility", "peak_knee_torque"}


def run(*args):
    return runner.invoke(app, list(args))


def test_fixedpoint_json_keys_and_self_map():
    result = run("fixedpoint", "--leg", "straight", "--speed", "1.6", "--height", "1.05", "--zeta", "0", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert set(data) == POINT_KEYS
    assert data["status"] == "ok" and data["residual"] <= 1e-12
    check = stride(StraightLeg(20.0), 1.05, 1.6, data["touchdown_angle_deg"])
    # JSON floats round-trip exactly; the fixed point holds to the 1e-11
    assert abs(check.apex_height - 1.05) <= 1e-11 and abs(check.apex_speed - 1.6) <= 1e-11


def test_fixedpoint_all_lists_every_gait():
    result = run("fixedpoint", "--leg", "straight", "--angle", "24", "--energy", "2.33", "--all", "--json")
    assert result.exit_code == 0, result.output
    points = json.loads(result.output)["fixed_points"]
    assert len(points) == 2 and all(set(p) == POINT_KEYS for p in points)
    assert points[0]["apex_height"] < points[1]["apex_height"]


def test_no_fixed_point_exits_3_with_reason():
    result = run("fixedpoint", "--leg", "straight", "--angle", "28", "--energy", "2.33", "--json")
    assert result.exit_code == 3
    data = json.loads(result.output)
    assert data["status"] == "no_fixed_point" and "never zero" in data["reason"]
    every = run("fixedpoint", "--leg", "straight", "--angle", "28", "--energy", "2.33", "--all", "--json")
    assert every.exit_code == 3
    listed = json.loads(every.output)
    assert listed["fixed_points"] == [] and listed["status"] == "no_fixed_point"
    table = run("fixedpoint", "--leg", "straight", "--speed", "0.2", "--height", "0.95")
    assert table.exit_code == 3 and "hip_hits_ground" in table.output


@pytest.mark.parametrize("args,message", [
    (("--angle", "24", "--energy", "2", "--speed", "1"), "exactly one of speed, height, energy"),
    (("--speed", "1.6", "--height", "1.05", "--energy", "2"), "exactly two of speed, height, energy"),
    (("--speed", "1.6", "--height", "-1"), "height must be > 0"),
    (("--angle", "100", "--energy", "2"), "touchdown_angle must be in"),
])
def test_fixedpoint_bad_input_exits_2(args, message):
    result = run("fixedpoint", *args)
    assert result.exit_code == 2
    assert message in result.output
    assert "Traceback" not in result.output


def test_family_writes_csv_and_json(tmp_path):
    out = tmp_path / "family.csv"
    result = run("family", "--leg", "straight", "--vary", "touchdown_angle", "--from", "24", "--to", "30",
                 "--energy", "2.33", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert "fold: touchdown_angle = 27.08" in result.output
    with open(out) as handle:
        rows = list(csv.DictReader(handle))
    assert rows and {row["point"] for row in rows} >= {"start", "regular", "fold"}
    out_json = tmp_path / "family.json"
    result = run("family", "--leg", "straight", "--vary", "stiffness", "--from", "20", "--to", "20.5", "--angle", "27",
                 "--energy", "2.33", "--out", str(out_json))
    assert result.exit_code == 0, result.output
    data = json.loads(out_json.read_text())
    assert any(row["point"] == "fold" for row in data["rows"])
    bad = run("family", "--vary", "touchdown_angle", "--from", "24", "--to", "30", "--energy", "2.33",
              "--out", str(tmp_path / "family.txt"))
    assert bad.exit_code == 2 and ".csv or .json" in bad.output


def test_stability_prints_window():
    result = run("stability", "--leg", "straight", "--stiffness", "25.5", "--energy", "2.274", "--from", "10",
                 "--to", "40", "--step", "1", "--json")
    assert result.exit_code == 0, result.output
    windows = json.loads(result.output)["windows"]
    assert len(windows) == 1
    # Seyfarth et al. 2002 sanity band (65-70 deg from the horizontal at ~5 m/s)
    assert 18.0 < windows[0]["from_deg"] < windows[0]["to_deg"] < 27.0
    text = run("stability", "--leg", "straight", "--stiffness", "25.5", "--energy", "2.274", "--from", "10",
               "--to", "40", "--step", "1")
    assert text.exit_code == 0 and "deg from the vertical" in text.output


def test_stability_human_output_names_the_window():
    # the window's ends are the period doubling and the fold of the same family, found by
    # the continuation in tests/test_families.py; here only the printed form is checked
    result = run("stability", "--leg", "straight", "--speed", "1.6", "--height", "1.05")
    assert result.exit_code == 0, result.output
    assert "straight leg, r = 20" in result.output and "deg from the vertical" in result.output
