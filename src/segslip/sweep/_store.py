"""The result store of a sweep: an xarray Dataset in a Zarr store that never loses work,
never invents data and never deletes what segslip did not make. This module makes a
store, resumes one and writes its chunks; what is segslip's and the lock are in
``_ownership``, the integrity checks in ``_verify``, reading a finished store in ``_read``.

Layout (a normal Zarr v3 group, readable by ``xarray.open_zarr(path)``): one variable
per output of the spec (``segslip.sweep.outputs_for``: the standard ``OUTPUTS`` and the
``OPTIONAL_OUTPUTS`` it asks for; the list is recorded in the spec, so verification
checks exactly those and a resume with other outputs is refused), coordinates = the sweep axes, attributes = the
full spec and every setting by its ``segslip.model.options`` name. Each zarr chunk is one
unit of work. Bookkeeping lives in the sub-group ``_segslip`` (a zarr group, so readers
ignore it): the identity marker and the lock (``_ownership``), spec.json, a done-marker
per chunk and the complete-marker (``_verify``).

Crash safety: a chunk's done-marker is written by atomic rename only after one
file-system sync has made the chunk's files durable, so a marker is never durable before
its data; a chunk without a valid marker is recomputed by ``--resume`` and said so
(``SweepStore.repaired``). The complete-marker is written after the performance index is
durable. (The root ``zarr.json`` carries consolidated metadata from the start: metadata
never changes after creation, so spec.json's hashes cover it.) Every write goes through
``O_NOFOLLOW`` or a check that no symbolic link lies on its path; a file is written to
``<name>.tmp`` and renamed (``_files.write_new``), and a failed write removes its
temporary.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import shutil
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np

from ._chunks import chunk_blocks
from ._constraints import limits
from ._files import links_on_the_way, os_errors, read_plain, sha256_of, sync_filesystem, write_new
from ._layout import chunk_key, decode_chunk, direct_encoders, encode_chunk, write_layout
from ._outputs import GRID_OUTPUT, chunk_outputs, fill_value, output_table
from ._ownership import (BOOKKEEPING, CHUNK_MARKER, IDENTITY, NEW_PREFIX, STORE_FORMAT, StoreTaken, check_removable,
                         chunk_name, leftover_temporaries, overwrite_hint, plain_path, print_notice, refuse_cwd,
                         refuse_odd_path, release_lock, remove_stale_siblings, swap_into_place, take_lock)
from ._verify import check_files, chunk_problem, complete_problems, read_spec_file, verify_store

if TYPE_CHECKING:  # type hints only: reading a store needs no leg model
    from ._spec import SweepSpec

_GROUP_JSON = {"zarr_format": 3, "node_type": "group", "attributes": {}}


class SweepStore:
    """A sweep's Zarr store on local disk, held open for writing (see the module
    docstring). Make one with ``SweepStore.create`` or ``SweepStore.open_for_resume``;
    ``close()`` releases the lock.

    Parameters
    ----------
    path : path-like
        The store folder.
    spec : SweepSpec
        The spec it was made from.
    chunk_shape : tuple of int
        Shape of each chunk.
    lock : int, optional
        File descriptor holding the store's flock.
    """

    def __init__(self, path, spec: SweepSpec, chunk_shape: Sequence[int], lock=None) -> None:
        self.path = Path(path)
        self.spec = spec
        self.chunk_shape = tuple(int(c) for c in chunk_shape)
        self._lock = lock
        #: chunks found bad on opening and recomputed by this run: "c.i.j: reason"
        self.repaired: list[str] = []
        #: whether this run made the store (so it may remove it if nothing got done)
        self.created = False
        #: temporaries of cut-short writes that ``--resume`` removed (``leftover_temporaries``)
        self.debris_removed: list[str] = []
        self._spec_hash: str | None = None

    # ---- creation ----
    @classmethod
    def create(cls, path, spec: SweepSpec, chunk_shape: Sequence[int], *, overwrite: bool = False) -> "SweepStore":
        """A new, empty store (metadata and coordinates only), built in a hidden sibling
        folder and renamed into place.

        Parameters
        ----------
        path : path-like
            Where the store goes. An existing path is refused unless ``overwrite``; then
            it must be an empty folder or a segslip store holding nothing else, and not
            being written by another process.
        spec : SweepSpec
        chunk_shape : sequence of int
        overwrite : bool
            Replace an existing segslip store.

        Returns
        -------
        SweepStore
            Open for writing (holding the lock).

        Raises
        ------
        ValueError
            Any refusal or file-system error, in one line naming the path.
        """
        path = plain_path(path)
        refuse_odd_path(path)
        refuse_cwd(path)
        old_lock = None
        if path.exists() and any(path.iterdir()):
            if not overwrite:
                raise StoreTaken(f"the store {str(path)!r} already exists: continue it with --resume, or replace "
                                 f"it with {overwrite_hint(path)}")
            check_removable(path, "overwrite")
            old_lock = take_lock(path / BOOKKEEPING / "lock", path, print_notice)
        try:
            store = cls._build(path, spec, tuple(int(c) for c in chunk_shape), replace=old_lock is not None)
        finally:
            release_lock(old_lock)
        store.created = True
        return store

    @classmethod
    def _build(cls, path: Path, spec: SweepSpec, chunk_shape: tuple, replace: bool) -> "SweepStore":
        parent = path.parent
        with os_errors("create the store in", parent if str(parent) else ".", "nothing was written"):
            parent.mkdir(parents=True, exist_ok=True)
            remove_stale_siblings(path)
            building = parent / f".{path.name}{NEW_PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
            (building / BOOKKEEPING).mkdir(parents=True)
        lock = None
        try:
            with os_errors("create the store", path, "nothing was written"):
                lock = take_lock(building / BOOKKEEPING / "lock", building)
                names = list(spec.outputs) + list(spec.axis_names)
                write_new(building / BOOKKEEPING / IDENTITY, json.dumps(
                    {"made_by": "segslip", "store_format": STORE_FORMAT, "entries": names}, indent=1).encode(),
                    durable=False)  # durable with the metadata, by _write_empty's sync
                _write_empty(building, spec, chunk_shape)
                swap_into_place(building, path, replace)
        except BaseException:
            release_lock(lock)
            shutil.rmtree(building, ignore_errors=True)  # our own half-built folder, never anything else
            raise
        return cls(path, spec, chunk_shape, lock)

    @classmethod
    def open_for_resume(cls, path, spec: SweepSpec, chunk_shape: Sequence[int]) -> "SweepStore":
        """The store at ``path`` for ``--resume``: created if the path is free, otherwise
        checked (a segslip store, nothing foreign inside, made from the same spec, not
        being written), locked, and every done chunk verified; a bad chunk loses its
        marker and is listed in ``repaired``.

        Returns
        -------
        SweepStore

        Raises
        ------
        ValueError
            Any refusal, naming what was found and how to recover.
        """
        path = plain_path(path)
        refuse_odd_path(path)
        if not path.exists() or not any(path.iterdir()):
            try:
                return cls.create(path, spec, chunk_shape)
            except StoreTaken:
                pass  # another writer created it meanwhile: resume it (its lock decides who writes)
        check_target(path, spec, resume=True)
        info = read_spec_file(path)
        lock = take_lock(path / BOOKKEEPING / "lock", path, print_notice)
        store = cls(path, spec, tuple(info["chunk_shape"]), lock)
        try:
            with os_errors("repair the store", path, "continue with --resume once fixed"):
                store._check_for_resume(info)
        except BaseException:
            store.close()
            raise
        return store

    def _check_for_resume(self, info: dict) -> None:
        for relative in leftover_temporaries(self.path):  # a cut-short write's own temporaries
            (self.path / relative).unlink(missing_ok=True)
            self.debris_removed.append(relative)
        done_dir = self.path / BOOKKEEPING / "done"
        if not done_dir.is_dir():
            raise ValueError(f"the store {str(self.path)!r} lost its {BOOKKEEPING}/done folder, so no finished "
                             f"chunk can be trusted: recompute it with {overwrite_hint(self.path)}")
        metadata = check_files(self.path, info.get("files", {}))
        if metadata:
            raise ValueError(f"the store {str(self.path)!r} has corrupt metadata ({'; '.join(metadata[:3])}): "
                             f"recompute it with {overwrite_hint(self.path)}")
        complete_ok = True
        names = chunk_outputs(self.spec.outputs)
        for index, _ in chunk_blocks(self.spec.shape, self.chunk_shape):
            reason = chunk_problem(self.path, index, names, info)
            if reason is not None and reason != "not computed":
                self.repaired.append(f"{chunk_name(index)}: {reason}")
                _forget_chunk(self.path, index, names)
                complete_ok = False
        if self.is_complete() and (not complete_ok or complete_problems(self.path)):
            (self.path / BOOKKEEPING / "complete").unlink()

    # ---- chunks ----
    def done_chunks(self) -> set[tuple[int, ...]]:
        """Indices of the chunks whose completion marker is there (verified on opening)."""
        done = set()
        for marker in (self.path / BOOKKEEPING / "done").iterdir():
            if CHUNK_MARKER.match(marker.name):
                done.add(tuple(int(p) for p in marker.name.split(".")[1:]))
        return done

    def _encoders(self) -> dict | None:
        """name -> (little-endian dtype, zstd codec) when every output's codec chain is
        zarr's ``bytes`` + ``zstd`` (as this module creates them), so chunks can be
        encoded here and written in one pass; None: write through zarr instead."""
        if not hasattr(self, "_encoder_table"):
            self._encoder_table = direct_encoders(self.path, chunk_outputs(self.spec.outputs))
            self._codec = next(iter(self._encoder_table.values()))[1] if self._encoder_table else None
        return self._encoder_table

    def write_chunk(self, index: Sequence[int], slices: Sequence[slice], data: dict) -> None:
        """Write one chunk's arrays, make them durable, then mark the chunk done with the
        SHA-256 of each of its files.

        Raises
        ------
        ValueError
            A symbolic link on the way of a chunk file, or a file-system error.
        """
        key = chunk_key(index)
        with os_errors("write to the store", self.path, "the finished chunks are kept: continue with --resume"):
            for name in data:
                link = links_on_the_way(self.path, Path(name) / key)
                if link is not None:
                    raise ValueError(f"{str(link)!r} is a symbolic link inside the store: segslip never writes "
                                     "through one; remove it and continue with --resume")
            if self._encoders() is None:
                raise ValueError(f"the store {str(self.path)!r} was not laid out by this segslip (its arrays use "
                                 f"other codecs): recompute it with {overwrite_hint(self.path)}")
            hashes = {name: self._write_encoded(name, key, values) for name, values in data.items()}
            # one durable sync for the whole chunk, before its marker exists: the marker
            # itself becomes durable with the next chunk's sync (if a crash loses it, the
            # chunk is recomputed; a marker can never be durable before its data)
            sync_filesystem(self.path)
            if self._spec_hash is None:
                self._spec_hash = self.spec.spec_hash()
            marker = {"chunk": [int(i) for i in index], "spec_hash": self._spec_hash,
                      "chunk_shape": list(self.chunk_shape), "files": hashes}
            write_new(self.path / BOOKKEEPING / "done" / chunk_name(index), json.dumps(marker).encode(),
                      durable=False)

    def _write_encoded(self, name: str, key: Path, values: np.ndarray) -> str:
        """Encode one chunk (``encode_chunk``), write it atomically, return its SHA-256."""
        payload = encode_chunk(values, self.chunk_shape, output_table(name)[0], self._codec)
        chunk_file = self.path / name / key
        chunk_file.parent.mkdir(parents=True, exist_ok=True)
        write_new(chunk_file, payload, durable=False)
        return hashlib.sha256(payload).hexdigest()

    def is_complete(self) -> bool:
        """Whether the ``complete`` marker is there."""
        return (self.path / BOOKKEEPING / "complete").exists()

    def finalize(self, index_function: Callable):
        """After every chunk: the performance index over the whole grid, written and made
        durable, the consolidated metadata, then the ``complete`` marker with their hashes.

        Returns
        -------
        numpy.ndarray
            The status of every point (the store is verified; ``open_store`` loads it).
        """
        missing = [i for i, _ in chunk_blocks(self.spec.shape, self.chunk_shape) if i not in self.done_chunks()]
        if missing:
            raise RuntimeError(f"{len(missing)} chunks of {str(self.path)!r} are not done")
        if not self.is_complete():
            with os_errors("finish the store", self.path, "the finished chunks are kept: continue with --resume"):
                self._write_index(index_function)
        report = verify_store(self.path)
        if not report.ok:
            found = "; ".join((report.bad_chunks + report.problems)[:3])
            raise ValueError(f"the store {str(self.path)!r} failed verification after writing ({found}): continue "
                             "with --resume")
        return self._read_whole("status", chunk_blocks(self.spec.shape, self.chunk_shape))

    def _write_index(self, index_function: Callable) -> None:
        link = links_on_the_way(self.path, Path("performance_index") / "c")
        if link is not None:
            raise ValueError(f"{str(link)!r} is a symbolic link inside the store: segslip never writes through one")
        if self._encoders() is None:
            raise ValueError(f"the store {str(self.path)!r} was not laid out by this segslip: recompute it with "
                             f"{overwrite_hint(self.path)}")
        blocks = chunk_blocks(self.spec.shape, self.chunk_shape)
        # the index's inputs: its terms (the ranked cost: e*, or actuated_cost), and what its
        # requirements read (each constraint's quantity: _constraints.QUANTITIES' needs)
        needed = {"status", "cost_of_locomotion", "mobility", "eigenvalue",
                  *(("actuated_cost",) if "actuated_cost" in self.spec.outputs else ()),
                  *(name for limit in limits(self.spec) for name in limit.constraint.of.needs)}
        inputs = {name: self._read_whole(name, blocks) for name in needed}
        values = np.asarray(index_function(inputs), dtype=float)
        files = {}
        for index, slices in blocks:
            relative = Path(GRID_OUTPUT) / chunk_key(index)
            (self.path / relative).parent.mkdir(parents=True, exist_ok=True)
            files[str(relative)] = self._write_encoded(GRID_OUTPUT, chunk_key(index), values[slices])
        sync_filesystem(self.path)  # the index and the last chunk's marker, before "complete"
        write_new(self.path / BOOKKEEPING / "complete", json.dumps({"files": files}, indent=0).encode())

    def _read_whole(self, name: str, blocks) -> np.ndarray:
        """A whole output array from its verified chunk files."""
        if self._encoders() is None:
            raise ValueError(f"the store {str(self.path)!r} was not laid out by this segslip: recompute it with "
                             f"{overwrite_hint(self.path)}")
        dtype = output_table(name)[0]
        out = np.full(self.spec.shape, fill_value(dtype), dtype=dtype)
        for index, slices in blocks:
            chunk = decode_chunk(read_plain(self.path / name / chunk_key(index)), self.chunk_shape, dtype,
                                 self._codec)
            out[slices] = chunk[tuple(slice(0, s.stop - s.start) for s in slices)]
        return out

    def close(self) -> None:
        """Release the lock (the store stays as it is)."""
        release_lock(self._lock)
        self._lock = None

    def discard(self) -> None:
        """Remove the store if this run created it and no chunk got done (a failed
        sweep leaves nothing behind rather than a store that blocks a plain rerun)."""
        try:
            if self.created and self._lock is not None and not self.done_chunks():
                check_removable(self.path, "remove")
                shutil.rmtree(self.path, ignore_errors=True)
        except (ValueError, OSError):
            pass  # keep it: it is resumable, and anything unexpected inside is not ours to delete
        finally:
            self.close()


def _forget_chunk(root: Path, index: Sequence[int], names: Sequence[str]) -> None:
    """Drop a bad chunk's marker and its files (regular files of our own store)."""
    (root / BOOKKEEPING / "done" / chunk_name(index)).unlink(missing_ok=True)
    for name in names:
        chunk_file = root / name / chunk_key(index)
        if chunk_file.is_file() and not chunk_file.is_symlink():
            chunk_file.unlink()


