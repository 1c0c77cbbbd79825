"""The command line's failure modes and start-up: parse errors in one line, Ctrl-C,
filesystem errors, and ``--help`` without the numerical stack.

Independent routes: real subprocesses (what a user's shell sees: exit status, stderr),
the interpreter's own module table (``sys.modules`` printed at exit) for what
``--help`` imports, and the kernel (a read-only tmpfs mount) for a read-only folder.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import pytest
import typer
from typer.testing import CliRunner

from segslip.cli import app

runner = CliRunner()


def _command_paths(command, path=()):
    """Every command and group of the click tree (plugins included), as argument lists."""
    yield list(path)
    for name, sub in sorted(getattr(command, "commands", {}).items()):
        yield from _command_paths(sub, path + (name,))


COMMANDS = list(_command_paths(typer.main.get_command(app)))
HEAVY = ("numba", "scipy", "numpy", "xarray", "zarr", "matplotlib")


def _segslip(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "segslip.cli", *args], capture_output=True, text=True,
                          timeout=120, **kwargs)


@pytest.mark.parametrize("command", COMMANDS, ids=[" ".join(c) or "segslip" for c in COMMANDS])
def test_help_loads_neither_numba_nor_scipy(command):
    """`segslip [CMD] --help` in a fresh interpreter: the modules loaded when it exits
    (an atexit hook prints sys.modules) include none of the numerical stack."""
    code = textwrap.dedent(f"""
        import atexit, sys
        atexit.register(lambda: print("LOADED", sorted(m for m in {HEAVY!r} if m in sys.modules), file=sys.stderr))
        sys.argv = ["segslip", *{command!r}, "--help"]
        from segslip._entry import main  # the segslip script's
        main()
    """)
    process = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert process.returncode == 0, process.stderr
    assert "Usage:" in process.stdout
    assert "LOADED []" in process.stderr, process.stderr


@pytest.mark.parametrize("args, expected", [
    (["stride", "--no-such-option"], "No such option: --no-such-option"),
    (["stride", "--damping-ratio"], "'--damping-ratio' requires an argument"),
    (["stride", "extra"], "unexpected extra argument"),
    (["no-such-command"], "No such command"),
    (["family", "--vary", "speed"], "Missing option"),
    (["sweep"], "Missing argument"),
    (["stride", "--json=yes"], "does not take a value"),
])
def test_parse_errors_take_one_line_and_exit_2(args, expected):
    """typer's parse errors: exit 2 and one line on stderr (no usage block, no box)."""
    process = _segslip(*args)
    assert process.returncode == 2, process.stderr
    assert expected.lower() in process.stderr.lower()
    assert process.stderr.strip().count("\n") == 0 and process.stdout == ""


def test_bad_values_name_what_was_typed_in_a_real_process():
    """The old spelling typed is the one named, and the setting's own name beside it."""
    process = _segslip("stride", "--zeta", "-0.1")
    assert process.returncode == 2
    assert process.stderr.strip() == ("segslip: error: --zeta: damping_ratio must be >= 0, got -0.1 "
                                      "(valid range: [0, inf))")
    leg = _segslip("fixedpoint", "--leg", "linear_knee")
    assert leg.returncode == 2 and leg.stderr.count("\n") == 1
    assert "--leg" in leg.stderr and "'linear-knee'" in leg.stderr and "'linear_knee'" in leg.stderr


@pytest.mark.parametrize("signum, exit_code", [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)],
                         ids=["SIGINT", "SIGTERM", "SIGHUP"])
def test_ctrl_c_is_one_line_and_exit_130(signum, exit_code):
    """SIGINT, SIGTERM or SIGHUP while a command runs: `segslip: interrupted (SIGNAL)`,
    exit 128 + the signal's number, no traceback. The command is a stand-in that waits
    (registered on the real app in the child), so the signal surely arrives while it runs."""
    code = textwrap.dedent("""
        import sys, time
        from segslip._entry import main  # the segslip script's
        from segslip.cli import app

        @app.command("wait")
        def wait():
            print("ready", flush=True)
            time.sleep(60)

        sys.argv = ["segslip", "wait"]
        main()
    """)
    process = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    assert process.stdout.readline().strip() == "ready"
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == exit_code
    assert stderr.strip() == f"segslip: interrupted ({signum.name})"


