"""``segslip viability`` (docs/model.md "Viability").

Independent routes: ``segslip.viability`` called here on a leg built in the test (the
command builds its own from the flags); the robot's units converted here by hand
(E = h + v^2/(2 g) over l0, heights times l0); the written files read back with xarray
and checked as images by their PNG signature.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import segslip
from segslip.cli import app

runner = CliRunner()
GRID = ("--heights", "30", "--angles", "21")


def _api(leg, **gait):
    return segslip.viability(leg, heights=30, touchdown_angles=np.linspace(-10.0, 70.0, 21), **gait)


def test_summary_and_json_are_the_api_kernel():
    result = runner.invoke(app, ["viability", "--leg", "straight", "--energy", "2.33", *GRID, "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    data = _api(segslip.StraightLeg(20.0), energy=2.33)
    assert report["viable_heights"] == int(data.viable_height.sum())
    assert report["viable_fraction"] == float(data.viable.mean())
    heights = data.height.values
    viable = data.viable_height.values
    assert report["kernel"][0][0] == heights[viable][0] and report["kernel"][-1][1] == heights[viable][-1]
    assert sum(np.count_nonzero((heights >= lo) & (heights <= hi)) for lo, hi in report["kernel"]) == viable.sum()
    text = runner.invoke(app, ["viability", "--leg", "straight", "--energy", "2.33", *GRID])
    assert text.exit_code == 0
    assert f"viable heights: {report['viable_heights']} of 30" in text.output


def test_default_gait_energy_and_leg():
    """Without a gait the default apex's energy (1.05 + 1.6^2/2); without --leg the declared leg."""
    result = runner.invoke(app, ["viability", *GRID, "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["energy"] == pytest.approx(1.05 + 0.5 * 1.6 ** 2, rel=1e-15)
    assert report["leg"]["kind"] == "linear-knee"
    assert report["viable_heights"] == int(_api(segslip.LinearKneeLeg(), energy=1.05 + 0.5 * 1.6 ** 2)
                                           .viable_height.sum())


def test_out_writes_the_dataset_and_the_figure(tmp_path):
    folder = tmp_path / "kernel"
    result = runner.invoke(app, ["viability", "--leg", "rotational-knee", "--energy", "3.5", *GRID,
                                 "--out", str(folder)])
    assert result.exit_code == 0, result.output
    assert "wrote" in result.output
    stored = xr.open_dataset(folder / "viability.nc", engine="scipy")
    data = _api(segslip.RotationalKneeLeg(), energy=3.5)
    assert np.array_equal(stored.viable.values, data.viable.values)
    assert np.array_equal(stored.status.values, data.status.values)
    assert np.array_equal(stored.next_height.values, data.next_height.values, equal_nan=True)
    assert stored.attrs["rule"] == data.attrs["rule"]
    assert (folder / "viability.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_robot_gives_si_heights(tmp_path):
    """vibly's SLIP robot (80 kg, 8,200 N/m, 1 m leg): the apex 0.85 m at 5.5 m/s gives the
    energy; heights come back in metres too."""
    args = ["viability", "--leg", "straight", "--mass", "80", "--leg-length", "1.2", "--leg-stiffness", "8200",
            "--speed-mps", "5.5", "--height-m", "0.85", *GRID]
    result = runner.invoke(app, [*args, "--json", "--out", str(tmp_path / "robot")])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    energy = (0.85 + 5.5 ** 2 / (2 * 9.81)) / 1.2
    assert report["energy"] == pytest.approx(energy, rel=1e-12)
    assert report["energy_j"] == pytest.approx(80 * 9.81 * 1.2 * energy, rel=1e-12)
    assert report["leg"]["stiffness"] == pytest.approx(8200 * 1.2 / (80 * 9.81), rel=1e-12)
    for run, metres in zip(report["kernel"], report["kernel_m"]):
        assert metres == pytest.approx([1.2 * run[0], 1.2 * run[1]], rel=1e-12)
    stored = xr.open_dataset(tmp_path / "robot" / "viability.nc", engine="scipy")
    assert np.allclose(stored.height_m.values, 1.2 * stored.height.values, rtol=1e-15)
    text = runner.invoke(app, args)
    assert text.exit_code == 0 and " m)" in text.output and " J)" in text.output


@pytest.mark.parametrize("args,message", [
    (("--energy", "0.2"), "energy must exceed the lowest touchdown height"),
    (("--energy", "-1"), "--energy must be > 0"),
    (("--energy", "2", "--speed", "1"), "not both"),
    (("--heights", "0"), "--heights must be at least 1"),
    (("--angles", "0"), "--angles must be at least 1"),
    (("--heights", "100000", "--angles", "100000"), "at most 4,000,000 cells"),
    (("--angle-min", "-95"), "--angle-min must be in (-90, 90)"),
    (("--angle-max", "90"), "--angle-max must be in (-90, 90)"),
    (("--angle-min", "30", "--angle-max", "10"), "--angle-min must be below --angle-max"),
    (("--out", "/nonexistent-segslip-folder/kernel"), "does not exist"),
])
def test_bad_input_exits_2_with_one_line(args, message):
    result = runner.invoke(app, ["viability", "--leg", "straight", *args])
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines() if result.stderr else result.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines
