"""A cut-short write leaves no debris, and what a kill leaves is segslip's own; a full or
read-only disk mid-sweep is one line and a resumable store; a marker copied from another
cell is caught; readers refuse unfinished and damaged stores (segslip.sweep, plot sweep).

Independent routes: the uninterrupted in-memory run (no store involved) as the reference
of every resumed store; the failures and the damage are made by the test (a tmpfs that
really fills, a remount read-only, a planted temporary, a copied chunk), so what must
happen is known without the code under test."""

import json
import os
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from segslip.cli import app
from segslip.sweep import BOOKKEEPING, MAX_AXIS_VALUES, SweepSpec, load_spec, open_store, run_sweep, verify_store
from segslip.sweep import _files

from store_cases import CHUNK, SPEC, copy_store, finished, mounted_tmpfs, one_line_error, spec_path, uninterrupted  # noqa: F401 (fixtures)


def _invoke(args):
    return CliRunner().invoke(app, [str(a) for a in args])


_one_line_error = one_line_error


def _bit_for_bit(reference, dataset):
    assert set(reference.data_vars) == set(dataset.data_vars)
    for name in reference.data_vars:
        a, b = reference[name].values, dataset[name].values
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), name


_copy = copy_store


# ------------------------------------------------------------------ write_new cleans up
@pytest.mark.parametrize("failure", [OSError(28, "No space left on device"), KeyboardInterrupt()])
def test_a_failed_write_removes_its_temporary(tmp_path, monkeypatch, failure):
    """Route: the write is made to fail by the test, after the temporary was opened."""
    target = tmp_path / "file"

    def failing_write(fd, data):
        raise failure

    monkeypatch.setattr(_files.os, "write", failing_write)
    with pytest.raises(type(failure)):
        _files.write_new(target, b"payload")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ leftover temporaries