# ------------------------------------------------------------------ building
def _write_empty(folder: Path, spec: SweepSpec, chunk_shape: tuple) -> None:
    """Metadata, coordinates and bookkeeping of an empty store in ``folder`` (whose
    ``_segslip`` already holds the lock and the identity marker), then spec.json."""
    write_layout(folder, spec, chunk_shape, _GROUP_JSON)
    bookkeeping = folder / BOOKKEEPING
    (bookkeeping / "done").mkdir()
    write_new(bookkeeping / "zarr.json", json.dumps(_GROUP_JSON).encode(), durable=False)
    files = {}
    for item in sorted(folder.rglob("*")):
        relative = item.relative_to(folder)
        if item.is_file() and relative.parts[0] != BOOKKEEPING:
            files[str(relative)] = sha256_of(item)
    sync_filesystem(folder)  # every metadata file durable before spec.json says the store is whole
    info = {"spec": json.loads(spec.canonical_json()), "spec_hash": spec.spec_hash(), "axes": list(spec.axis_names),
            "shape": list(spec.shape), "chunk_shape": list(chunk_shape), "files": files}
    write_new(bookkeeping / "spec.json", json.dumps(info, separators=(",", ":")).encode())  # compact: fast to write


# ------------------------------------------------------------------ refusing a target
def _differences(stored: dict, current: dict, prefix: str = "") -> str:
    keys = sorted(set(stored) | set(current))
    found = []
    for key in keys:
        a, b = stored.get(key), current.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            inner = _differences(a, b, f"{prefix}{key}.")
            if inner:
                found.append(inner)
        elif a != b:
            found.append(f"{prefix}{key}")
    return ", ".join(found)


