"""The result store of a sweep: an xarray Dataset in a Zarr store that never loses work,
never invents data and never deletes what segslip did not make.

Layout (a normal Zarr v3 group, readable by ``xarray.open_zarr(path)``): one variable
per output of the spec (``segslip.sweep.outputs_for``: the standard ``OUTPUTS`` and the
``OPTIONAL_OUTPUTS`` it asks for; the list is recorded in the spec, so verification
checks exactly those and a resume with other outputs is refused), coordinates = the sweep axes, attributes = the
full spec and every setting by its ``segslip.model.options`` name. Each zarr chunk is one
unit of work. Bookkeeping lives in the sub-group ``_segslip`` (a zarr group, so readers
ignore it):

* ``_segslip/identity.json``: written first, before any data: says segslip made the
  store and lists the top-level entries it writes. segslip replaces or repairs a folder
  only when this marker is there and nothing else is inside (``foreign_entries``).
* ``_segslip/lock``: an exclusive ``fcntl.flock`` held by the one process writing the
  store; a second writer is refused at once, naming the holder's pid.
* ``_segslip/spec.json``: the canonical spec, its SHA-256, the chunk shape and the
  SHA-256 of every metadata and coordinate file.
* ``_segslip/done/<chunk>``: a chunk's completion marker with its own cell (``chunk``:
  the chunk index), the store's ``spec_hash`` and ``chunk_shape``, and the SHA-256 of
  each of its files (every chunk file is written, even one of fill values only; ``null``
  would mean "no file"), written by atomic rename only after one file-system sync has
  made those files durable. A marker copied with its files from another cell or store
  is bad (markers without ``spec_hash`` and ``chunk_shape``, of earlier stores, are
  checked by cell alone). A chunk counts as done only if its marker is there and every hash
  matches; otherwise ``--resume`` recomputes it and says so (``SweepStore.repaired``).
* ``_segslip/complete``: written after the performance index is durable, with the
  hashes of its files. (The root ``zarr.json`` carries consolidated metadata from the
  start: metadata never changes after creation, so spec.json's hashes cover it.)

A new store is built in a hidden sibling folder and renamed into place, so the store's
path holds either nothing or a whole, resumable store. Every write goes through
``O_NOFOLLOW`` or a check that no symbolic link lies on its path. A file is written to
``<name>.tmp`` and renamed (``_files.write_new``); a failed write removes its
temporary, and one a kill left behind (``<var>/c/i/j.tmp``, ``_segslip/...tmp``: a
regular file of that naming, never a link) is segslip's own debris: ``--resume``
removes it, ``verify`` notes it, neither calls it foreign (``leftover_temporaries``).

Integrity is a SHA-256 per chunk file in the done-marker rather than zarr's crc32c codec:
a hash in the marker also catches a deleted chunk file (zarr reads a missing chunk as
its fill value, which a codec can never flag), verification needs no decoding, and the
arrays keep the plain codec chain every Zarr reader knows.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import re
import secrets
import shutil
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Sequence

import numpy as np

from .._process import drop_lock, hold_lock
from ._chunks import chunk_blocks
from ._outputs import GRID_OUTPUT, chunk_outputs, fill_value, output_table, stored_outputs
from ._layout import chunk_key, decode_chunk, encode_chunk, write_layout
from ._files import (TEMP_SUFFIX, fsync_path, is_own_temp, links_on_the_way, os_errors, read_plain, sha256_of,
                     sync_filesystem, write_new)

if TYPE_CHECKING:  # type hints only: reading a store needs no leg model
    from ._spec import SweepSpec

BOOKKEEPING = "_segslip"
STORE_FORMAT = 2
IDENTITY = "identity.json"
_GROUP_JSON = {"zarr_format": 3, "node_type": "group", "attributes": {}}
_BOOK_FILES = {"zarr.json", IDENTITY, "spec.json", "lock", "complete"}
_CHUNK_MARKER = re.compile(r"^c(\.\d+)*$")
_PARTIAL = re.compile(r"^[\w]+\.[0-9a-f]{32}\.partial$")  # zarr's own atomic-write temporaries
_NEW_PREFIX = ".segslip-new-"
_OLD_PREFIX = ".segslip-old-"


class StoreTaken(ValueError):
    """The store's path was taken by another process while this one built its store."""