def test_a_leftover_temporary_is_segslips_own_debris(tmp_path, spec_path, finished, uninterrupted):
    """Route: temporaries planted by the test where a killed write leaves them; a link of
    that naming stays foreign."""
    store = _copy(finished, tmp_path)
    (store / BOOKKEEPING / "complete").unlink()
    chunk_tmp = store / "cost_of_locomotion" / "c" / "1" / "0.tmp"
    marker_tmp = store / BOOKKEEPING / "done" / "c.1.0.tmp"
    chunk_tmp.write_bytes(b"half a chunk")
    marker_tmp.write_bytes(b"{")
    report = verify_store(store)
    assert not report.problems and not report.bad_chunks, report.text()
    assert "temporary" in report.text()
    result = _invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1"])
    assert result.exit_code == 0, result.output
    assert not chunk_tmp.exists() and not marker_tmp.exists()
    assert verify_store(store).ok
    _bit_for_bit(uninterrupted, open_store(store))

    chunk_tmp.write_bytes(b"half a chunk")
    result = _invoke(["sweep", spec_path, "--out", store, "--overwrite", "--processes", "1", "--chunk-size", CHUNK])
    assert result.exit_code == 0, result.output

    victim = tmp_path / "victim.txt"
    victim.write_text("mine")
    (store / "cost_of_locomotion" / "c" / "1" / "0.tmp").symlink_to(victim)
    assert any("symbolic link" in p for p in verify_store(store).problems)
    _one_line_error(_invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1"]), "0.tmp")
    assert victim.read_text() == "mine"


# ------------------------------------------------------------------ a full, a read-only disk
@pytest.fixture
def small_tmpfs(tmp_path):
    yield from mounted_tmpfs(tmp_path, "2m")


def test_a_disk_that_fills_mid_sweep_leaves_a_resumable_store(small_tmpfs, spec_path, uninterrupted):
    """Route: a 2 MiB tmpfs holds the new store's metadata but not its 24 one-point chunks
    (each about 30 files of a 4 KiB page), so it really fills mid-sweep; once enlarged,
    --resume must end equal to the in-memory reference, bit for bit."""
    store = small_tmpfs / "store.zarr"
    args = ["sweep", spec_path, "--out", store, "--processes", "1", "--chunk-size", 1]
    _one_line_error(_invoke(args), "Errno 28", "--resume")
    report = verify_store(store)
    assert 0 < report.chunks_done < report.chunks_total, report.text()  # it filled mid-sweep
    assert not report.bad_chunks and not report.problems and not report.complete, report.text()
    assert not list(store.rglob("*.tmp"))  # no temporary left by the failed write

    subprocess.run(["mount", "-o", "remount,ro", str(small_tmpfs)], check=True)
    _one_line_error(_invoke(args[:-2] + ["--resume"]), str(store))
    subprocess.run(["mount", "-o", "remount,rw,size=64m", str(small_tmpfs)], check=True)

    result = _invoke(args[:-2] + ["--resume"])
    assert result.exit_code == 0, result.output
    assert verify_store(store).ok
    _bit_for_bit(uninterrupted, open_store(store))


# ------------------------------------------------------------------ a marker from another cell
def test_a_chunk_copied_with_its_marker_from_another_cell_is_bad(tmp_path, finished):
    """Route: the test copies chunk (0, 0)'s files and marker over chunk (1, 0)'s: every
    hash of the copied marker matches its copied files."""
    store = _copy(finished, tmp_path)
    done = store / BOOKKEEPING / "done"
    for variable in json.loads((done / "c.0.0").read_text())["files"]:
        shutil.copyfile(store / variable / "c" / "0" / "0", store / variable / "c" / "1" / "0")
    shutil.copyfile(done / "c.0.0", done / "c.1.0")
    report = verify_store(store)
    assert not report.ok
    assert [b.split(":")[0] for b in report.bad_chunks] == ["c.1.0"], report.text()


def test_a_marker_from_another_store_is_bad(tmp_path, spec_path, finished):
    """Route: the same cell of a store of another spec (another knee angle range), copied
    whole by the test."""
    other_spec = SPEC.replace("stop = 140", "stop = 150")
    other = tmp_path / "other.zarr"
    run_sweep(SweepSpec.from_dict(__import__("tomllib").loads(other_spec)), other, workers=1, chunk_size=CHUNK,
              progress=False)
    store = _copy(finished, tmp_path)
    marker = json.loads((other / BOOKKEEPING / "done" / "c.0.0").read_text())
    for variable in marker["files"]:
        shutil.copyfile(other / variable / "c" / "0" / "0", store / variable / "c" / "0" / "0")
    shutil.copyfile(other / BOOKKEEPING / "done" / "c.0.0", store / BOOKKEEPING / "done" / "c.0.0")
    report = verify_store(store)
    assert [b.split(":")[0] for b in report.bad_chunks] == ["c.0.0"], report.text()


# ------------------------------------------------------------------ readers verify
def _plot(store, tmp_path):
    return _invoke(["plot", "sweep", store, "cost_of_locomotion", "-o", tmp_path / "map.png"])


def test_plot_sweep_refuses_a_flipped_byte_an_unfinished_and_an_undecodable_store(tmp_path, finished):
    """Route: the damage made by the test (one flipped byte; a removed complete-marker and
    chunk marker; a chunk replaced by bytes zstd cannot decode, its marker's hash made to
    match so that only decoding can fail)."""
    flipped = _copy(finished, tmp_path / "a")
    chunk = flipped / "cost_of_locomotion" / "c" / "1" / "0"
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0xFF
    chunk.write_bytes(bytes(data))
    _one_line_error(_plot(flipped, tmp_path), f"segslip verify {flipped}", "--resume", "c.1.0")
    assert not (tmp_path / "map.png").exists()

    unfinished = _copy(finished, tmp_path / "b")
    (unfinished / BOOKKEEPING / "complete").unlink()
    (unfinished / BOOKKEEPING / "done" / "c.1.0").unlink()
    _one_line_error(_plot(unfinished, tmp_path), "not finished", "--resume")

    garbage = _copy(finished, tmp_path / "c")
    chunk = garbage / "cost_of_locomotion" / "c" / "1" / "0"
    chunk.write_bytes(b"not a zstd frame at all")
    marker_path = garbage / BOOKKEEPING / "done" / "c.1.0"
    marker = json.loads(marker_path.read_text())
    marker["files"]["cost_of_locomotion"] = _files.sha256_of(chunk)
    marker_path.write_text(json.dumps(marker))
    result = _plot(garbage, tmp_path)
    _one_line_error(result, "--resume")
    assert "Traceback" not in result.output


def test_plot_sweep_draws_a_verified_store(tmp_path, finished):
    result = _plot(finished, tmp_path)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "map.png").stat().st_size > 0


# ------------------------------------------------------------------ bounded axes
def test_a_huge_axis_is_refused_at_once(tmp_path):
    """Route: the limit is the declared constant; each refusal is timed against a bound far
    below the 55-73 s a store of such an axis took to write or refuse (1 s leaves room
    for a loaded machine)."""
    cases = [{"num": 10**7, "start": 10.0, "stop": 30.0}, range(10, 10 + 2 * 10**7),
             np.linspace(10.0, 30.0, MAX_AXIS_VALUES + 1)]
    for axis in cases:
        started = time.perf_counter()
        with pytest.raises(ValueError, match=f"{MAX_AXIS_VALUES:,} values per axis"):
            SweepSpec.create("straight", axes={"stiffness": axis})
        assert time.perf_counter() - started < 1.0
    spec = tmp_path / "big.toml"
    with open(spec, "w") as handle:
        handle.write("[axes]\nstiffness = [" + ",".join(["20.0"] * (2 * 10**6)) + "]\n")
    started = time.perf_counter()
    _one_line_error(_invoke(["sweep", spec, "--out", tmp_path / "big.zarr"]), str(spec), "bytes")
    assert time.perf_counter() - started < 1.0
    listed = tmp_path / "listed.toml"
    listed.write_text("[axes]\nknee_angle = [" + ",".join(str(60 + i * 1e-3) for i in range(MAX_AXIS_VALUES + 1))
                      + "]\n")
    _one_line_error(_invoke(["sweep", listed, "--out", tmp_path / "listed.zarr"]), "[axes] knee_angle",
                    f"{MAX_AXIS_VALUES:,}")
    assert not (tmp_path / "big.zarr").exists() and not (tmp_path / "listed.zarr").exists()
