"""The result store of a sweep: an xarray Dataset in a Zarr store that never loses work.

Layout (a normal Zarr v3 group, readable by ``xarray.open_zarr(path)``): one variable
per output (``segslip.sweep.OUTPUTS``), coordinates = the sweep axes, attributes = the
full spec, every option, the package version and the status-code table. Each zarr chunk
is one unit of work. Bookkeeping lives in the sub-group ``_segslip`` (a zarr group so
readers ignore it):

* ``_segslip/spec.json``: the canonical spec and its SHA-256, written (atomically)
  only after the empty store's metadata is durable; a store without it was never fully
  created and is recreated.
* ``_segslip/done/<chunk>``: a chunk's completion marker, written by atomic rename only
  after every file of that chunk has been fsync'ed. A chunk without a marker is
  recomputed on ``--resume``, so a half-written chunk is never taken as done, whatever
  moment a kill -9 or a power cut hits.
* ``_segslip/complete``: written after the performance index (computed from the stored
  e* and omega of the whole grid) is durable.
"""

from __future__ import annotations

import json
import os
import shutil
import warnings
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

BOOKKEEPING = "_segslip"
_GROUP_JSON = {"zarr_format": 3, "node_type": "group", "attributes": {}}


def _fsync_path(path: Path) -> None:
    flags = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) if path.is_dir() else os.O_RDONLY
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


