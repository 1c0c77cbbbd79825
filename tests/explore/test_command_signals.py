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


@pytest.mark.parametrize("group", [False, True], ids=["to the server", "to its process group (Ctrl-C)"])
def test_sigint_while_a_plane_is_computing_ends_within_3_s_with_one_line(group):
    """A live page whose plane is being computed (a request of the page starts it) ends on
    SIGINT within 3 s, exit 130, with the one line and no traceback of the plane's thread
    or the worker. Route: a real process, its page requested over HTTP, the signal sent
    here to it or to its whole group as a terminal's Ctrl-C is."""
    import os
    import time
    import urllib.request

    process = subprocess.Popen([sys.executable, "-m", "segslip", "explore"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        line = process.stdout.readline()
        assert line.startswith("segslip explore: serving http://127.0.0.1:"), (line, process.stderr.read())
        url = line.split("serving ", 1)[1].split(" ", 1)[0]
        with urllib.request.urlopen(url, timeout=30) as response:  # the tab's session starts its plane
            assert response.status == 200
        time.sleep(0.3)  # the paper plane takes seconds: it is computing now
        start = time.perf_counter()
        if group:
            os.killpg(process.pid, signal.SIGINT)
        else:
            process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=30)
        seconds = time.perf_counter() - start
    finally:
        process.kill()
    assert process.returncode == 130, stderr
    assert stderr.splitlines() == ["segslip: interrupted (SIGINT); segslip explore stopped"], stderr
    assert seconds < 3.0
