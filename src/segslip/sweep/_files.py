"""File-system primitives of the store: durable atomic writes that never follow a
symbolic link, SHA-256 of a file, a JSON file read as a one-line error, and OS errors
turned into one-line messages."""

from __future__ import annotations

import contextlib
import ctypes
import errno
import hashlib
import json
import os
from pathlib import Path

NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
#: the suffix of ``write_new``'s temporaries
TEMP_SUFFIX = ".tmp"
_HINTS = {
    errno.EROFS: "the file system is read-only",
    errno.ENOSPC: "the disk is full",
    errno.EDQUOT: "the disk quota is exhausted",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
    errno.ENOTDIR: "a part of the path is not a folder",
    errno.ELOOP: "a symbolic link is in the way (segslip never writes through one)",
    errno.EISDIR: "a folder is in the way",
}


def describe(error: OSError) -> str:
    """``[Errno N] reason`` of an OS error, with what it means for the user."""
    hint = _HINTS.get(error.errno or -1)
    text = f"[Errno {error.errno}] {error.strerror or error}"
    return f"{text} ({hint})" if hint and hint.lower() not in text.lower() else text


@contextlib.contextmanager
def os_errors(action: str, path, advice: str = ""):
    """Turn an ``OSError`` raised inside the block into a one-line ``ValueError``:
    ``cannot <action> '<path>': [Errno N] reason; <advice>``."""
    try:
        yield
    except OSError as error:
        tail = f"; {advice}" if advice else ""
        raise ValueError(f"cannot {action} {str(path)!r}: {describe(error)}{tail}") from None


def fsync_path(path: Path) -> None:
    """fsync a file or folder by path (best effort on file systems that refuse it)."""
    flags = os.O_RDONLY | NOFOLLOW | (getattr(os, "O_DIRECTORY", 0) if path.is_dir() else 0)
    try:
        fd = os.open(path, flags)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _libc_syncfs():
    try:
        function = ctypes.CDLL(None, use_errno=True).syncfs
    except (OSError, AttributeError):  # not Linux: fall back to sync()
        return None
    function.argtypes = [ctypes.c_int]
    return function


_SYNCFS = _libc_syncfs()


def sync_filesystem(path: Path) -> None:
    """Make everything written so far on the file system of ``path`` durable, in one
    call (Linux ``syncfs``; ``sync`` elsewhere): one journal commit instead of an fsync
    per file, each of which costs a journal commit of its own."""
    if _SYNCFS is None:
        os.sync()
        return
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        if _SYNCFS(fd) != 0:
            os.sync()
    finally:
        os.close(fd)


def write_new(path: Path, data: bytes, durable: bool = True) -> None:
    """Write ``data`` to ``path`` atomically, never through a symbolic link: written to
    ``path.tmp`` (opened with O_NOFOLLOW), renamed into place (a rename replaces a link,
    it does not follow it). ``durable``: fsync the file before the rename and the folder
    after it; otherwise the next ``sync_filesystem`` makes it durable. A write that fails
    (an ``OSError``, Ctrl-C, any exception) removes its temporary before raising."""
    tmp = temp_name(path)
    if tmp.is_symlink():
        tmp.unlink()
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | NOFOLLOW, 0o644)
    try:
        try:
            view = memoryview(data)
            while view:
                written = os.write(fd, view)
                view = view[written:]
            if durable:
                os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
    except BaseException:
        # our own temporary (opened above, never through a link): a failed write, a full
        # disk or Ctrl-C leaves no debris; the unlink of a file already renamed fails quietly
        with contextlib.suppress(OSError):
            if not tmp.is_symlink():
                tmp.unlink()
        raise
    if durable:
        fsync_path(path.parent)


def temp_name(path: Path) -> Path:
    """The temporary ``write_new`` writes ``path`` through: ``<name>.tmp`` beside it."""
    return path.with_name(path.name + TEMP_SUFFIX)


def is_own_temp(path: Path) -> bool:
    """Whether ``path`` is a temporary of ``write_new`` (segslip's own debris when a write
    was cut short): a regular file, not a symbolic link, named ``<name>.tmp``."""
    return path.name.endswith(TEMP_SUFFIX) and not path.is_symlink() and path.is_file()


def read_plain(path: Path) -> bytes:
    """The bytes of a regular file, refusing a symbolic link (O_NOFOLLOW)."""
    fd = os.open(path, os.O_RDONLY | NOFOLLOW)
    try:
        chunks = []
        while True:
            block = os.read(fd, 1 << 20)
            if not block:
                return b"".join(chunks)
            chunks.append(block)
    finally:
        os.close(fd)


def sha256_of(path: Path) -> str | None:
    """SHA-256 (hex) of a regular file's bytes; None when there is no such file."""
    try:
        return hashlib.sha256(read_plain(path)).hexdigest()
    except FileNotFoundError:
        return None


def links_on_the_way(root: Path, relative: Path) -> Path | None:
    """The first symbolic link among ``root/relative`` and the folders leading to it
    (below ``root``), or None: a write there would land outside the store."""
    current = root
    for part in relative.parts:
        current = current / part
        if current.is_symlink():
            return current
        if not current.exists():
            return None
    return None


def read_json(path: Path, what: str) -> dict:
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
