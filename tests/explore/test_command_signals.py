"""``segslip explore`` ended by a signal: one line, naming the signal and that the page
stopped, and exit code 128 + the signal's number, as every segslip command.

Independent route: a real process (what a user's shell sees: exit status, stderr), its
server found serving by the line it prints, the signal sent by this test.
"""

from __future__ import annotations

import signal
import subprocess
import sys

import pytest


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A small stored plane, so the command serves at once (no live plane computed)."""
    from segslip.sweep import SweepSpec, run_sweep

    path = tmp_path_factory.mktemp("explore") / "plane.zarr"
    spec = SweepSpec.create("linear-knee", axes={"segment_ratio": [0.9, 1.1], "knee_angle": [100.0, 125.0]})
    run_sweep(spec, path, workers=1, progress=False)
    return path


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_a_signal_stops_explore_with_one_line(store, signum, code):
    process = subprocess.Popen([sys.executable, "-m", "segslip", "explore", str(store)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        line = process.stdout.readline()
        assert line.startswith("segslip explore: serving http://127.0.0.1:"), (line, process.stderr.read())
        process.send_signal(signum)
        _, stderr = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == code, stderr
    assert stderr.splitlines() == [f"segslip: interrupted ({signum.name}); segslip explore stopped"], stderr
