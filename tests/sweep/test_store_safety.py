"""The store deletes only what segslip made, detects and repairs damage, admits one
writer at a time and turns file-system trouble into one-line errors (segslip.sweep).

Independent routes: a byte-for-byte snapshot of every foreign file taken before the
command (nothing segslip computes); an uninterrupted in-memory run as the reference of
every repaired store (no store involved); the damage itself is made by the test (a
flipped byte, a deleted or truncated file), so what verify must find is known."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from segslip.cli import app
from segslip.sweep import BOOKKEEPING, OUTPUTS, load_spec, open_store, run_sweep, verify_store

from store_cases import CHUNK, SPEC, copy_store, finished, mounted_tmpfs, one_line_error, spec_path, uninterrupted  # noqa: F401 (fixtures)


@pytest.fixture(scope="module")
def reference(uninterrupted):
    return uninterrupted


_copy = copy_store


def _identical(a, b):
    for name in OUTPUTS:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


def _snapshot(root: Path) -> dict:
    """Every entry under root (links not followed): path -> bytes, 'dir' or the link target."""
    found = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in dirnames + filenames:
            path = Path(dirpath) / name
            key = str(path.relative_to(root))
            if path.is_symlink():
                found[key] = ("link", os.readlink(path))
            elif path.is_dir():
                found[key] = "dir"
            else:
                found[key] = path.read_bytes()
    return found


def _invoke(args, **kwargs):
    return CliRunner().invoke(app, [str(a) for a in args], **kwargs)


_one_line_error = one_line_error


# ------------------------------------------------------------------ foreign content
def _foreign_folder(path: Path) -> None:
    path.mkdir(parents=True)
    (path / "notes.txt").write_text("my notes")
    (path / "data").mkdir()
    (path / "data" / "run.csv").write_text("1,2,3\n")


def _foreign_zarr(path: Path) -> None:
    import xarray as xr

    xr.Dataset({"temperature": ("x", np.arange(5.0))}, coords={"x": np.arange(5)}).to_zarr(
        path, consolidated=False, zarr_format=3)


def _user_files_and_zarr_json(path: Path) -> None:
    path.mkdir(parents=True)
    (path / "thesis.tex").write_text("\\documentclass{article}")
    (path / "zarr.json").write_text(json.dumps({"zarr_format": 3, "node_type": "group", "attributes": {}}))
    (path / BOOKKEEPING).mkdir()  # even a bookkeeping folder of that name does not make it ours


FOREIGN = {"folder": _foreign_folder, "xarray-zarr": _foreign_zarr, "user-files+zarr.json": _user_files_and_zarr_json}


@pytest.mark.parametrize("kind", sorted(FOREIGN))
@pytest.mark.parametrize("flag", ["--resume", "--overwrite"])
def test_foreign_content_survives_resume_and_overwrite(tmp_path, spec_path, kind, flag):
    """Route: a byte-for-byte snapshot of the foreign folder before the command."""
    target = tmp_path / "target"
    FOREIGN[kind](target)
    before = _snapshot(target)
    result = _invoke(["sweep", spec_path, "--out", target, flag, "--processes", "1", "--chunk-size", CHUNK])
    _one_line_error(result, "refusing")
    assert _snapshot(target) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["target"]  # no hidden sibling left either


def test_resume_in_the_current_folder_refuses_to_empty_it(tmp_path, spec_path, monkeypatch):
    """Route: snapshot; the issue's probe ran ``--out . --resume`` inside such a folder."""
    _user_files_and_zarr_json(tmp_path / "work")
    monkeypatch.chdir(tmp_path / "work")
    before = _snapshot(Path("."))
    _one_line_error(_invoke(["sweep", spec_path, "--out", ".", "--resume", "--processes", "1"]), "refusing")
    assert _snapshot(Path(".")) == before


def test_user_file_inside_a_segslip_store_blocks_overwrite_and_resume(tmp_path, spec_path, finished):
    """Route: snapshot of a finished store with one user file added inside."""
    store = _copy(finished, tmp_path)
    (store / "thesis.tex").write_text("mine")
    before = _snapshot(store)
    for flag in ("--overwrite", "--resume"):
        result = _invoke(["sweep", spec_path, "--out", store, flag, "--processes", "1", "--chunk-size", CHUNK])
        _one_line_error(result, "thesis.tex", "did not write")
    assert _snapshot(store) == before


@pytest.mark.parametrize("kind", sorted(FOREIGN))
def test_paper_never_deletes_foreign_content(tmp_path, kind, monkeypatch):
    """Route: snapshot of a foreign folder where ``segslip paper`` writes its first store."""
    out = tmp_path / "paper"
    target = out / "stores" / "linear_lambda_phi0.zarr"
    FOREIGN[kind](target)
    (out / "mine.txt").write_text("keep me")
    before = _snapshot(out)
    monkeypatch.setenv("SEGSLIP_PAPER_GRID", "small")
    result = _invoke(["paper", "--out", out, "--processes", "1"])
    assert result.exit_code == 2, result.output
    assert "segslip did not write" in result.stderr and "--out" in result.stderr
    after = _snapshot(out)
    assert {k: v for k, v in after.items() if k in before} == before


def test_store_that_lost_its_spec_is_refused_not_recomputed(tmp_path, spec_path, finished):
    """Route: snapshot; a store without spec.json keeps every finished chunk."""
    store = _copy(finished, tmp_path)
    (store / BOOKKEEPING / "spec.json").unlink()
    before = _snapshot(store)
    _one_line_error(_invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1"]),
                    "lost its spec", "--overwrite")
    assert _snapshot(store) == before
    assert _invoke(["verify", store]).exit_code == 1


# ------------------------------------------------------------------ integrity
def _a_chunk_file(store: Path, variable: str = "cost_of_locomotion") -> tuple[Path, str]:
    """A chunk file that exists (its marker records a hash) and its marker's name."""
    for marker in sorted((store / BOOKKEEPING / "done").iterdir()):
        record = json.loads(marker.read_text())
        if record["files"][variable] is not None:
            return store / variable / "c" / Path(*[str(i) for i in record["chunk"]]), marker.name
    raise AssertionError("no chunk file")


def _flip(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[:-7])


DAMAGE = {"flipped byte": _flip, "deleted file": Path.unlink, "truncated file": _truncate}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_damaged_chunk_is_detected_and_repaired(tmp_path, spec_path, finished, reference, damage):
    """Route: the test damages one chunk file; verify must name that chunk, open_store
    must refuse, and --resume must end equal to the uninterrupted in-memory run."""
    store = _copy(finished, tmp_path)
    chunk_file, marker = _a_chunk_file(store)
    DAMAGE[damage](chunk_file)
    result = _invoke(["verify", store])
    assert result.exit_code == 1 and marker in result.stdout and "NOT OK" in result.stdout
    with pytest.raises(ValueError, match="cannot be read"):
        open_store(store)
    resumed = run_sweep(load_spec(spec_path), store, workers=1, chunk_size=CHUNK, resume=True, progress=False)
    assert resumed.chunks_computed == 1 and [r.split(":")[0] for r in resumed.repaired] == [marker]
    assert "damaged chunks recomputed" in resumed.summary()
    _identical(reference, resumed.dataset)
    _identical(reference, open_store(store))
    assert verify_store(store).ok and _invoke(["verify", store]).exit_code == 0


def test_damaged_performance_index_is_rewritten(tmp_path, spec_path, finished, reference):
    """Route: a flipped byte in the index written at finalisation; the resumed store
    equals the in-memory reference."""
    store = _copy(finished, tmp_path)
    files = json.loads((store / BOOKKEEPING / "complete").read_text())["files"]
    relative = next(k for k, v in files.items() if k.startswith("performance_index") and v is not None)
    _flip(store / relative)
    assert _invoke(["verify", store]).exit_code == 1
    run_sweep(load_spec(spec_path), store, workers=1, chunk_size=CHUNK, resume=True, progress=False)
    _identical(reference, open_store(store))


