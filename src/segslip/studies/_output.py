"""The study's output folder (``segslip paper --out DIR``): written only where segslip
may write.

* A new or empty DIR is the study's own.
* An existing DIR holding anything is accepted only with the study's manifest,
  ``paper-manifest.json`` (a regular file written by a previous run). Then every entry of
  DIR must be one the manifest lists, a regular file whose SHA-256 is the one recorded
  there (a manifest without hashes, of an earlier version: not modified after the
  manifest was written), or one of the listed stores, a segslip store holding nothing
  else (``segslip.sweep`` replaces only those). Anything else, and any symbolic link, is
  refused up front, before the study computes, naming the file.
* A run marks the folder as its own before it writes anything else (``begin``: the
  manifest, with ``"complete": false``), so a run that was interrupted or killed leaves
  a folder the next run accepts: there, a regular file or store named as the study names
  its outputs (``OWN_NAMES``) counts as segslip's, whatever its content, since the killed
  run may have written it after the manifest. Links and other names are still refused.
* Every file is written to a temporary and renamed into place (``write_file``): never
  through a link, never half-written.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
from pathlib import Path

from ..sweep import check_removable, read_plain, sha256_of, write_new

MANIFEST = "paper-manifest.json"
#: the sub-folders the study writes
FOLDERS = ("specs", "stores")
#: what the study writes, by name: its figures, summaries, specs and stores
OWN_NAMES = re.compile(r"^(fig_[a-z0-9_]+\.(png|pdf)|summary\.(json|md)|specs/[a-z0-9_]+\.toml|stores/[a-z0-9_]+\.zarr)$")
#: the fresh hidden folder each figure is saved in before its rename (``save_figure``)
FIGURE_PREFIX = ".segslip-figure-"


def _refusal(out: Path, what: str) -> ValueError:
    return ValueError(f"--out {str(out)!r}: {what}; segslip paper writes only into a new folder or one it "
                      "wrote before: give another --out")


def _manifest(out: Path) -> dict | None:
    path = out / MANIFEST
    if path.is_symlink() or not path.is_file():
        return None
    try:
        data = json.loads(read_plain(path).decode())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("files"), list) else None


def check_output_folder(out) -> Path:
    """Refuse ``out`` unless the study may write there (module docstring); changes nothing.

    Raises
    ------
    ValueError
        One line naming --out and the first file in the way.
    """
    out = Path(out)
    if out.is_symlink():
        raise _refusal(out, "is a symbolic link (segslip never writes through one)")
    if not out.exists():
        return out
    if not out.is_dir():
        raise _refusal(out, "is a file, not a folder")
    entries = sorted(out.iterdir())
    if not entries:
        return out
    manifest = _manifest(out)
    if manifest is None:
        raise _refusal(out, f"already holds files segslip did not write (no {MANIFEST} of segslip paper; it holds "
                            f"{entries[0].name})")
    listed = set(manifest["files"])
    hashes = manifest.get("sha256", {})
    unfinished = manifest.get("complete") is False  # a run that did not end: its outputs by name
    written = (out / MANIFEST).stat().st_mtime
    for dirpath, dirnames, filenames in os.walk(out, followlinks=False):
        here = Path(dirpath)
        for name in sorted(dirnames) + sorted(filenames):
            path = here / name
            relative = path.relative_to(out).as_posix()
            if path.is_symlink():
                raise _refusal(out, f"{relative} is a symbolic link (segslip never writes through one)")
            if path.is_dir():
                if relative in FOLDERS or (here == out and name.startswith(FIGURE_PREFIX)):
                    continue  # a figure folder of a killed save: passed over, never written into
                if relative.startswith("stores/") and (relative in listed or (unfinished and OWN_NAMES.match(relative))):
                    check_removable(path, "overwrite")  # a segslip store holding nothing else
                    continue
                raise _refusal(out, f"{relative}/ is not a folder segslip paper wrote")
            if relative == MANIFEST or (unfinished and OWN_NAMES.match(relative)):
                continue
            if relative not in listed:
                raise _refusal(out, f"{relative} is not a file segslip paper wrote (not in its {MANIFEST})")
            ours = (sha256_of(path) == hashes[relative]) if relative in hashes else path.stat().st_mtime <= written
            if not ours:
                raise _refusal(out, f"{relative} changed since segslip paper wrote it (move it out to keep it)")
        dirnames[:] = [d for d in dirnames if (here / d).relative_to(out).as_posix() in FOLDERS]
    return out


def begin(out: Path, grid: str, version: str) -> None:
    """Mark ``out`` (checked by ``check_output_folder``) as the study's before it writes
    anything else: the manifest, unfinished, keeping what a previous run recorded."""
    previous = _manifest(out) or {}
    record = {"files": previous.get("files", []), "sha256": previous.get("sha256", {}), "complete": False,
              "segslip_version": version, "command": _command(out, grid)}
    write_file(out / MANIFEST, json.dumps(record, indent=1).encode())


def _command(out: Path, grid: str) -> str:
    return f"segslip paper --out {out}" + ("" if grid == "default" else f" --grid {grid}")


def write_file(path: Path, data: bytes) -> Path:
    """``data`` to ``path``, atomically, never through a link (``sweep._files.write_new``)."""
    write_new(Path(path), data)
    return Path(path)


def save_figure(save, fig, paths: list[Path]) -> list[Path]:
    """``save(fig, temporaries)`` into a fresh hidden folder beside the files, each then
    renamed into place: a rename replaces a link, it does not follow it, and a cut-short
    save leaves no half-written figure under its name."""
    paths = [Path(p) for p in paths]
    folder = paths[0].parent / f"{FIGURE_PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
    folder.mkdir()
    try:
        temporaries = save(fig, [folder / p.name for p in paths])
        for temporary, path in zip(temporaries, paths):
            os.replace(temporary, path)
    finally:
        shutil.rmtree(folder, ignore_errors=True)  # our own fresh folder
    return paths


def manifest_record(out: Path, files: list[Path], stores: list[str], grid: str, version: str) -> bytes:
    """The manifest: every file and store of the study, and each file's SHA-256."""
    relative = sorted({f.relative_to(out).as_posix() for f in files})
    listed = sorted(set(relative) | {MANIFEST} | set(stores))
    hashes = {name: sha256_of(out / name) for name in relative if (out / name).is_file()}
    return json.dumps({"files": listed, "sha256": hashes, "complete": True, "segslip_version": version,
                       "command": _command(out, grid)}, indent=1).encode()
