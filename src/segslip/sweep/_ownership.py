"""What in a store is segslip's, and the rules that keep segslip to it: the identity
marker, the lock, the chunk markers' names, and the path checks that keep every write
away from symbolic links and from anything segslip did not make.

* ``_segslip/identity.json``: written first, before any data: says segslip made the
  store and lists the top-level entries it writes. segslip replaces or repairs a folder
  only when this marker is there and nothing else is inside (``foreign_entries``).
* ``_segslip/lock``: an exclusive ``fcntl.flock`` held by the one process writing the
  store; a second writer is refused at once, naming the holder's pid. The descriptor is
  registered with ``segslip._process.hold_lock``, so forked workers close it and a dead
  parent's lock is not kept alive by its children.
* A new store is built in a hidden sibling folder and renamed into place
  (``swap_into_place``), so the store's path holds either nothing or a whole, resumable
  store; half-built siblings a kill left are removed only when they are provably
  segslip's (``remove_stale_siblings``).
* A temporary a kill left behind (``<var>/c/i/j.tmp``, ``_segslip/...tmp``: a regular
  file of that naming, never a link) is segslip's own debris: ``--resume`` removes it,
  ``verify`` notes it, neither calls it foreign (``leftover_temporaries``).
"""

from __future__ import annotations

import fcntl
import os
import re
import secrets
import shutil
import sys
from pathlib import Path
from typing import Callable, Sequence

from .._process import drop_lock, hold_lock
from ._files import TEMP_SUFFIX, fsync_path, is_own_temp, links_on_the_way, os_errors, read_json

BOOKKEEPING = "_segslip"
IDENTITY = "identity.json"
#: the identity marker's ``store_format``: the bookkeeping's layout (markers, spec.json)
STORE_FORMAT = 2
_BOOK_FILES = {"zarr.json", IDENTITY, "spec.json", "lock", "complete"}
#: a done-marker's name (``chunk_name``)
CHUNK_MARKER = re.compile(r"^c(\.\d+)*$")


def overwrite_hint(path) -> str:
    """``--overwrite`` as a refusal may suggest it: with what it throws away, the store
    and its finished chunks (counted from their markers), so no one is told to delete
    finished work without being told so."""
    done = Path(path) / BOOKKEEPING / "done"
    try:
        count = sum(1 for marker in done.iterdir() if CHUNK_MARKER.match(marker.name)) if done.is_dir() else 0
    except OSError:
        count = 0
    return (f"--overwrite (which deletes the store and its {count} finished chunk{'s' if count != 1 else ''})"
            if count else "--overwrite (which deletes the store)")
_PARTIAL = re.compile(r"^[\w]+\.[0-9a-f]{32}\.partial$")  # zarr's LocalStore's own atomic-write temporaries
NEW_PREFIX = ".segslip-new-"
_OLD_PREFIX = ".segslip-old-"


class StoreTaken(ValueError):
    """The store's path was taken by another process while this one built its store."""


def chunk_name(index: Sequence[int]) -> str:
    """The done-marker name of a chunk: ``c.<i>.<j>...`` (``c`` for a 0-d grid)."""
    return "c" + "".join(f".{int(i)}" for i in index) if len(index) else "c"



# ------------------------------------------------------------------ what is ours
def identity(path) -> dict | None:
    """The identity marker of a segslip store at ``path``, or None if there is none."""
    marker = Path(path) / BOOKKEEPING / IDENTITY
    if marker.is_symlink() or not marker.is_file():
        return None
    try:
        data = read_json(marker, "the store's identity marker")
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
    return len(parts) == 2 and parts[0] == "done" and not is_dir and bool(CHUNK_MARKER.match(base))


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


def plain_path(path) -> Path:
    """``path`` made absolute and normalised (``.`` and ``..`` resolved, links not)."""
    return Path(os.path.abspath(os.fspath(path)))


def refuse_cwd(path: Path) -> None:
    """A new store is built beside its path and renamed into place: never onto the
    current folder or one that contains it."""
    here = Path(os.getcwd())
    if path == here or path in here.parents:
        raise ValueError(f"--out {str(path)!r} is the current folder (or contains it): a new store is built beside "
                         "its path and renamed into place; give a new folder name, e.g. --out sweep.zarr")


def refuse_odd_path(path: Path) -> None:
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


def take_lock(path: Path, store: Path, notice: Callable[[str], None] | None = None):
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


def print_notice(message: str) -> None:
    print(f"segslip: {message}", file=sys.stderr)


def release_lock(fd) -> None:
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


# ------------------------------------------------------------------ building beside, renaming into place
def swap_into_place(building: Path, path: Path, replace: bool) -> None:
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
                                 f"it with {overwrite_hint(path)}") from None
            raise error
    fsync_path(path.parent)


def remove_stale_siblings(path: Path) -> None:
    """Remove half-built or half-removed stores a killed run left beside ``path``: only
    hidden siblings of segslip's own naming that carry the identity marker, hold nothing
    foreign and whose lock nobody holds."""
    prefixes = (f".{path.name}{NEW_PREFIX}", f".{path.name}{_OLD_PREFIX}")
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
            lock = take_lock(candidate / BOOKKEEPING / "lock", candidate)
        except (ValueError, OSError):
            continue
        try:
            shutil.rmtree(candidate, ignore_errors=True)
        finally:
            release_lock(lock)