def test_corrupt_done_marker_is_named_and_repaired(tmp_path, spec_path, finished, reference):
    """Route: the test overwrites one marker with garbage; verify names the file."""
    store = _copy(finished, tmp_path)
    marker = sorted((store / BOOKKEEPING / "done").iterdir())[1]
    marker.write_text("{not json")
    result = _invoke(["verify", store])
    assert result.exit_code == 1 and str(marker) in result.stdout
    resumed = run_sweep(load_spec(spec_path), store, workers=1, chunk_size=CHUNK, resume=True, progress=False)
    assert resumed.chunks_computed == 1
    _identical(reference, open_store(store))


def test_corrupt_spec_and_missing_done_folder_are_one_line_errors(tmp_path, spec_path, finished):
    """Route: the test corrupts the files; the message must name them (issue 13 probes)."""
    store = _copy(finished, tmp_path)
    (store / BOOKKEEPING / "spec.json").write_text("{garbage")
    _one_line_error(_invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1"]),
                    "spec.json", "corrupt")
    other = tmp_path / "other"
    other.mkdir()
    store = _copy(finished, other)
    import shutil

    shutil.rmtree(store / BOOKKEEPING / "done")
    _one_line_error(_invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1"]), "done")
    assert _invoke(["verify", store]).exit_code == 1


# ------------------------------------------------------------------ one writer
def test_two_concurrent_writers_leave_a_valid_store(tmp_path, spec_path, reference):
    """Route: two processes started at once on a new path, five times; whatever the
    interleaving, the store verifies and equals the uninterrupted in-memory run. The
    loser is refused with the lock message (exit 2) or finds the work done (exit 0)."""
    env = {**os.environ, "SEGSLIP_TEST_CHUNK_DELAY": "0.05"}  # test-only: lengthen the overlap
    for trial in range(5):
        store = tmp_path / f"race{trial}.zarr"
        command = [sys.executable, "-m", "segslip.cli", "sweep", str(spec_path), "--out", str(store), "--resume",
                   "--processes", "1", "--chunk-size", str(CHUNK)]
        processes = [subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                     for _ in range(2)]
        outcomes = [(p.wait(timeout=300), p.stderr.read()) for p in processes]
        codes = sorted(code for code, _ in outcomes)
        assert codes[0] == 0 and codes[1] in (0, 2), outcomes
        for code, stderr in outcomes:
            assert "Traceback" not in stderr
            if code == 2:
                assert "being written by another segslip process" in stderr
        assert verify_store(store).ok
        _identical(reference, open_store(store))
        assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(f".race{trial}")) == []


# ------------------------------------------------------------------ file-system errors
def test_symlinks_and_files_as_out_are_refused(tmp_path, spec_path, finished):
    """Route: snapshot of the link targets; nothing is written through a link."""
    spec = load_spec(spec_path)
    dangling = tmp_path / "dangling.zarr"
    dangling.symlink_to(tmp_path / "nowhere")
    _one_line_error(_invoke(["sweep", spec_path, "--out", dangling, "--processes", "1"]), "symbolic link")
    with pytest.raises(ValueError, match="symbolic link"):
        run_sweep(spec, dangling, workers=1, progress=False)
    assert not (tmp_path / "nowhere").exists()
    store = _copy(finished, tmp_path)
    linked = tmp_path / "linked.zarr"
    linked.symlink_to(store)
    before = _snapshot(store)
    _one_line_error(_invoke(["sweep", spec_path, "--out", linked, "--overwrite", "--processes", "1"]),
                    "symbolic link")
    with pytest.raises(ValueError, match="symbolic link"):
        run_sweep(spec, linked, workers=1, overwrite=True, progress=False)
    assert _snapshot(store) == before
    a_file = tmp_path / "file.zarr"
    a_file.write_text("not a store")
    _one_line_error(_invoke(["sweep", spec_path, "--out", a_file, "--resume", "--processes", "1"]))
    with pytest.raises(ValueError, match="is a file"):
        run_sweep(spec, a_file, workers=1, resume=True, progress=False)
    assert a_file.read_text() == "not a store"