def check_target(path, spec: SweepSpec, *, resume: bool = False, overwrite: bool = False) -> None:
    """Refuse a store path up front, without writing or locking anything: what
    ``run_sweep`` would refuse (a link, a file, an existing store without ``--resume`` or
    ``--overwrite``, foreign content, a lost or different spec).

    Parameters
    ----------
    path : path-like
        The store (``--out``).
    spec : SweepSpec
        The spec to run.
    resume, overwrite : bool
        The command's flags.

    Raises
    ------
    ValueError
        The refusal, in one line.
    """
    path = plain_path(path)
    if resume and overwrite:
        raise ValueError("give either --resume or --overwrite, not both")
    refuse_odd_path(path)
    if not path.exists() or not any(path.iterdir()):
        refuse_cwd(path)
        return
    if not resume and not overwrite:
        raise ValueError(f"the store {str(path)!r} already exists: continue it with --resume, or replace it with "
                         f"{overwrite_hint(path)}")
    check_removable(path, "resume into" if resume else "overwrite")
    if resume:
        info = read_spec_file(path)
        if info.get("spec_hash") != spec.spec_hash():
            differences = _differences(info.get("spec", {}), json.loads(spec.canonical_json()))
            raise ValueError(f"the store {str(path)!r} was made from a different spec (hash "
                             f"{str(info.get('spec_hash'))[:12]} vs {spec.spec_hash()[:12]}; differs in "
                             f"{differences}): refusing to resume; use another --out, or {overwrite_hint(path)}")
