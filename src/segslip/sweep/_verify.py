"""Verification of a store: every chunk file against the SHA-256 in its done-marker,
every metadata and coordinate file against spec.json, the performance index against the
complete-marker, and the store's identity and foreign content (``verify_store``).

* ``_segslip/spec.json``: the canonical spec, its SHA-256, the chunk shape and the
  SHA-256 of every metadata and coordinate file.
* ``_segslip/done/<chunk>``: a chunk's completion marker with its own cell (``chunk``:
  the chunk index), the store's ``spec_hash`` and ``chunk_shape``, and the SHA-256 of
  each of its files (every chunk file is written, even one of fill values only; ``null``
  would mean "no file"). A marker copied with its files from another cell or store is
  bad (markers without ``spec_hash`` and ``chunk_shape``, of earlier stores, are checked
  by cell alone). A chunk counts as done only if its marker is there and every hash
  matches.
* ``_segslip/complete``: the hashes of the performance index's files.

Integrity is a SHA-256 per chunk file in the done-marker rather than zarr's crc32c codec:
a hash in the marker also catches a deleted chunk file (zarr reads a missing chunk as
its fill value, which a codec can never flag), verification needs no decoding, and the
arrays keep the plain codec chain every Zarr reader knows.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from ._chunks import chunk_blocks
from ._files import read_json, sha256_of
from ._layout import chunk_key
from ._outputs import chunk_outputs, stored_outputs
from ._ownership import BOOKKEEPING, CHUNK_MARKER, IDENTITY, chunk_name, foreign_entries, identity, leftover_temporaries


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


def read_spec_file(path: Path) -> dict:
    spec_file = path / BOOKKEEPING / "spec.json"
    try:
        info = read_json(spec_file, "the store's spec file")
    except FileNotFoundError:
        done = path / BOOKKEEPING / "done"
        count = len([m for m in done.iterdir() if CHUNK_MARKER.match(m.name)]) if done.is_dir() else 0
        raise ValueError(f"the store {str(path)!r} lost its spec ({BOOKKEEPING}/spec.json), so its {count} finished "
                         "chunks cannot be matched to a spec: put spec.json back, or recompute the store with "
                         "--overwrite, which deletes them") from None
    missing = {"spec", "spec_hash", "shape", "chunk_shape"} - set(info)
    if missing:
        raise ValueError(f"the store's spec file {str(spec_file)!r} is corrupt (missing {sorted(missing)})")
    return info


def check_files(root: Path, files: dict, skip=()) -> list[str]:
    problems = []
    for relative, expected in files.items():
        if relative in skip:
            continue
        found = sha256_of(root / relative)
        if found != expected:
            problems.append(f"{relative} {'is missing' if found is None else 'changed (SHA-256 mismatch)'}")
    return problems


def chunk_problem(root: Path, index: Sequence[int], names: Sequence[str], info: dict) -> str | None:
    """None when the chunk is done, its marker is this cell's and every file matches the
    marker's SHA-256; else ``not computed`` or what is wrong. ``names``: the chunk
    outputs the store records (its marker must list exactly those); ``info``: the
    store's spec.json (the marker must carry its spec hash and chunk shape)."""
    marker = root / BOOKKEEPING / "done" / chunk_name(index)
    if not marker.exists() and not marker.is_symlink():
        return "not computed"
    try:
        recorded = read_json(marker, "done-marker")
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


def complete_problems(root: Path) -> list[str]:
    try:
        recorded = read_json(root / BOOKKEEPING / "complete", "the store's complete-marker")
    except (ValueError, OSError) as error:
        return [str(error)]
    return check_files(root, recorded.get("files", {}))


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
        info = read_spec_file(root)
    except ValueError as error:
        report.problems.append(str(error))
        return report
    complete = (root / BOOKKEEPING / "complete").exists()
    report.problems += check_files(root, info.get("files", {}))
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
        reason = chunk_problem(root, index, names, info)
        if reason is None:
            report.chunks_done += 1
        elif reason != "not computed":
            report.bad_chunks.append(f"{chunk_name(index)}: {reason}")
    report.marked_complete = complete
    if complete:
        index_problems = complete_problems(root)
        report.problems += [f"performance index: {p}" for p in index_problems]
        report.complete = not index_problems and report.chunks_done == report.chunks_total
    return report