@pytest.mark.parametrize("signum, exit_code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)], ids=["SIGINT", "SIGTERM"])
def test_a_signal_turned_into_another_error_is_still_the_signal(signum, exit_code):
    """A signal that arrives inside code which turns its KeyboardInterrupt into another
    error (an extension module's import reports "numba._devicearray failed to import",
    as a group SIGINT during a sweep's start-up once gave): one line and 128 + the
    signal, not a traceback and exit 1. The stand-in raises that ImportError from the
    interrupt."""
    code = textwrap.dedent(f"""
        import os, signal, time
        import segslip.cli
        from segslip._entry import main

        def run():
            try:
                os.kill(os.getpid(), {int(signum)})
                time.sleep(30)
            except KeyboardInterrupt:
                raise ImportError("numba._devicearray failed to import")
            return 0

        segslip.cli.run = run
        main()
    """)
    process = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert process.returncode == exit_code, process.stderr
    assert process.stderr.strip() == f"segslip: interrupted ({signum.name})"


def test_filesystem_problems_on_paths_are_one_line_exit_2(tmp_path):
    """A spec that is a folder, an --out that is a folder, a dangling symlink, a missing
    folder: exit 2, one line each, naming the path."""
    (tmp_path / "spec.toml").mkdir()
    dangling = tmp_path / "gone.png"
    dangling.symlink_to(tmp_path / "nowhere" / "gone.png")
    (tmp_path / "folder.png").mkdir()
    dangling.with_suffix(".csv").symlink_to(tmp_path / "nowhere.csv")
    cases = [
        (["sweep", str(tmp_path / "spec.toml"), "--out", str(tmp_path / "s.zarr")], "is a folder"),
        (["plot", "legs", "--out", str(dangling)], "symbolic link to nothing"),
        (["plot", "legs", "--out", str(tmp_path / "folder.png")], "is a folder"),
        (["plot", "legs", "--out", str(tmp_path / "missing" / "legs.png")], "does not exist"),
        (["family", "--vary", "speed", "--from", "1", "--to", "2", "--out", str(dangling.with_suffix(".csv"))],
         "symbolic link to nothing"),
    ]
    for args, expected in cases:
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert expected in result.output and result.output.strip().count("\n") == 0, (args, result.output)


def test_an_os_error_inside_a_command_is_one_line_exit_2(tmp_path, monkeypatch):
    """A disk that fills while the table is written (ENOSPC raised by the writer): the one
    place that handles bad input reports it in one line, exit 2."""
    import errno

    from segslip.gaits import GaitTable

    def full(self, path, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(GaitTable, "to_csv", full)
    out = tmp_path / "f.csv"
    result = runner.invoke(app, ["family", "--leg", "straight", "--vary", "touchdown_angle", "--from", "26",
                                 "--to", "26.2", "--energy", "2.33", "--max-points", "5", "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert result.output.strip() == f"segslip: error: No space left on device: {out}"


@pytest.fixture
def read_only_folder(tmp_path):
    """A read-only tmpfs (root only; skipped where mounting is not allowed)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a read-only tmpfs needs root")
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=1m", "tmpfs", str(folder)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def test_a_read_only_folder_is_refused_before_any_work(read_only_folder):
    """--out in a read-only file system: exit 2, one line naming the folder."""
    for args in (["plot", "legs", "--out", str(read_only_folder / "legs.png")],
                 ["paper", "--out", str(read_only_folder / "paper")]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, (args, result.output)
        assert "not writable" in result.output and result.output.strip().count("\n") == 0
