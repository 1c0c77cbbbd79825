"""The small sweep both store test files run: its spec, chunk size and fixtures (a
module of its own, not a conftest, so it does not shadow tests/conftest.py)."""

import pytest

from segslip.sweep import load_spec, run_sweep

SPEC = """
[leg]
kind = "linear-knee"
attachment = [0.3, 0.6]
[axes]
segment_ratio = { start = 0.6, stop = 1.6, num = 6, scale = "log" }
knee_angle = { start = 80, stop = 140, num = 4 }
"""
CHUNK = 4  # 24 points -> 6 chunks of 4


@pytest.fixture(scope="module")
def spec_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "spec.toml"
    path.write_text(SPEC)
    return path


@pytest.fixture(scope="module")
def uninterrupted(spec_path):
    return run_sweep(load_spec(spec_path), None, workers=1, progress=False).dataset


@pytest.fixture(scope="module")
def finished(tmp_path_factory, spec_path):
    """A finished store; tests copy it before damaging it."""
    store = tmp_path_factory.mktemp("finished") / "store.zarr"
    run_sweep(load_spec(spec_path), store, workers=1, chunk_size=CHUNK, progress=False)
    return store


def copy_store(store, where):
    """A copy of ``store`` in the folder ``where`` (links copied as links)."""
    import shutil

    target = where / "copy.zarr"
    shutil.copytree(store, target, symlinks=True)
    return target


def mounted_tmpfs(tmp_path, size: str):
    """A tmpfs of ``size`` at ``tmp_path/mnt`` for the block's test, unmounted after (root
    only: a real full or read-only file system, which chmod cannot give root, who ignores
    permissions); the test is skipped, saying why, where it cannot be mounted."""
    import os
    import subprocess

    if os.geteuid() != 0:
        pytest.skip("needs root to mount a tmpfs (a real full and read-only file system)")
    where = tmp_path / "mnt"
    where.mkdir()
    result = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)], capture_output=True)
    if result.returncode != 0:
        where.rmdir()
        pytest.skip(f"cannot mount a tmpfs: {result.stderr.decode().strip()}")
    yield where
    subprocess.run(["umount", "-l", str(where)], check=False)


def one_line_error(result, *needles):
    """A CLI result that is bad input: exit 2, one ``segslip: error:`` line holding each
    of ``needles``."""
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert result.exit_code == 2, result.output
    assert len(lines) == 1 and lines[0].startswith("segslip: error:"), result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
