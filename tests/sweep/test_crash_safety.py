"""No process outlives a segslip command, and no signal loses or invents a result
(segslip._process, segslip.sweep.process_pool):

* ``kill -9`` of a pooled sweep's parent at 20 random moments: 3 s later no process of
  the command is alive, ``--resume`` is accepted at once, and the store finally equals
  an uninterrupted run variable by variable, bit for bit;
* SIGTERM, SIGINT and SIGHUP to the parent alone and to its process group, each at 5
  moments: the command ends within 3 s with exit code 128 + the signal's number, one
  line naming the signal and the exact resume command, and no survivor;
* a lock left by a process that no longer exists is taken over with a notice; a live
  second writer is refused.

Every command runs in a session of its own (``start_new_session``), so its processes,
orphans included, are found by their session id, and a signal to its process group
reaches none of the test's.
"""

import contextlib
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from segslip.sweep import BOOKKEEPING, load_spec, open_store, run_sweep, verify_store

PLANE = """
[leg]
kind = "linear-knee"
attachment = [0.3, 0.6]
[axes]
segment_ratio = { start = 0.5, stop = 2.0, num = 150 }
knee_angle = { start = 70, stop = 150, num = 150 }
"""
CHUNK = 50  # 22,500 points in 450 chunks: many moments between two finished chunks, and more than 20 kills need
#: how long a command may take to end after a signal, and its processes to be gone
#: after a kill (the issue's bound; the watchdog's own deadline is 2 s)
BOUND = 3.0
EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGHUP: 129}


def _session_members(session: int) -> list[int]:
    """Live (not zombie) processes of the session ``session``."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2:].split()  # after "pid (comm) "
        if int(fields[3]) == session and fields[0] != "Z":
            found.append(int(stat.parent.name))
    return found


def _gone_within(session: int, seconds: float) -> list[int]:
    """The session's members still alive ``seconds`` from now (empty as soon as none)."""
    deadline = time.monotonic() + seconds
    while True:
        alive = _session_members(session)
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.05)


def _markers(store: Path) -> int:
    done = store / BOOKKEEPING / "done"
    try:
        return sum(1 for p in done.iterdir() if not p.name.endswith(".tmp"))
    except OSError:
        return 0


#: the sessions this module's commands run in: a test that fails before its command ends
#: must not leave it running (``_end_sessions``)
_SESSIONS: list[int] = []


@pytest.fixture(autouse=True)
def _end_sessions():
    """SIGKILL whatever is left of the sessions a test started, after it: a failed
    assertion in the middle of a test would otherwise leave its server or sweep running
    (a SIGINT the test sent is ignored when the suite itself was started without it)."""
    yield
    while _SESSIONS:
        session = _SESSIONS.pop()
        for pid in _session_members(session):
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)


def _popen(command: list, stderr) -> subprocess.Popen:
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=stderr, start_new_session=True)
    _SESSIONS.append(process.pid)
    return process


def _sweep(spec: Path, store: Path, err: Path) -> subprocess.Popen:
    command = [sys.executable, "-m", "segslip", "sweep", str(spec), "--out", str(store), "--processes", "2",
               "--chunk-size", str(CHUNK), "--resume"]
    with open(err, "wb") as stderr:
        return _popen(command, stderr)


@pytest.fixture(scope="module")
def plane(tmp_path_factory):
    folder = tmp_path_factory.mktemp("crash")
    spec = folder / "plane.toml"
    spec.write_text(PLANE)
    reference = folder / "reference.zarr"
    run_sweep(load_spec(spec), reference, workers=2, chunk_size=CHUNK, progress=False)
    return spec, open_store(reference)


def _identical(a, b) -> None:
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        assert a[name].dtype == b[name].dtype, name
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
    for axis in a.dims:
        assert np.array_equal(a[axis].values, b[axis].values), axis


def _handling_signals(pid: int) -> bool:
    """Whether the process catches SIGTERM yet (its handlers are installed): before
    that the interpreter is still starting, which no program can shorten."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    except OSError:
        pass
    return False


def _wait_for(process: subprocess.Popen, store: Path, moment: tuple) -> None:
    """Wait until ``moment``: ("time", s) after the command handles signals, or
    ("chunks", s) after the first chunk this run finishes (the pool is computing), or
    the command's end."""
    kind, seconds = moment
    deadline = time.monotonic() + 60
    while not _handling_signals(process.pid) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    if kind == "chunks":
        start = _markers(store)
        deadline = time.monotonic() + 60
        while _markers(store) == start and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
    deadline = time.monotonic() + seconds
    while process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)


