"""The alternative bench_store.py times against segslip's own layout
(``segslip.sweep._layout``): the store's arrays written and read by zarr-python (v3 API),
one array per output and per axis, each ``bytes`` + ``zstd`` with its fill value and
dimension names, and the root group's consolidated metadata. Not used by segslip: the
benchmark shows it several times slower than the hand-written layout.

zarr does the encoding, the chunk keys and the metadata; every byte it writes or reads
goes through ``OwnFiles``, a ``zarr.storage.LocalStore`` that keeps segslip's file rules:
a file is written to ``<name>.tmp`` without following a link and renamed into place
(``_files.write_new``; made durable by the chunk's one ``sync_filesystem``), the SHA-256
of the bytes written is recorded for the done-marker (no read-back), no write lands
behind a symbolic link, a read refuses a link, and nothing is ever deleted through zarr.
"""

from __future__ import annotations

import asyncio
import hashlib
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from segslip.sweep._files import links_on_the_way, read_plain, write_new
from segslip.sweep._outputs import coordinates, dataset_attributes, fill_value, outputs_for

if TYPE_CHECKING:
    from segslip.sweep import SweepSpec

#: zstd level and checksum flag of every array (zarr's defaults; the store's own
#: SHA-256 per chunk is the integrity check)
ZSTD_LEVEL = 0
ZSTD_CHECKSUM = False
#: every chunk is written, even one of fill values only: the done-marker hashes a file
#: for each output, and zarr never deletes a chunk file on segslip's behalf
_ARRAY_CONFIG = {"write_empty_chunks": True}


def chunk_key(index: Sequence[int]) -> Path:
    """A chunk's file below its array folder: ``c/i/j`` (``c`` for a 0-d array), the
    default chunk-key encoding of Zarr v3 with ``/``."""
    return Path("c", *[str(int(i)) for i in index])


def _local_store_class():
    from zarr.storage import LocalStore

    class OwnFiles(LocalStore):
        """``LocalStore`` with segslip's file rules (see the module docstring);
        ``written``: store key -> SHA-256 of the bytes last written there."""

        def __init__(self, root, *, read_only: bool = False) -> None:
            super().__init__(root, read_only=read_only)
            self.written: dict[str, str] = {}

        def _write(self, key: str, data: bytes) -> None:
            relative = Path(key)
            link = links_on_the_way(Path(self.root), relative)
            if link is not None:
                raise ValueError(f"{str(link)!r} is a symbolic link inside the store: segslip never writes "
                                 "through one; remove it and continue with --resume")
            path = Path(self.root) / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            write_new(path, data, durable=False)
            self.written[key] = hashlib.sha256(data).hexdigest()

        async def set(self, key: str, value) -> None:
            if self.read_only:
                raise ValueError(f"the store {str(self.root)!r} is open for reading only")
            await asyncio.to_thread(self._write, key, value.to_bytes())

        async def set_if_not_exists(self, key: str, value) -> None:
            if not (Path(self.root) / key).exists():
                await self.set(key, value)

        async def get(self, key: str, prototype=None, byte_range=None):
            if byte_range is not None:
                raise ValueError("segslip's store reads whole chunks only")
            if prototype is None:
                from zarr.core.buffer import default_buffer_prototype

                prototype = default_buffer_prototype()
            try:
                data = await asyncio.to_thread(read_plain, Path(self.root) / key)
            except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
                return None
            return prototype.buffer.from_bytes(data)

        async def delete(self, key: str) -> None:
            raise ValueError(f"segslip removes the files of its store itself, never through zarr ({key!r})")

        async def delete_dir(self, prefix: str) -> None:
            raise ValueError(f"segslip removes the files of its store itself, never through zarr ({prefix!r})")

    return OwnFiles


_OWN_FILES = None


def own_files(root: Path, *, read_only: bool = False):
    """The ``OwnFiles`` store (zarr's ``LocalStore`` with segslip's file rules) at ``root``."""
    global _OWN_FILES
    if _OWN_FILES is None:
        _OWN_FILES = _local_store_class()
    return _OWN_FILES(root, read_only=read_only)


def _create_array(group, name: str, shape, chunks, dtype: str, dims, attributes: dict):
    from zarr.codecs import ZstdCodec

    return group.create_array(name, shape=tuple(int(n) for n in shape), chunks=tuple(int(c) for c in chunks),
                              dtype=dtype, fill_value=fill_value(dtype),
                              compressors=ZstdCodec(level=ZSTD_LEVEL, checksum=ZSTD_CHECKSUM),
                              dimension_names=tuple(dims), attributes=attributes, config=_ARRAY_CONFIG)


def write_layout(folder: Path, spec: SweepSpec, chunk_shape: Sequence[int], bookkeeping: str) -> None:
    """Every array's metadata, the coordinate values, the (empty) bookkeeping group and
    the root group with its consolidated metadata (metadata never changes after
    creation); not yet durable."""
    import zarr
    from zarr.errors import ZarrUserWarning

    store = own_files(folder)
    root = zarr.create_group(store, zarr_format=3, attributes=dataset_attributes(spec))
    dims = spec.axis_names
    for name, (dtype, long_name, units) in outputs_for(spec).items():
        _create_array(root, name, spec.shape, chunk_shape, dtype, dims, {"long_name": long_name, "units": units})
    for name, (dim, values, attributes) in coordinates(spec).items():
        _create_array(root, name, values.shape, values.shape, "float64", (dim,), attributes)[...] = values
    root.create_group(bookkeeping)
    with warnings.catch_warnings():
        # consolidated metadata is not (yet) in the Zarr v3 spec; zarr-python, xarray and
        # the other main readers use it, and an open without it falls back with a warning
        warnings.simplefilter("ignore", ZarrUserWarning)
        zarr.consolidate_metadata(store)


def open_arrays(folder: Path, names: Sequence[str], *, read_only: bool):
    """The store at ``folder`` and its arrays ``names`` (zarr ``Array``s over the
    ``OwnFiles`` store, through the consolidated metadata: no per-array metadata read)."""
    import zarr

    store = own_files(folder, read_only=read_only)
    group = zarr.open_group(store, mode="r" if read_only else "r+", zarr_format=3, use_consolidated=True)
    arrays = {}
    for name in names:
        array = group[name]
        if not isinstance(array, zarr.Array):
            raise ValueError(f"{name!r} in the store {str(folder)!r} is not an array")
        arrays[name] = array.with_config(_ARRAY_CONFIG)
    return store, arrays


def read_whole(array, shape: Sequence[int], dtype: str) -> np.ndarray:
    """A whole array's values as ``dtype`` (the fill value where nothing was written)."""
    values = np.asarray(array[...])
    if values.shape != tuple(shape):
        raise ValueError(f"an array of the store has shape {values.shape}, not the spec's {tuple(shape)}")
    return values.astype(dtype, copy=False)