def test_symlink_planted_inside_a_store_is_never_followed(tmp_path, spec_path, finished):
    """Route: an outside folder's snapshot; a chunk folder replaced by a link to it."""
    store = _copy(finished, tmp_path)
    outside = tmp_path / "outside"
    outside.mkdir()
    chunk_file, marker = _a_chunk_file(store)
    (store / BOOKKEEPING / "done" / marker).unlink()
    (store / BOOKKEEPING / "complete").unlink()
    folder = chunk_file.parent
    import shutil

    shutil.rmtree(folder)
    folder.symlink_to(outside, target_is_directory=True)
    _one_line_error(_invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1",
                             "--chunk-size", CHUNK]), "symbolic link")
    assert list(outside.iterdir()) == []


@pytest.fixture
def tmpfs(tmp_path):
    yield from mounted_tmpfs(tmp_path, "64k")


def test_full_disk_is_one_line_and_leaves_a_resumable_store_or_nothing(tmpfs, spec_path, reference):
    """Route: a 64 KiB tmpfs really runs out of space; after it is enlarged, --resume ends
    equal to the in-memory reference."""
    store = tmpfs / "store.zarr"
    result = _invoke(["sweep", spec_path, "--out", store, "--processes", "1", "--chunk-size", CHUNK])
    _one_line_error(result, "Errno 28")
    subprocess.run(["mount", "-o", "remount,size=16m", str(tmpfs)], check=True)
    assert [p.name for p in tmpfs.iterdir()] in ([], ["store.zarr"])  # nothing, or the store: no half-built sibling
    result = _invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1", "--chunk-size", CHUNK])
    assert result.exit_code == 0, result.output
    _identical(reference, open_store(store))


def test_read_only_store_is_one_line(tmpfs, spec_path, finished):
    """Route: a store on a tmpfs remounted read-only (Errno 30, also for root)."""
    import shutil

    subprocess.run(["mount", "-o", "remount,size=16m", str(tmpfs)], check=True)
    store = tmpfs / "store.zarr"
    shutil.copytree(finished, store)
    (store / BOOKKEEPING / "complete").unlink()
    marker = sorted((store / BOOKKEEPING / "done").iterdir())[0]
    marker.unlink()
    subprocess.run(["mount", "-o", "remount,ro", str(tmpfs)], check=True)
    _one_line_error(_invoke(["sweep", spec_path, "--out", store, "--resume", "--processes", "1",
                             "--chunk-size", CHUNK]))
    _one_line_error(_invoke(["sweep", spec_path, "--out", tmpfs / "new.zarr", "--processes", "1"]))
    spec = load_spec(spec_path)
    for out, resume in ((store, True), (tmpfs / "new.zarr", False)):  # the API's own message, past the CLI's check
        with pytest.raises(ValueError, match="read-only") as error:
            run_sweep(spec, out, workers=1, chunk_size=CHUNK, resume=resume, progress=False)
        assert "\n" not in str(error.value)


# ------------------------------------------------------------------ failures and bounds
def test_grid_limit_is_checked_before_anything_is_made(tmp_path):
    """Route: the limits are declared constants; a 1e9-point axis (over the per-axis
    limit) and a 1e5 x 1e5 grid (each axis within it, the grid over its own) are refused
    at once (no allocation: this test would need 7 GiB otherwise)."""
    cases = (('knee_angle = { start = 60, stop = 170, num = 1000000000 }', ("100,000 values per axis",)),
             ('knee_angle = { start = 60, stop = 170, num = 100000 }\n'
              'segment_ratio = { start = 0.5, stop = 2, num = 100000 }', ("10,000,000", "SEGSLIP_MAX_GRID_POINTS")))
    for axes, needles in cases:
        path = tmp_path / "big.toml"
        path.write_text(f"[axes]\n{axes}\n")
        out = tmp_path / "big.zarr"
        _one_line_error(_invoke(["sweep", path, "--out", out]), *needles)
        assert not out.exists()