def _atomic_write(path: Path, text: str) -> None:
    """Write, fsync, rename into place, fsync the directory: the file exists whole or not at all."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as handle:
        handle.write(text)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)
    _fsync_path(path.parent)


def chunk_name(index: Sequence[int]) -> str:
    return "c" + "".join(f".{int(i)}" for i in index) if len(index) else "c"


class SweepStore:
    """A sweep's Zarr store on local disk (see the module docstring)."""

    def __init__(self, path, spec, chunk_shape: tuple[int, ...]) -> None:
        self.path = Path(path)
        self.spec = spec
        self.chunk_shape = tuple(int(c) for c in chunk_shape)

    # ---- creation and opening ----
    @classmethod
    def create(cls, path, spec, chunk_shape: Sequence[int], *, overwrite: bool = False) -> "SweepStore":
        """An empty store (metadata and coordinates only). An existing path is refused
        unless ``overwrite`` (then it must itself be a segslip store or empty)."""
        import dask.array as da
        import xarray as xr

        from ._sweep import INT_FILL, OUTPUTS, coordinates, dataset_attributes

        path = Path(path)
        if path.exists():
            is_store = (path / BOOKKEEPING).exists() or (path / "zarr.json").exists()
            if not overwrite:
                raise ValueError(f"the store {str(path)!r} already exists: continue it with --resume, or "
                                 "replace it with --overwrite")
            if path.is_dir() and (is_store or not any(path.iterdir())):
                shutil.rmtree(path)
            else:
                raise ValueError(f"{str(path)!r} exists and is not a segslip store: refusing to overwrite it")
        chunk_shape = tuple(int(c) for c in chunk_shape)
        shape = spec.shape
        dims = spec.axis_names
        variables = {}
        encoding = {}
        for name, (dtype, long_name, units) in OUTPUTS.items():
            fill = INT_FILL if "int" in dtype else (False if dtype == "bool" else np.nan)
            variables[name] = (dims, da.full(shape, fill, dtype=dtype, chunks=chunk_shape or -1),
                               {"long_name": long_name, "units": units})
            encoding[name] = {"chunks": chunk_shape, "fill_value": fill}
        dataset = xr.Dataset(variables, coords=coordinates(spec), attrs=dataset_attributes(spec))
        dataset.to_zarr(path, mode="w", compute=False, consolidated=False, encoding=encoding, zarr_format=3)
        bookkeeping = path / BOOKKEEPING
        (bookkeeping / "done").mkdir(parents=True, exist_ok=True)
        (bookkeeping / "zarr.json").write_text(json.dumps(_GROUP_JSON))
        for item in path.rglob("zarr.json"):
            _fsync_path(item)
        _fsync_path(path)
        _atomic_write(bookkeeping / "spec.json", json.dumps({"spec": json.loads(spec.canonical_json()),
                                                             "spec_hash": spec.spec_hash(),
                                                             "chunk_shape": list(chunk_shape)}, indent=1))
        return cls(path, spec, chunk_shape)

    @classmethod
    def open_for_resume(cls, path, spec, chunk_shape: Sequence[int]) -> "SweepStore":
        """The store at ``path`` if it was made from the same spec (compared by the hash
        of the canonical spec); a store that was never fully created is recreated."""
        path = Path(path)
        info_path = path / BOOKKEEPING / "spec.json"
        if not path.exists() or not info_path.exists():
            if path.exists() and not ((path / "zarr.json").exists() or (path / BOOKKEEPING).exists()) \
                    and any(path.iterdir()):
                raise ValueError(f"{str(path)!r} exists and is not a segslip store: refusing to resume into it")
            return cls.create(path, spec, chunk_shape, overwrite=True)
        info = json.loads(info_path.read_text())
        if info.get("spec_hash") != spec.spec_hash():
            stored = info.get("spec", {})
            differences = _differences(stored, json.loads(spec.canonical_json()))
            raise ValueError(f"the store {str(path)!r} was made from a different spec (hash "
                             f"{str(info.get('spec_hash'))[:12]} vs {spec.spec_hash()[:12]}; differs in "
                             f"{differences}): refusing to resume; use another --out or --overwrite")
        return cls(path, spec, tuple(info["chunk_shape"]))

    # ---- chunks ----
    def done_chunks(self) -> set[tuple[int, ...]]:
        done = set()
        for marker in (self.path / BOOKKEEPING / "done").iterdir():
            if marker.name.endswith(".tmp") or not marker.name.startswith("c"):
                continue
            parts = marker.name.split(".")[1:]
            done.add(tuple(int(p) for p in parts))
        return done

    def _chunk_files(self, index: Sequence[int]) -> list[Path]:
        from ._sweep import OUTPUTS

        key = "/".join(str(int(i)) for i in index) if len(index) else "0"
        return [self.path / name / "c" / key for name in OUTPUTS]

    def write_chunk(self, index: Sequence[int], slices: Sequence[slice], data: dict) -> None:
        """Write one chunk's arrays, make them durable, then mark the chunk done."""
        import zarr

        group = zarr.open_group(self.path, mode="r+", zarr_format=3)
        for name, values in data.items():
            group[name][tuple(slices)] = values
        for item in self._chunk_files(index):
            if item.exists():
                _fsync_path(item)
                _fsync_path(item.parent)
        _atomic_write(self.path / BOOKKEEPING / "done" / chunk_name(index), "done\n")

    def is_complete(self) -> bool:
        return (self.path / BOOKKEEPING / "complete").exists()

    def finalize(self, index_function: Callable):
        """After every chunk: the performance index over the whole grid, written and
        made durable, then the ``complete`` marker. Returns the opened Dataset."""
        import zarr

        from ._sweep import chunk_blocks

        missing = [i for i, _ in chunk_blocks(self.spec.shape, self.chunk_shape) if i not in self.done_chunks()]
        if missing:
            raise RuntimeError(f"{len(missing)} chunks of {str(self.path)!r} are not done")
        if not self.is_complete():
            group = zarr.open_group(self.path, mode="r+", zarr_format=3)
            values = index_function({name: group[name][...] for name in ("cost_of_locomotion", "mobility")})
            group["performance_index"][...] = values
            for item in (self.path / "performance_index").rglob("*"):
                if item.is_file():
                    _fsync_path(item)
            # consolidated metadata: plain xarray.open_zarr(path) opens it without a warning
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                zarr.consolidate_metadata(self.path, zarr_format=3)
            _fsync_path(self.path / "zarr.json")
            _atomic_write(self.path / BOOKKEEPING / "complete", "complete\n")
        return open_store(self.path)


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


def open_store(path):
    """The finished store as an xarray Dataset (loaded into memory)."""
    import xarray as xr

    path = Path(path)
    if not (path / "zarr.json").exists():
        raise ValueError(f"{str(path)!r} is not a segslip sweep store")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # consolidated metadata of Zarr v3 is an extension
        with xr.open_zarr(path, consolidated=None, chunks=None) as dataset:
            return dataset.load()