def chunk_name(index: Sequence[int]) -> str:
    """The done-marker name of a chunk: ``c.<i>.<j>...`` (``c`` for a 0-d grid)."""
    return "c" + "".join(f".{int(i)}" for i in index) if len(index) else "c"


def _json_file(path: Path, what: str) -> dict:
    """A JSON object from a file, or a ValueError naming the file."""
    try:
        data = json.loads(read_plain(path).decode())
    except FileNotFoundError:
        raise
    except OSError as error:
        raise ValueError(f"cannot read {what} {str(path)!r}: [Errno {error.errno}] {error.strerror}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"{what} {str(path)!r} is corrupt ({error})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{what} {str(path)!r} is corrupt (not a JSON object)")
    return data


# ------------------------------------------------------------------ what is ours
def identity(path) -> dict | None:
    """The identity marker of a segslip store at ``path``, or None if there is none."""
    marker = Path(path) / BOOKKEEPING / IDENTITY
    if marker.is_symlink() or not marker.is_file():
        return None
    try:
        data = _json_file(marker, "the store's identity marker")
    except (ValueError, OSError):
        return None
    return data if data.get("made_by") == "segslip" else None


def _allowed_in_array(relative: Path, is_dir: bool) -> bool:
    parts = relative.parts
    if len(parts) == 1:
        return (parts[0] == "c") or (not is_dir and (parts[0] in ("zarr.json", "c" + TEMP_SUFFIX)
                                                     or bool(_PARTIAL.match(parts[0]))))
    if parts[0] != "c":
        return False
    last = parts[-1]
    own_temp = last.endswith(TEMP_SUFFIX) and last[:-len(TEMP_SUFFIX)].isdigit()  # write_new's, of a chunk file
    return all(p.isdigit() for p in parts[1:-1]) and (last.isdigit() or (not is_dir and (
        own_temp or bool(_PARTIAL.match(last)))))


def _allowed_in_bookkeeping(relative: Path, is_dir: bool) -> bool:
    parts = relative.parts
    name = parts[-1]
    base = name[:-4] if name.endswith(".tmp") else name
    if len(parts) == 1:
        return (name == "done" and is_dir) or (not is_dir and base in _BOOK_FILES)
    return len(parts) == 2 and parts[0] == "done" and not is_dir and bool(_CHUNK_MARKER.match(base))


def foreign_entries(path, limit: int = 8) -> list[str]:
    """What inside the folder ``path`` segslip did not write (symbolic links included,
    never followed), as paths relative to it; at most ``limit`` of them. A folder
    without an identity marker is foreign as a whole: its entries are listed."""
    root = Path(path)
    ident = identity(root)
    if ident is None:
        return sorted(p.name + ("/" if p.is_dir() else "") for p in root.iterdir())[:limit]
    entries = set(ident.get("entries", []))
    found: list[str] = []
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        here = Path(dirpath).relative_to(root)
        for name, is_dir in [(d, True) for d in dirnames] + [(f, False) for f in filenames]:
            relative = here / name
            full = root / relative
            if full.is_symlink():
                found.append(f"{relative} (a symbolic link)")
            elif not _allowed(relative, is_dir, entries):
                found.append(str(relative) + ("/" if is_dir else ""))
            if len(found) >= limit:
                return found
        dirnames[:] = [d for d in dirnames if not (Path(dirpath) / d).is_symlink()
                       and _allowed(here / d, True, entries)]
    return found


def leftover_temporaries(path, limit: int | None = None) -> list[str]:
    """The temporaries of ``write_new`` that a cut-short write left in the store at
    ``path`` (a chunk file's ``<var>/c/i/j.tmp``, a bookkeeping file's ``*.tmp``): regular
    files of segslip's own naming where segslip writes, never a link; relative paths.
    They are segslip's own debris: ``--resume`` removes them, ``verify`` notes them."""
    root = Path(path)
    ident = identity(root)
    if ident is None:
        return []
    entries = set(ident.get("entries", []))
    found: list[str] = []
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        here = Path(dirpath).relative_to(root)
        for name in filenames:
            relative = here / name
            if is_own_temp(root / relative) and _allowed(relative, False, entries):
                found.append(str(relative))
                if limit is not None and len(found) >= limit:
                    return found
        dirnames[:] = [d for d in dirnames if not (Path(dirpath) / d).is_symlink()
                       and _allowed(here / d, True, entries)]
    return found


def _allowed(relative: Path, is_dir: bool, entries: set) -> bool:
    top, rest = relative.parts[0], Path(*relative.parts[1:]) if len(relative.parts) > 1 else None
    if rest is None:
        if top == BOOKKEEPING or top in entries:
            return is_dir
        return not is_dir and (top == "zarr.json" or bool(_PARTIAL.match(top)))
    if top == BOOKKEEPING:
        return _allowed_in_bookkeeping(rest, is_dir)
    return top in entries and _allowed_in_array(rest, is_dir)


def check_removable(path, action: str) -> None:
    """Refuse (ValueError) unless the folder ``path`` is a segslip store holding nothing
    segslip did not write: the only folders segslip ever deletes or replaces."""
    path = Path(path)
    if identity(path) is None:
        found = ", ".join(foreign_entries(path)) or "nothing"
        raise ValueError(f"{str(path)!r} is not a segslip store (no {BOOKKEEPING}/{IDENTITY}; it holds: {found}): "
                         f"refusing to {action} it; give another --out")
    foreign = foreign_entries(path)
    if foreign:
        raise ValueError(f"{str(path)!r} holds files segslip did not write ({', '.join(foreign)}): refusing to "
                         f"{action} it; move them out or give another --out")


def _plain_path(path) -> Path:
    """``path`` made absolute and normalised (``.`` and ``..`` resolved, links not)."""
    return Path(os.path.abspath(os.fspath(path)))


def _refuse_cwd(path: Path) -> None:
    """A new store is built beside its path and renamed into place: never onto the
    current folder or one that contains it."""
    here = Path(os.getcwd())
    if path == here or path in here.parents:
        raise ValueError(f"--out {str(path)!r} is the current folder (or contains it): a new store is built beside "
                         "its path and renamed into place; give a new folder name, e.g. --out sweep.zarr")


def _refuse_odd_path(path: Path) -> None:
    if path.is_symlink():
        raise ValueError(f"--out {str(path)!r} is a symbolic link"
                         f"{'' if path.exists() else ' to nothing'}: segslip never writes through a link; "
                         "give the real path")
    if path.exists() and not path.is_dir():
        raise ValueError(f"--out {str(path)!r} is a file, not a store folder: give another --out")


# ------------------------------------------------------------------ the lock
def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, another user's
        return True
    return True


def _lock_holders(path: Path) -> list[int]:
    """The pids of processes with the lock file open (Linux /proc; empty elsewhere)."""
    try:
        target = os.stat(path)
    except OSError:
        return []
    found = []
    for entry in Path("/proc").glob("[0-9]*"):
        try:
            for fd in (entry / "fd").iterdir():
                st = os.stat(fd)
                if (st.st_dev, st.st_ino) == (target.st_dev, target.st_ino):
                    found.append(int(entry.name))
                    break
        except OSError:
            continue
    return sorted(p for p in found if p != os.getpid())


def _take_lock(path: Path, store: Path, notice: Callable[[str], None] | None = None):
    """An exclusive, non-blocking flock on ``path`` (the store's lock file); the open file
    descriptor holds it until closed. A held lock is refused naming the holder's pid.

    The kernel releases a flock when the last descriptor of its holder closes, so a lock
    whose holder died is free: it is taken over, and ``notice`` is told which pid left
    it. A lock still held although the pid it names is gone is held by leftover processes
    that inherited it: they are named in the refusal."""
    links = links_on_the_way(store, path.relative_to(store))
    if links is not None:
        raise ValueError(f"{str(links)!r} is a symbolic link inside the store: refusing to use the store")
    with os_errors("lock the store", store, "nothing was changed"):
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
    previous = os.pread(fd, 64, 0).decode(errors="replace").strip()
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        holder = int(previous) if previous.isdigit() else None
        if holder is not None and not _pid_alive(holder):
            others = _lock_holders(path)
            named = f"processes {', '.join(map(str, others))}" if others else "other processes"
            raise ValueError(f"the store {str(store)!r} is locked by {named} left over from segslip pid {holder}, "
                             f"which no longer runs: end them{' (kill ' + ' '.join(map(str, others)) + ')' if others else ''} "
                             "and continue with --resume") from None
        raise ValueError(f"the store {str(store)!r} is being written by another segslip process (pid "
                         f"{previous or 'unknown'}): wait for it to finish, or stop it and continue with --resume") from None
    if previous.isdigit() and int(previous) != os.getpid() and notice is not None:
        notice(f"the store's lock was left by segslip pid {previous}, which no longer runs: taken over")
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    hold_lock(fd)
    return fd


def _notice(message: str) -> None:
    print(f"segslip: {message}", file=sys.stderr)


def _release(fd) -> None:
    """Release the lock: its pid is cleared first, so that a pid left in the lock file
    always names a holder that did not end cleanly."""
    if fd is not None:
        drop_lock(fd)
        try:
            os.ftruncate(fd, 0)
        except OSError:
            pass
        try:
            os.close(fd)  # closing the descriptor releases the flock
        except OSError:
            pass


@dataclass
class StoreReport:
    """What ``verify_store`` found.

    Parameters
    ----------
    path : str
        The store.
    chunks_total, chunks_done : int
        Chunks of the grid, and those with a verified completion marker.
    bad_chunks : list of str
        Chunks that failed verification, each with the reason.
    problems : list of str
        Everything else wrong (spec, markers, metadata, foreign files).
    complete : bool
        Whether the store is finished (the performance index is written and verified).
    marked_complete : bool
        Whether its ``complete`` marker is there (finished once, maybe damaged since).
    debris : list of str
        Temporaries a cut-short write left (``leftover_temporaries``): segslip's own, not
        a problem; ``--resume`` removes them.
    """

    path: str
    chunks_total: int = 0
    chunks_done: int = 0
    bad_chunks: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    complete: bool = False
    marked_complete: bool = False
    debris: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when nothing is wrong and the store is complete."""
        return not self.bad_chunks and not self.problems and self.complete

    def text(self) -> str:
        """The report as lines of text (``segslip verify`` prints it)."""
        lines = [f"store {self.path}: " + ("OK" if self.ok else "NOT OK"),
                 f"  chunks: {self.chunks_done} of {self.chunks_total} verified done"
                 + ("" if self.complete else "; finished once, damaged since" if self.marked_complete
                    else "; the store is not finished (performance index not written)")]
        lines += [f"  bad chunk {b}" for b in self.bad_chunks]
        lines += [f"  problem: {p}" for p in self.problems]
        if self.debris:
            lines.append(f"  note: {len(self.debris)} temporary file(s) of a cut-short write (e.g. {self.debris[0]}); "
                         "segslip's own, removed by --resume")
        if self.bad_chunks or (self.chunks_total and not self.complete):
            lines.append("  repair: rerun the sweep with --resume (bad or missing chunks are recomputed)")
        return "\n".join(lines)


# ------------------------------------------------------------------ the store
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
        path = _plain_path(path)
        _refuse_odd_path(path)
        _refuse_cwd(path)
        old_lock = None
        if path.exists() and any(path.iterdir()):
            if not overwrite:
                raise StoreTaken(f"the store {str(path)!r} already exists: continue it with --resume, or replace "
                                 "it with --overwrite")
            check_removable(path, "overwrite")
            old_lock = _take_lock(path / BOOKKEEPING / "lock", path, _notice)
        try:
            store = cls._build(path, spec, tuple(int(c) for c in chunk_shape), replace=old_lock is not None)
        finally:
            _release(old_lock)
        store.created = True
        return store

    @classmethod
    def _build(cls, path: Path, spec: SweepSpec, chunk_shape: tuple, replace: bool) -> "SweepStore":
        parent = path.parent
        with os_errors("create the store in", parent if str(parent) else ".", "nothing was written"):
            parent.mkdir(parents=True, exist_ok=True)
            _remove_stale_siblings(path)
            building = parent / f".{path.name}{_NEW_PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
            (building / BOOKKEEPING).mkdir(parents=True)
        lock = None
        try:
            with os_errors("create the store", path, "nothing was written"):
                lock = _take_lock(building / BOOKKEEPING / "lock", building)
                names = list(spec.outputs) + list(spec.axis_names)
                write_new(building / BOOKKEEPING / IDENTITY, json.dumps(
                    {"made_by": "segslip", "store_format": STORE_FORMAT, "entries": names}, indent=1).encode(),
                    durable=False)  # durable with the metadata, by _write_empty's sync
                _write_empty(building, spec, chunk_shape)
                _swap_into_place(building, path, replace)
        except BaseException:
            _release(lock)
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
        path = _plain_path(path)
        _refuse_odd_path(path)
        if not path.exists() or not any(path.iterdir()):
            try:
                return cls.create(path, spec, chunk_shape)
            except StoreTaken:
                pass  # another writer created it meanwhile: resume it (its lock decides who writes)
        check_target(path, spec, resume=True)
        info = _read_spec_file(path)
        lock = _take_lock(path / BOOKKEEPING / "lock", path, _notice)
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
                             "chunk can be trusted: recompute it with --overwrite")
        metadata = _check_files(self.path, info.get("files", {}))
        if metadata:
            raise ValueError(f"the store {str(self.path)!r} has corrupt metadata ({'; '.join(metadata[:3])}): "
                             "recompute it with --overwrite")
        complete_ok = True
        names = chunk_outputs(self.spec.outputs)
        for index, _ in chunk_blocks(self.spec.shape, self.chunk_shape):
            reason = _chunk_problem(self.path, index, names, info)
            if reason is not None and reason != "not computed":
                self.repaired.append(f"{chunk_name(index)}: {reason}")
                _forget_chunk(self.path, index, names)
                complete_ok = False
        if self.is_complete() and (not complete_ok or _complete_problems(self.path)):
            (self.path / BOOKKEEPING / "complete").unlink()

    # ---- chunks ----
    def done_chunks(self) -> set[tuple[int, ...]]:
        """Indices of the chunks whose completion marker is there (verified on opening)."""
        done = set()
        for marker in (self.path / BOOKKEEPING / "done").iterdir():
            if _CHUNK_MARKER.match(marker.name):
                done.add(tuple(int(p) for p in marker.name.split(".")[1:]))
        return done

    def _encoders(self) -> dict | None:
        """name -> (little-endian dtype, zstd codec) when every output's codec chain is
        zarr's ``bytes`` + ``zstd`` (as this module creates them), so chunks can be
        encoded here and written in one pass; None: write through zarr instead."""
        if not hasattr(self, "_encoder_table"):
            self._encoder_table = _direct_encoders(self.path)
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
                                 "other codecs): recompute it with --overwrite")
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
                             "--overwrite")
        blocks = chunk_blocks(self.spec.shape, self.chunk_shape)
        inputs = {name: self._read_whole(name, blocks) for name in ("cost_of_locomotion", "mobility", "eigenvalue")}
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
                             "--overwrite")
        dtype = output_table(name)[0]
        out = np.full(self.spec.shape, fill_value(dtype), dtype=dtype)
        for index, slices in blocks:
            chunk = decode_chunk(read_plain(self.path / name / chunk_key(index)), self.chunk_shape, dtype,
                                 self._codec)
            out[slices] = chunk[tuple(slice(0, s.stop - s.start) for s in slices)]
        return out

    def close(self) -> None:
        """Release the lock (the store stays as it is)."""
        _release(self._lock)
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


def _outputs_of(path: Path) -> tuple[str, ...]:
    """The outputs the store at ``path`` records (``stored_outputs`` of its spec.json)."""
    return stored_outputs(_read_spec_file(path)["spec"])


def _direct_encoders(path: Path) -> dict | None:
    """The encoders of ``SweepStore._write_encoded`` from each output's zarr.json (the
    ``_layout`` chain: little-endian bytes + zstd), or None if any output uses another
    codec chain (such a store is refused rather than written with the wrong codec)."""
    from numcodecs import Zstd

    try:
        names = chunk_outputs(_outputs_of(path))
    except (ValueError, OSError):
        return None
    table = {}
    for name in names:
        try:
            meta = _json_file(path / name / "zarr.json", "array metadata")
        except (ValueError, OSError):
            return None
        codecs = meta.get("codecs", [])
        if len(codecs) != 2 or codecs[0].get("name") != "bytes" or codecs[1].get("name") != "zstd":
            return None
        endian = codecs[0].get("configuration", {}).get("endian", "little")
        config = codecs[1].get("configuration", {})
        dtype = output_table(name)[0]
        if endian != "little" or meta.get("data_type") != dtype:
            return None
        table[name] = (np.dtype(dtype).newbyteorder("<"),
                       Zstd(level=int(config.get("level", 0)), checksum=bool(config.get("checksum", False))))
    return table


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


def _swap_into_place(building: Path, path: Path, replace: bool) -> None:
    """Rename the finished ``building`` folder to ``path``; with ``replace``, the old
    store (already checked to be segslip's) is moved aside first and removed after."""
    if replace:
        old = path.parent / f".{path.name}{_OLD_PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
        os.rename(path, old)
        try:
            os.rename(building, path)
        except BaseException:
            os.rename(old, path)
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:
        try:
            os.rename(building, path)  # atomic; also replaces an empty folder
        except OSError as error:
            if path.exists() and (path.is_dir() and any(path.iterdir())):
                raise StoreTaken(f"the store {str(path)!r} already exists: continue it with --resume, or replace "
                                 "it with --overwrite") from None
            raise error
    fsync_path(path.parent)


def _remove_stale_siblings(path: Path) -> None:
    """Remove half-built or half-removed stores a killed run left beside ``path``: only
    hidden siblings of segslip's own naming that carry the identity marker, hold nothing
    foreign and whose lock nobody holds."""
    prefixes = (f".{path.name}{_NEW_PREFIX}", f".{path.name}{_OLD_PREFIX}")
    try:
        candidates = [p for p in path.parent.iterdir() if p.name.startswith(prefixes)]
    except OSError:
        return
    for candidate in candidates:
        if candidate.is_symlink() or not candidate.is_dir() or identity(candidate) is None:
            continue
        if foreign_entries(candidate):
            continue
        try:
            lock = _take_lock(candidate / BOOKKEEPING / "lock", candidate)
        except (ValueError, OSError):
            continue
        try:
            shutil.rmtree(candidate, ignore_errors=True)
        finally:
            _release(lock)


# ------------------------------------------------------------------ verification
def _read_spec_file(path: Path) -> dict:
    spec_file = path / BOOKKEEPING / "spec.json"
    try:
        info = _json_file(spec_file, "the store's spec file")
    except FileNotFoundError:
        done = path / BOOKKEEPING / "done"
        count = len([m for m in done.iterdir() if _CHUNK_MARKER.match(m.name)]) if done.is_dir() else 0
        raise ValueError(f"the store {str(path)!r} lost its spec ({BOOKKEEPING}/spec.json), so its {count} finished "
                         "chunks cannot be matched to a spec: put spec.json back, or recompute the store with "
                         "--overwrite") from None
    missing = {"spec", "spec_hash", "shape", "chunk_shape"} - set(info)
    if missing:
        raise ValueError(f"the store's spec file {str(spec_file)!r} is corrupt (missing {sorted(missing)})")
    return info


def _check_files(root: Path, files: dict, skip=()) -> list[str]:
    problems = []
    for relative, expected in files.items():
        if relative in skip:
            continue
        found = sha256_of(root / relative)
        if found != expected:
            problems.append(f"{relative} {'is missing' if found is None else 'changed (SHA-256 mismatch)'}")
    return problems


def _chunk_problem(root: Path, index: Sequence[int], names: Sequence[str], info: dict) -> str | None:
    """None when the chunk is done, its marker is this cell's and every file matches the
    marker's SHA-256; else ``not computed`` or what is wrong. ``names``: the chunk
    outputs the store records (its marker must list exactly those); ``info``: the
    store's spec.json (the marker must carry its spec hash and chunk shape)."""
    marker = root / BOOKKEEPING / "done" / chunk_name(index)
    if not marker.exists() and not marker.is_symlink():
        return "not computed"
    try:
        recorded = _json_file(marker, "done-marker")
    except (ValueError, OSError) as error:
        return str(error)
    files = recorded.get("files")
    if not isinstance(files, dict) or set(files) != set(names):
        return f"done-marker {str(marker)!r} is corrupt (it does not list the chunk's files)"
    # a chunk file copied with its marker from another cell (or store) hashes true to
    # that marker: the marker's own record of its cell must be this one's
    if recorded.get("chunk") != [int(i) for i in index]:
        return (f"done-marker {str(marker)!r} belongs to chunk {recorded.get('chunk')!r}, not to "
                f"{[int(i) for i in index]} (copied from another cell?)")
    for key in ("spec_hash", "chunk_shape"):  # markers of store format 2 carry only chunk and files
        if key in recorded and recorded[key] != info.get(key):
            return f"done-marker {str(marker)!r} belongs to another store (its {key} differs)"
    key = chunk_key(index)
    for name, expected in files.items():
        try:
            found = sha256_of(root / name / key)
        except OSError as error:
            return f"{name}/{key.as_posix()} cannot be read ([Errno {error.errno}] {error.strerror})"
        if found != expected:
            if found is None:
                return f"{name}/{key.as_posix()} is missing"
            return f"{name}/{key.as_posix()} " + ("should not exist" if expected is None else
                                                  "changed (SHA-256 mismatch: flipped, truncated or overwritten)")
    return None


def _forget_chunk(root: Path, index: Sequence[int], names: Sequence[str]) -> None:
    """Drop a bad chunk's marker and its files (regular files of our own store)."""
    (root / BOOKKEEPING / "done" / chunk_name(index)).unlink(missing_ok=True)
    for name in names:
        chunk_file = root / name / chunk_key(index)
        if chunk_file.is_file() and not chunk_file.is_symlink():
            chunk_file.unlink()


def _complete_problems(root: Path) -> list[str]:
    try:
        recorded = _json_file(root / BOOKKEEPING / "complete", "the store's complete-marker")
    except (ValueError, OSError) as error:
        return [str(error)]
    return _check_files(root, recorded.get("files", {}))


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


def verify_store(path) -> StoreReport:
    """Check a store: its identity, foreign files, spec, metadata, every chunk against its
    done-marker's SHA-256, and the performance index against the complete-marker.

    Parameters
    ----------
    path : path-like
        The store.

    Returns
    -------
    StoreReport
        ``ok`` when nothing is wrong and the store is complete.

    Raises
    ------
    ValueError
        When ``path`` does not exist or is not a folder.

    Examples
    --------
    >>> verify_store("sweep.zarr").ok  # doctest: +SKIP
    True
    """
    root = Path(path)
    if not root.is_dir():
        raise ValueError(f"{str(root)!r} is not a store folder" + ("" if root.exists() else " (it does not exist)"))
    report = StoreReport(str(root))
    if identity(root) is None:
        report.problems.append(f"not a segslip store (no {BOOKKEEPING}/{IDENTITY})")
        return report
    foreign = foreign_entries(root)
    if foreign:
        report.problems.append(f"files segslip did not write: {', '.join(foreign)}")
    report.debris = leftover_temporaries(root, limit=8)
    try:
        info = _read_spec_file(root)
    except ValueError as error:
        report.problems.append(str(error))
        return report
    complete = (root / BOOKKEEPING / "complete").exists()
    report.problems += _check_files(root, info.get("files", {}))
    if not (root / BOOKKEEPING / "done").is_dir():
        report.problems.append(f"the {BOOKKEEPING}/done folder is missing")
        return report
    try:
        names = chunk_outputs(stored_outputs(info["spec"]))
    except ValueError as error:
        report.problems.append(str(error))
        return report
    blocks = chunk_blocks(tuple(info["shape"]), tuple(info["chunk_shape"]))
    report.chunks_total = len(blocks)
    for index, _ in blocks:
        reason = _chunk_problem(root, index, names, info)
        if reason is None:
            report.chunks_done += 1
        elif reason != "not computed":
            report.bad_chunks.append(f"{chunk_name(index)}: {reason}")
    report.marked_complete = complete
    if complete:
        index_problems = _complete_problems(root)
        report.problems += [f"performance index: {p}" for p in index_problems]
        report.complete = not index_problems and report.chunks_done == report.chunks_total
    return report


def open_store(path, *, verify: bool = True):
    """A finished store as an xarray Dataset, loaded into memory.

    Parameters
    ----------
    path : path-like
        The store.
    verify : bool
        Check every chunk's SHA-256 first (``verify_store``); a store that fails is
        refused rather than read with wrong numbers.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    ValueError
        Not a segslip store, not finished, or failing verification (how to repair).
    """
    import xarray as xr

    root = Path(path)
    if not root.is_dir():
        raise ValueError(f"{str(root)!r} is not a segslip sweep store ("
                         + ("not a folder)" if root.exists() else "it does not exist)"))
    if identity(root) is None:
        raise ValueError(f"{str(root)!r} is not a segslip sweep store (no {BOOKKEEPING}/{IDENTITY}): only stores "
                         "written by segslip sweep can be verified and read")
    if verify:
        report = verify_store(root)
        if not report.ok:
            found = (report.bad_chunks + report.problems)[:3]
            if found:
                raise ValueError(f"the store {str(root)!r} cannot be read: {'; '.join(found)}; see segslip verify "
                                 f"{root}, and repair it by rerunning its sweep with --resume")
            raise ValueError(f"the store {str(root)!r} is not finished ({report.chunks_done} of "
                             f"{report.chunks_total} chunks done; the rest is not computed): finish it by "
                             f"rerunning its sweep with --resume (see segslip verify {root})")
    with os_errors("read the store", root):
        try:
            if _direct_encoders(root) is not None:
                return _read_layout(root)  # our own layout: decode it directly
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # consolidated metadata of Zarr v3 is an extension
                with xr.open_zarr(root, consolidated=None, chunks=None) as dataset:
                    return dataset.load()
        except (OSError, ValueError):
            raise
        except Exception as error:  # noqa: BLE001 - an undecodable chunk, whatever the codec raises
            raise ValueError(f"the store {str(root)!r} cannot be decoded ({type(error).__name__}: {error}); see "
                             f"segslip verify {root}, and repair it by rerunning its sweep with --resume") from None


def _read_layout(root: Path):
    """The Dataset of a store in this module's layout, decoded here (the same values and
    attributes as ``xarray.open_zarr``, without zarr's per-array machinery)."""
    import xarray as xr

    info = _read_spec_file(root)
    shape, chunk_shape = tuple(info["shape"]), tuple(info["chunk_shape"])
    blocks = chunk_blocks(shape, chunk_shape)
    codec = next(iter(_direct_encoders(root).values()))[1]

    def attributes(name: str) -> dict:
        meta = _json_file(root / name / "zarr.json", "array metadata")
        return {k: v for k, v in meta.get("attributes", {}).items() if k != "_FillValue"}

    variables = {}
    for name in stored_outputs(info["spec"]):
        dtype = output_table(name)[0]
        values = np.full(shape, fill_value(dtype), dtype=dtype)
        for index, slices in blocks:
            chunk = decode_chunk(read_plain(root / name / chunk_key(index)), chunk_shape, dtype, codec)
            values[slices] = chunk[tuple(slice(0, s.stop - s.start) for s in slices)]
        variables[name] = (tuple(info["axes"]), values, attributes(name))
    coords = {}
    for axis, n in zip(info["axes"], shape):
        values = decode_chunk(read_plain(root / axis / chunk_key((0,))), (n,), "float64", codec)
        coords[axis] = (axis, values, attributes(axis))
    root_meta = _json_file(root / "zarr.json", "the store's root metadata")
    return xr.Dataset(variables, coords=coords, attrs=root_meta.get("attributes", {}))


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
    path = _plain_path(path)
    if resume and overwrite:
        raise ValueError("give either --resume or --overwrite, not both")
    _refuse_odd_path(path)
    if not path.exists() or not any(path.iterdir()):
        _refuse_cwd(path)
        return
    if not resume and not overwrite:
        raise ValueError(f"the store {str(path)!r} already exists: continue it with --resume, or replace it with "
                         "--overwrite")
    check_removable(path, "resume into" if resume else "overwrite")
    if resume:
        info = _read_spec_file(path)
        if info.get("spec_hash") != spec.spec_hash():
            differences = _differences(info.get("spec", {}), json.loads(spec.canonical_json()))
            raise ValueError(f"the store {str(path)!r} was made from a different spec (hash "
                             f"{str(info.get('spec_hash'))[:12]} vs {spec.spec_hash()[:12]}; differs in "
                             f"{differences}): refusing to resume; use another --out or --overwrite")