class _FailingExecutor:
    """Every chunk fails, as a crash in the solver would."""

    def submit(self, function, task):
        from concurrent.futures import Future

        future = Future()
        future.set_exception(RuntimeError("solver crashed"))
        return future


def test_failed_sweep_leaves_nothing_that_blocks_a_rerun(tmp_path, spec_path, reference):
    """Route: the in-memory reference; a sweep whose every chunk fails leaves no store."""
    spec = load_spec(spec_path)
    store = tmp_path / "store.zarr"
    with pytest.raises(RuntimeError):
        run_sweep(spec, store, chunk_size=CHUNK, executor=_FailingExecutor(), progress=False)
    assert list(tmp_path.iterdir()) == []
    _identical(reference, run_sweep(spec, store, workers=1, chunk_size=CHUNK, progress=False).dataset)


def test_ctrl_c_prints_one_line_and_keeps_finished_chunks(tmp_path, spec_path, reference):
    """Route: SIGINT to the whole process group, as a terminal's Ctrl-C sends it to the
    parent and its workers; the resumed store equals the in-memory reference."""
    import signal
    import time

    store = tmp_path / "store.zarr"
    env = {**os.environ, "SEGSLIP_TEST_CHUNK_DELAY": "0.3"}  # test-only: chunks long enough to interrupt
    process = subprocess.Popen([sys.executable, "-m", "segslip.cli", "sweep", str(spec_path), "--out", str(store),
                                "--processes", "2", "--chunk-size", "2"], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, start_new_session=True)
    done = store / BOOKKEEPING / "done"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if done.is_dir() and len([m for m in done.iterdir() if not m.name.endswith(".tmp")]) >= 2:
            break
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "interrupted" in lines[0] and "--resume" in lines[0], stderr
    kept = len([m for m in done.iterdir() if not m.name.endswith(".tmp")])
    resumed = run_sweep(load_spec(spec_path), store, workers=1, resume=True, progress=False)
    assert resumed.chunks_skipped == kept >= 2
    _identical(reference, resumed.dataset)


def test_store_is_plain_zarr_read_by_zarr_and_xarray(tmp_path, spec_path, reference):
    """Route: the zarr library's own decoder and xarray's plain ``open_zarr`` (no
    consolidated-metadata warning) read the hand-written layout, edge chunks included
    (chunks of 3 over an axis of 4), equal to the in-memory run: values, dtypes,
    dimension names, coordinates and every attribute (the spec and options that made the
    result), root and per array; and each chunk file's SHA-256, recomputed here by
    hashlib, is the one its done-marker records."""
    import hashlib
    import warnings

    import xarray as xr
    import zarr

    store = tmp_path / "store.zarr"
    run_sweep(load_spec(spec_path), store, workers=1, chunk_size=3, progress=False)
    group = zarr.open_group(store, mode="r", zarr_format=3)
    assert dict(group.attrs) == reference.attrs  # the spec, every option, the version, the status table
    for name in list(reference.data_vars) + list(reference.coords):
        array = group[name]
        assert array.dtype == reference[name].dtype, name
        assert np.array_equal(array[...], reference[name].values, equal_nan=True), name
        assert tuple(array.metadata.dimension_names) == reference[name].dims, name
        assert {k: v for k, v in array.attrs.items() if k != "_FillValue"} == reference[name].attrs, name
    for marker in (store / BOOKKEEPING / "done").iterdir():
        index = marker.name.split(".")[1:]
        for name, recorded in json.loads(marker.read_text())["files"].items():
            assert hashlib.sha256((store / name / "c" / Path(*index)).read_bytes()).hexdigest() == recorded
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with xr.open_zarr(store) as plain:
            plain = plain.load()
            _identical(reference, plain)
            assert plain.attrs == reference.attrs
            assert open_store(store).identical(plain)  # segslip's own decoder: same values, coords, attributes
            assert json.loads(plain.attrs["options"])["damping_ratio"] == 0.1  # settings by their options names


def _read_through_explore(store):
    from segslip.explore._plane import open_plane

    return open_plane(store)


