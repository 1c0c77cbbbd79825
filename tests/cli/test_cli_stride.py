"""CLI: segslip --version, segslip stride (human and JSON), bad input -> exit 2."""

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from segslip import LinearKneeLeg, __version__, stride
from segslip.cli import app
from segslip.stride_map import STRIDE_KEYS

runner = CliRunner()


def test_version():
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and __version__ in result.output


def test_stride_json_matches_the_api():
    result = runner.invoke(app, ["stride", "--leg", "linear-knee", "--p1", "0.3", "--p2", "0.6", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert list(data) == list(STRIDE_KEYS)
    api = stride(LinearKneeLeg(20.0, 1.0, 110.0, attachment=(0.3, 0.6), damping_ratio=0.1), 1.05, 1.6, 25.0)
    for key in STRIDE_KEYS:
        assert data[key] == getattr(api, key)  # JSON round-trips floats exactly


def test_stride_human_output_and_failure_is_not_an_error():
    result = runner.invoke(app, ["stride", "--leg", "straight", "--angle", "60"])
    assert result.exit_code == 0
    assert "liftoff_descending" in result.output


@pytest.mark.parametrize(
    "args,name",
    [
        (["--stiffness", "0"], "stiffness"),
        (["--stiffness", "nan"], "stiffness"),
        (["--leg", "linear-knee", "--ratio", "-1"], "segment_ratio"),
        (["--leg", "linear-knee", "--knee-angle", "180"], "knee_angle"),
        (["--leg", "linear-knee", "--p1", "0"], "p1"),
        (["--leg", "linear-knee", "--p2", "1.5"], "p2"),
        (["--zeta", "-0.1"], "damping_ratio"),
        (["--ground-stiffness-ratio", "0"], "stiffness_ratio"),
        (["--ground-zeta", "-1"], "damping_ratio"),
        (["--height", "0"], "height"),
        (["--speed", "-1"], "speed"),
        (["--angle", "95"], "touchdown_angle"),
        (["--leg", "pogo"], "--leg"),
        (["--normalization", "mass"], "--normalization"),
        (["--damping", "dry"], "--damping"),
        (["--speed", "fast"], "--speed"),
    ],
)
def test_bad_input_exits_2_with_one_clear_message(args, name):
    result = runner.invoke(app, ["stride", *args])
    assert result.exit_code == 2
    assert name in result.output
    assert "Traceback" not in result.output


def test_bad_input_from_a_real_process_has_no_traceback():
    process = subprocess.run([sys.executable, "-m", "segslip.cli", "stride", "--zeta", "-1"],
                             capture_output=True, text=True)
    assert process.returncode == 2
    assert process.stderr.strip().count("\n") == 0 and "damping_ratio" in process.stderr
    assert "Traceback" not in process.stderr


def test_negative_touchdown_angles_run_and_fail_by_name():
    """``segslip stride`` takes the angles ``segslip.stride`` takes, (-90, 90): a negative
    one puts the foot behind the hip. Routes: the API call for the same stride (JSON
    round-trips floats exactly); the lossless stride from rest at -5 deg conserves the
    energy E = h + v^2/2 (an identity of the passive map), while +5 deg from rest runs
    backwards and fails by name; the fixed-point command keeps its own range [0, 90),
    where a solved gait's angle lies."""
    from segslip import StraightLeg

    leg = StraightLeg(20.0)
    shown = json.loads(runner.invoke(app, ["stride", "--leg", "straight", "--speed", "0", "--touchdown-angle", "-5",
                                           "--json"]).output)
    api = stride(leg, 1.05, 0.0, -5.0)
    assert shown["status"] == api.status == "ok" and shown["apex_height"] == api.apex_height
    mirrored = stride(leg, 1.05, 0.0, -5.0, losses=False)
    forward = stride(leg, 1.05, 0.0, 5.0, losses=False)  # runs backwards: the failure bounces_backward
    assert forward.status == "bounces_backward" and mirrored.ok
    # 1e-9: the integrator's tolerance on the energy level (tests/gaits/test_viability.py, identity d)
    assert abs(mirrored.apex_height + 0.5 * mirrored.apex_speed ** 2 - 1.05) < 1e-9
    failed = json.loads(runner.invoke(app, ["stride", "--leg", "straight", "--speed", "0.5", "--touchdown-angle",
                                            "-1", "--json"]).output)
    assert failed["status"] == stride(leg, 1.05, 0.5, -1.0).status == "liftoff_descending"
    assert failed["apex_height"] is None and failed["reason"]
    for command, flags, valid in ((["stride"], ["--touchdown-angle", "-90"], "(-90, 90)"),
                                  (["fixedpoint"], ["--touchdown-angle", "-5", "--energy", "2.33"], "[0, 90)")):
        bad = runner.invoke(app, [*command, *flags])
        assert bad.exit_code == 2 and valid in bad.output, bad.output
        assert len(bad.output.strip().splitlines()) == 1
