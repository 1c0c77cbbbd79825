"""``segslip loads`` (issue 12: how the internal loads grow as the rest knee angle nears
0 or 180 deg) and the progress of ``segslip check-passive`` (issue 11 item 6)."""

from __future__ import annotations

import csv
import json
import math

import pytest
from typer.testing import CliRunner

import segslip
from segslip import cost
from segslip.cli import app

runner = CliRunner()


def test_json_rows_equal_independent_fixed_points():
    """Independent route: for each rest knee angle, the fixed point solved here by
    ``segslip.fixed_point`` and its loads by ``cost.peak_loads`` (the compiled fast
    route; the command reports the scan-and-refine ``peak_internal_forces``)."""
    result = runner.invoke(app, ["loads", "--leg", "rotational-knee", "--knee-angles", "20,90,175", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert [row["knee_angle"] for row in data["rows"]] == [20.0, 90.0, 175.0]
    assert data["units"]["peak_knee_torque"] == "m g l0" and data["units"]["peak_spring_force"] == "m g l0"
    for row in data["rows"]:
        leg = segslip.RotationalKneeLeg(20.0, 1.0, row["knee_angle"])
        gait = segslip.fixed_point(leg, speed=1.6, height=1.05)
        if not gait.ok:
            assert row["status"] == "no_fixed_point" and row["peak_knee_torque"] is None
            continue
        peaks = cost.peak_loads(leg, gait)
        for name in cost.LOAD_PEAKS:
            # two maximisers of the same curve (grid + bounded Brent vs grid + golden): rounding
            assert row[name] == pytest.approx(peaks[name], rel=1e-9), name
    assert [row["status"] for row in data["rows"]][:2] == ["ok", "ok"]  # so the loop compared numbers


def test_text_table_shows_the_growth_near_the_folded_knee():
    """Independent route: the isosceles leg's closed form (tests/cost/test_loads.py):
    with p1 = p2 the leg is a straight spring at every phi0 and tau_peak * 2 sin(phi0/2)
    tends to the peak leg force as phi0 -> 0."""
    result = runner.invoke(app, ["loads", "--p1", "0.5", "--p2", "0.5", "--knee-angles", "5,90,179"])
    assert result.exit_code == 0, result.output
    rows = [line.split() for line in result.stdout.splitlines() if not line.startswith("#")][1:]
    assert [row[0] for row in rows] == ["5", "90", "179"] and all(row[1] == "ok" for row in rows)
    force, torque = float(rows[0][2]), float(rows[0][3])
    # O(sin^2(phi0/2)) correction at 5 deg: 0.2 %; the table prints 6 digits
    assert torque * 2 * math.sin(math.radians(2.5)) == pytest.approx(force, rel=3e-3)
    assert float(rows[0][3]) > float(rows[1][3]) > float(rows[2][3])


def test_csv_and_figure_outputs(tmp_path):
    """Independent route: the CSV read back with the csv module equals the JSON rows;
    the figure file is a PNG (its signature)."""
    table = tmp_path / "loads.csv"
    result = runner.invoke(app, ["loads", "--knee-angles", "40,120", "--out", str(table), "--json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)["rows"]
    with open(table, newline="") as handle:
        read = list(csv.DictReader(handle))
    assert [float(row["knee_angle [deg]"]) for row in read] == [40.0, 120.0]
    assert [float(row["peak_knee_torque [m g l0]"]) for row in read] == [row["peak_knee_torque"] for row in rows]
    figure = tmp_path / "loads.png"
    assert runner.invoke(app, ["loads", "--knee-angles", "40,120", "--out", str(figure)]).exit_code == 0
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("arguments, flag", [
    (["--leg", "straight"], "--leg"),
    (["--knee-angles", "0,90"], "--knee-angles"),
    (["--knee-angles", "90,180"], "--knee-angles"),
    (["--knee-angles", "ninety"], "--knee-angles"),
    (["--out", "loads.txt"], "--out"),
    (["--speed", "-1"], "--speed"),
])
def test_bad_input_is_one_line_naming_the_flag(arguments, flag):
    """Independent route: the documented ranges (phi0 in (0, 180), a knee leg, the
    output suffixes)."""
    result = runner.invoke(app, ["loads", *arguments])
    assert result.exit_code == 2
    message = result.output.strip()
    assert flag in message and "\n" not in message and "Traceback" not in message


def test_check_passive_progress_stays_off_stdout():
    """Independent route: the contract: progress goes to stderr only when it is a
    terminal, so --json output parses and the text table is unchanged."""
    from segslip.cli._cost import case_progress

    result = runner.invoke(app, ["check-passive", "--zetas", "0.1", "--ground-stiffness-ratios", "100", "--json"])
    assert result.exit_code == 0
    assert json.loads(result.output)["rows"][0]["status"] == "ok"
    with case_progress(2, enabled=False) as progress:
        assert progress is None
    with case_progress(2, enabled=True) as progress:  # draws on stderr; must accept the table's calls
        progress(1, 2, {"actuator": "hip_torque", "zeta": 0.1, "ground_stiffness_ratio": 100.0, "status": "ok"})
