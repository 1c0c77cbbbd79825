"""An integer too large for a float (10**400) is bad input like inf: a ValueError that
names the parameter, on the leg's constructor and on a stride's apex, and a one-line
CLI error with exit 2 (independent route: Python's own float() overflows on it)."""

import subprocess
import sys

import pytest

import segslip

HUGE = 10**400


def test_python_float_cannot_hold_it():
    with pytest.raises(OverflowError):
        float(HUGE)


def test_leg_parameter():
    with pytest.raises(ValueError, match=r"^stiffness must be finite, got an integer of 401 digits$"):
        segslip.StraightLeg(HUGE)


@pytest.mark.parametrize("name", ["height", "speed"])
def test_stride_apex(name):
    apex = {"height": 1.05, "speed": 1.6, "touchdown_angle": 25.0, name: HUGE}
    with pytest.raises(ValueError, match=rf"^{name} must be finite"):
        segslip.stride(segslip.StraightLeg(20.0), **apex)


def test_cli_flag():
    run = subprocess.run([sys.executable, "-m", "segslip.cli", "stride", "--stiffness", str(HUGE)],
                         capture_output=True, text=True)
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "--stiffness" in run.stderr