def test_kill_minus_9_at_20_moments_leaves_no_process_and_loses_nothing(tmp_path, plane):
    spec, reference = plane
    store = tmp_path / "killed.zarr"
    rng = random.Random(20261222)
    kills = 0
    for trial in range(20):
        # every fourth kill at a random time from the start (while loading, creating the
        # store or starting the pool); the others while the pool computes
        moment = ("time", rng.uniform(0.1, 2.0)) if trial % 4 == 0 else ("chunks", rng.uniform(0.0, 0.6))
        err = tmp_path / f"err{trial}"
        process = _sweep(spec, store, err)
        _wait_for(process, store, moment)
        if process.poll() is not None:
            assert process.returncode == 0, err.read_text()  # finished before the kill: fine
            break
        os.kill(process.pid, signal.SIGKILL)
        process.wait()
        kills += 1
        assert _gone_within(process.pid, BOUND) == [], f"kill {trial} at {moment}: survivors"
        text = err.read_text()
        assert "being written" not in text and "locked by" not in text, text  # the previous kill's lock is free
    assert kills >= 15, f"only {kills} kills landed before the sweep finished"
    final = subprocess.run([sys.executable, "-m", "segslip", "sweep", str(spec), "--out", str(store),
                            "--processes", "2", "--chunk-size", str(CHUNK), "--resume"],
                           capture_output=True, text=True, timeout=300)
    assert final.returncode == 0, final.stderr
    assert "being written" not in final.stderr and "locked by" not in final.stderr
    assert verify_store(store).ok
    _identical(reference, open_store(store))


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP], ids=lambda s: s.name)
@pytest.mark.parametrize("target", ["parent", "group"])
def test_signal_ends_the_sweep_within_3_s_with_one_line(tmp_path, plane, signum, target):
    spec, _ = plane
    rng = random.Random(int(signum) * 10 + (target == "group"))
    moments = [("time", 0.0), ("time", rng.uniform(0.2, 1.5))] + [("chunks", rng.uniform(0, 0.5)) for _ in range(3)]
    for k, moment in enumerate(moments):
        err = tmp_path / f"err{k}"
        store = tmp_path / f"signalled{k}.zarr"
        process = _sweep(spec, store, err)
        _wait_for(process, store, moment)
        assert process.poll() is None, "the sweep ended before the signal"
        sent = time.monotonic()
        if target == "group":
            os.killpg(process.pid, signum)
        else:
            os.kill(process.pid, signum)
        try:
            code = process.wait(timeout=BOUND)
        except subprocess.TimeoutExpired:
            process.kill()
            pytest.fail(f"{signum.name} to the {target} at {moment}: no exit within {BOUND} s")
        took = time.monotonic() - sent
        assert code == EXIT[signum], (moment, code, err.read_text())
        lines = [line for line in err.read_text().splitlines() if line.strip()]
        assert len(lines) == 1, lines
        assert f"interrupted ({signum.name})" in lines[0], lines[0]
        assert _gone_within(process.pid, BOUND - took) == [], f"{signum.name} at {moment}: survivors"
        if not store.exists():  # ended before the store was made: nothing to resume
            continue
        assert f"segslip sweep {spec} --out {store} --processes 2 --chunk-size {CHUNK} --resume" in lines[0]
        report = verify_store(store)
        assert not report.bad_chunks and not [p for p in report.problems if "performance index" not in p], \
            report.text()


def test_a_lock_left_by_a_dead_process_is_taken_over(tmp_path, capsys):
    from segslip.sweep import SweepStore
    from segslip.sweep._chunks import chunk_shape_for

    spec_text = """
[leg]
kind = "straight"
[axes]
stiffness = [15.0, 20.0]
"""
    path = tmp_path / "spec.toml"
    path.write_text(spec_text)
    spec = load_spec(path)
    store_path = tmp_path / "store.zarr"
    store = SweepStore.create(store_path, spec, chunk_shape_for(spec.shape, 1))
    store.close()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()  # a pid that no longer runs
    (store_path / BOOKKEEPING / "lock").write_text(f"{dead.pid}\n")
    resumed = SweepStore.open_for_resume(store_path, spec, chunk_shape_for(spec.shape, 1))
    try:
        err = capsys.readouterr().err
        assert f"left by segslip pid {dead.pid}, which no longer runs: taken over" in err
        assert err.count("\n") == 1
        # a live second writer is refused, naming the holder (this process)
        with pytest.raises(ValueError, match=f"being written by another segslip process \\(pid {os.getpid()}\\)"):
            SweepStore.open_for_resume(store_path, spec, chunk_shape_for(spec.shape, 1))
    finally:
        resumed.close()
    # released cleanly: no pid is left behind, so the next writer says nothing
    assert (store_path / BOOKKEEPING / "lock").read_text() == ""
    SweepStore.open_for_resume(store_path, spec, chunk_shape_for(spec.shape, 1)).close()
    assert capsys.readouterr().err == ""