#: every route by which segslip reads a finished store; each must refuse a damaged one
READERS = {
    "open_store": open_store,
    "segslip verify": lambda store: _raise_on_exit(["verify", store]),
    "segslip plot sweep": lambda store: _raise_on_exit(["plot", "sweep", store, "cost_of_locomotion", "-o",
                                                        store.parent / "map.png"]),
    "segslip explore (open_plane)": _read_through_explore,
}


def _raise_on_exit(args):
    result = _invoke(args)
    if result.exit_code != 0:
        raise ValueError(result.output)
    return result


@pytest.mark.parametrize("reader", sorted(READERS))
@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_chunk_is_refused_by_every_reader(tmp_path, finished, reader, damage):
    """Route: the test damages one chunk file (which zarr itself would read as fill
    values or as other numbers); every reader refuses the store, naming the chunk or
    verify, and the plot path draws nothing."""
    store = _copy(finished, tmp_path)
    chunk_file, marker = _a_chunk_file(store)
    DAMAGE[damage](chunk_file)
    with pytest.raises(ValueError, match=f"{marker}|NOT OK|segslip verify"):
        READERS[reader](store)
    assert not (tmp_path / "map.png").exists()


def test_the_dataset_of_a_sweep_is_verified_when_it_is_read(tmp_path, spec_path):
    """Route: ``run_sweep`` into a store returns its Dataset to be read later; a chunk
    the test damages before that read is refused rather than loaded."""
    store = tmp_path / "store.zarr"
    run = run_sweep(load_spec(spec_path), store, workers=1, chunk_size=CHUNK, progress=False)
    chunk_file, marker = _a_chunk_file(store)
    _flip(chunk_file)
    with pytest.raises(ValueError, match=marker):
        run.dataset


def test_new_store_on_the_current_folder_is_refused(tmp_path, spec_path, monkeypatch):
    """Route: the folder's listing before and after (a new store is renamed into place,
    which cannot be done onto the folder the process stands in)."""
    monkeypatch.chdir(tmp_path)
    _one_line_error(_invoke(["sweep", spec_path, "--out", ".", "--resume", "--processes", "1"]), "current folder")
    assert list(tmp_path.iterdir()) == [] and list(tmp_path.parent.glob(f".{tmp_path.name}.segslip-*")) == []


def test_a_held_lock_refuses_resume_and_overwrite(tmp_path, spec_path, finished):
    """Route: this test holds the store's lock itself (as a running writer would); both
    commands are refused naming this process, and the store is unchanged."""
    from segslip.sweep import SweepStore

    store = _copy(finished, tmp_path)
    (store / BOOKKEEPING / "complete").unlink()
    spec = load_spec(spec_path)
    writer = SweepStore.open_for_resume(store, spec, (1, CHUNK))
    try:
        before = _snapshot(store)
        for flags in ({"resume": True}, {"overwrite": True}):
            with pytest.raises(ValueError, match=f"being written by another segslip process \\(pid {os.getpid()}\\)"):
                run_sweep(spec, store, workers=1, chunk_size=CHUNK, progress=False, **flags)
        assert _snapshot(store) == before
    finally:
        writer.close()
    assert run_sweep(spec, store, workers=1, chunk_size=CHUNK, resume=True, progress=False).chunks_computed == 0


def test_stale_half_built_sibling_is_removed_only_if_ours(tmp_path, spec_path, finished):
    """Route: two hidden siblings as a kill -9 during creation leaves them, one of them
    holding a user file; only the pure segslip one is removed by the next creation."""
    import shutil

    ours = tmp_path / ".new.zarr.segslip-new-1-aaaa"
    shutil.copytree(finished, ours)
    mixed = tmp_path / ".new.zarr.segslip-new-2-bbbb"
    shutil.copytree(finished, mixed)
    (mixed / "mine.txt").write_text("keep")
    run_sweep(load_spec(spec_path), tmp_path / "new.zarr", workers=1, chunk_size=CHUNK, progress=False)
    assert not ours.exists() and (mixed / "mine.txt").read_text() == "keep"
