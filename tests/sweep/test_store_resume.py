"""The store never loses work: a sweep killed with SIGKILL at a random chunk, then
resumed, equals an uninterrupted run bit for bit; chunks without a completion marker
are recomputed; a store from another spec is refused (segslip.sweep)."""

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from segslip.cli import app
from segslip.sweep import BOOKKEEPING, open_store
from segslip.sweep import OUTPUTS, load_spec, run_sweep

from store_cases import CHUNK, SPEC, spec_path, uninterrupted  # noqa: F401 (fixtures)


def _identical(a, b):
    for name in OUTPUTS:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
    for axis in a.dims:
        assert np.array_equal(a[axis].values, b[axis].values)


def _markers(store: Path) -> list:
    done = store / BOOKKEEPING / "done"
    return [p for p in done.iterdir() if not p.name.endswith(".tmp")] if done.exists() else []


def test_kill_minus_9_then_resume_equals_uninterrupted(tmp_path, spec_path, uninterrupted):
    store = tmp_path / "killed.zarr"
    env = {**os.environ, "SEGSLIP_TEST_CHUNK_DELAY": "0.25"}  # test-only: widen the window between chunks
    command = [sys.executable, "-m", "segslip.cli", "sweep", str(spec_path), "--out", str(store),
               "--processes", "1", "--chunk-size", str(CHUNK)]
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    target = random.Random(os.getpid()).randint(1, 4)  # kill after a random number of finished chunks
    deadline = time.monotonic() + 60
    while len(_markers(store)) < target and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    process.send_signal(signal.SIGKILL)
    process.wait()
    done_at_kill = len(_markers(store))
    assert 1 <= done_at_kill < 6, "the kill must land mid-sweep"
    assert not (store / BOOKKEEPING / "complete").exists()
    resumed = run_sweep(load_spec(spec_path), store, workers=1, chunk_size=CHUNK, resume=True, progress=False)
    assert resumed.chunks_skipped == done_at_kill and resumed.chunks_computed == 6 - done_at_kill
    _identical(uninterrupted, resumed.dataset)
    _identical(uninterrupted, open_store(store))
    assert len(_markers(store)) == 6


def test_chunk_without_marker_is_recomputed(tmp_path, spec_path, uninterrupted):
    store = tmp_path / "store.zarr"
    spec = load_spec(spec_path)
    run_sweep(spec, store, workers=1, chunk_size=CHUNK, progress=False)
    # a chunk whose data may be half-written: corrupt it and drop its marker and the completion flag
    marker = sorted(_markers(store))[2]
    marker.unlink()
    (store / BOOKKEEPING / "complete").unlink()
    index = marker.name.split(".")[1:]
    chunk_file = store / "cost_of_locomotion" / "c" / "/".join(index)
    chunk_file.write_bytes(b"\x00garbage")
    resumed = run_sweep(spec, store, workers=1, chunk_size=CHUNK, resume=True, progress=False)
    assert resumed.chunks_computed == 1 and resumed.chunks_skipped == 5
    _identical(uninterrupted, open_store(store))


def test_resume_with_another_spec_is_refused(tmp_path, spec_path):
    store = tmp_path / "store.zarr"
    run_sweep(load_spec(spec_path), store, workers=1, chunk_size=CHUNK, progress=False)
    other = tmp_path / "other.toml"
    other.write_text(SPEC.replace("num = 4", "num = 5"))
    before = sorted(p.name for p in _markers(store))
    with pytest.raises(ValueError, match="different spec"):
        run_sweep(load_spec(other), store, resume=True, progress=False)
    result = CliRunner().invoke(app, ["sweep", str(other), "--out", str(store), "--resume"])
    assert result.exit_code == 2 and "different spec" in result.stderr and "axes.knee_angle" in result.stderr
    # a refusal that names --overwrite says what it deletes: the finished chunks, counted
    # here from their markers
    assert f"--overwrite (which deletes the store and its {len(before)} finished chunks)" in result.stderr
    # an existing store is never silently replaced
    result = CliRunner().invoke(app, ["sweep", str(spec_path), "--out", str(store)])
    assert result.exit_code == 2 and "--resume" in result.stderr
    assert f"--overwrite (which deletes the store and its {len(before)} finished chunks)" in result.stderr
    assert sorted(p.name for p in _markers(store)) == before


def test_store_attributes(tmp_path, spec_path):
    import json

    import segslip

    store = tmp_path / "store.zarr"
    spec = load_spec(spec_path)
    data = run_sweep(spec, store, workers=1, chunk_size=CHUNK, progress=False).dataset
    assert json.loads(data.attrs["spec"]) == json.loads(spec.canonical_json())
    assert data.attrs["segslip_version"] == segslip.__version__
    table = json.loads(data.attrs["status_table"])
    assert table["0"] == "ok" and table["100"] == "no_fixed_point"
    assert json.loads(data.attrs["options"])["omega_at"] == "stance_min"
    assert set(OUTPUTS) <= set(data.data_vars) and data.status.dtype == np.int16