def test_a_second_live_writer_is_refused_cleanly_on_the_command_line(tmp_path, plane):
    spec, _ = plane
    store = tmp_path / "busy.zarr"
    first = _sweep(spec, store, tmp_path / "first")
    try:
        _wait_for(first, store, ("chunks", 0.0))
        second = subprocess.run([sys.executable, "-m", "segslip", "sweep", str(spec), "--out", str(store),
                                 "--processes", "2", "--chunk-size", str(CHUNK), "--resume"],
                                capture_output=True, text=True, timeout=60)
        assert second.returncode == 2
        lines = second.stderr.strip().splitlines()
        assert len(lines) == 1 and f"another segslip process (pid {first.pid})" in lines[0], second.stderr
    finally:
        os.killpg(first.pid, signal.SIGTERM)
        first.wait(timeout=BOUND)
    assert _gone_within(first.pid, BOUND) == []


# ------------------------------------------------------------------ the other commands with workers
def _start(args: list, tmp_path: Path, name: str) -> tuple[subprocess.Popen, Path]:
    err = tmp_path / name
    with open(err, "wb") as stderr:
        process = _popen([sys.executable, "-m", "segslip", *args], stderr)
    return process, err


def _wait_for_members(process: subprocess.Popen, count: int, seconds: float = 120.0) -> None:
    """Wait until the command's session has ``count`` live processes (its workers started)."""
    deadline = time.monotonic() + seconds
    while len(_session_members(process.pid)) < count and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert process.poll() is None and len(_session_members(process.pid)) >= count, "the workers never started"


@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM"])
def test_the_study_killed_mid_run_leaves_no_process(tmp_path, how):
    out = tmp_path / "paper-out"
    process, err = _start(["paper", "--grid", "small", "--out", str(out), "--processes", "2"], tmp_path, "paper")
    _wait_for_members(process, 3)  # the parent and its two pool workers
    time.sleep(random.Random(7).uniform(0.5, 2.0))  # into the study's sweeps
    assert process.poll() is None, "the study ended before the signal"
    os.kill(process.pid, getattr(signal, how))
    code = process.wait(timeout=BOUND)
    assert _gone_within(process.pid, BOUND) == []
    if how == "SIGTERM":
        lines = [line for line in err.read_text().splitlines() if line.strip()]
        assert code == 143 and len(lines) == 1 and "interrupted (SIGTERM)" in lines[0], lines
    # the folder the killed study left is its own: the same command may run into it again
    from segslip.studies._output import check_output_folder

    assert (out / "paper-manifest.json").is_file()
    check_output_folder(out)


def test_a_dask_local_cluster_dies_with_a_killed_sweep(tmp_path, plane):
    spec, _ = plane
    store = tmp_path / "dask.zarr"
    process, _ = _start(["sweep", str(spec), "--out", str(store), "--workers", "2", "--chunk-size", str(CHUNK)],
                        tmp_path, "dask")
    _wait_for_members(process, 3)  # the parent and two Dask worker processes (at least)
    _wait_for(process, store, ("chunks", 0.2))
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    assert _gone_within(process.pid, BOUND) == []


@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM", "SIGINT"])
def test_explore_killed_while_serving_leaves_no_process(tmp_path, how):
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    process, err = _start(["explore", "--port", str(port)], tmp_path, "explore")
    _wait_for_members(process, 2)  # the server and its plane worker
    deadline = time.monotonic() + 120
    while process.poll() is None and time.monotonic() < deadline:  # serving: the port answers
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            break
        except OSError:
            time.sleep(0.1)
    assert process.poll() is None
    os.kill(process.pid, getattr(signal, how))
    code = process.wait(timeout=BOUND)
    assert _gone_within(process.pid, BOUND) == []
    if how != "SIGKILL":
        lines = [line for line in err.read_text().splitlines() if line.strip()]
        assert code == EXIT[getattr(signal, how)], (code, lines)
        assert len(lines) == 1 and f"interrupted ({how})" in lines[0], lines


def test_a_killed_worker_ends_the_sweep_with_one_line_and_a_resumable_store(tmp_path, plane):
    spec, reference = plane
    store = tmp_path / "oom.zarr"
    process = _sweep(spec, store, tmp_path / "err")
    _wait_for(process, store, ("chunks", 0.1))
    workers = [pid for pid in _session_members(process.pid) if pid != process.pid
               and "resource_tracker" not in Path(f"/proc/{pid}/cmdline").read_text()]
    os.kill(workers[0], signal.SIGKILL)  # what the out-of-memory killer does
    code = process.wait(timeout=30)
    lines = [line for line in (tmp_path / "err").read_text().splitlines() if line.strip()]
    assert code == 1 and len(lines) == 1, lines
    assert "a worker process died" in lines[0] and "--resume" in lines[0], lines[0]
    assert _gone_within(process.pid, BOUND) == []
    report = verify_store(store)
    assert report.chunks_done > 0 and not report.bad_chunks, report.text()
    run_sweep(load_spec(spec), store, workers=2, resume=True, progress=False)
    _identical(reference, open_store(store))
