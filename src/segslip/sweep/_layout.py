"""The store's Zarr v3 layout, written and read here without the zarr library: the
metadata of every array (``zarr.json``, as xarray writes it: dimension names, the
``_FillValue`` attribute of float arrays, ``bytes`` + ``zstd`` codecs), consolidated
metadata in the root, and chunk encoding (padded to the full chunk shape, little-endian
bytes, zstd). Any Zarr v3 reader (``xarray.open_zarr``, ``zarr.open_group``) reads it.

Written here rather than through zarr-python: zarr's per-call machinery (an event-loop
round trip and thread hand-offs for every array write and read) costs several times what
the rest of a store costs a sweep, far over the 10 % of a sweep the store may take;
``benchmarks/bench_store.py`` times both routes on the same chunks, and checks that they
write the same chunk bytes. Writing directly keeps store creation and each chunk write
to one pass of plain file writes.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ._files import read_json, write_new
from ._outputs import coordinates, dataset_attributes, fill_value, output_table, outputs_for

if TYPE_CHECKING:
    from ._spec import SweepSpec

#: zstd level and checksum flag of every array (zarr's defaults; the store's own
#: SHA-256 per chunk is the integrity check)
ZSTD_LEVEL = 0
ZSTD_CHECKSUM = False


def _codec():
    from numcodecs import Zstd

    return Zstd(level=ZSTD_LEVEL, checksum=ZSTD_CHECKSUM)


def array_metadata(shape: Sequence[int], chunks: Sequence[int], dtype: str, dims: Sequence[str],
                   attributes: dict) -> dict:
    """The ``zarr.json`` of one array (Zarr v3 core spec; the form xarray writes)."""
    fill = fill_value(dtype)
    attributes = dict(attributes)
    if dtype.startswith("float"):
        fill_json = "NaN" if np.isnan(fill) else float(fill)
        attributes["_FillValue"] = base64.standard_b64encode(np.float64(fill).tobytes()).decode()
    else:
        fill_json = bool(fill) if dtype == "bool" else int(fill)
    serializer = {"name": "bytes"} if dtype == "bool" else {"name": "bytes", "configuration": {"endian": "little"}}
    return {"shape": [int(n) for n in shape], "data_type": dtype,
            "chunk_grid": {"name": "regular", "configuration": {"chunk_shape": [int(c) for c in chunks]}},
            "chunk_key_encoding": {"name": "default", "configuration": {"separator": "/"}},
            "fill_value": fill_json,
            "codecs": [serializer, {"name": "zstd", "configuration": {"level": ZSTD_LEVEL,
                                                                       "checksum": ZSTD_CHECKSUM}}],
            "attributes": attributes, "dimension_names": list(dims), "zarr_format": 3, "node_type": "array",
            "storage_transformers": []}


def chunk_key(index: Sequence[int]) -> Path:
    """A chunk's file below its array folder: ``c/i/j`` (``c`` for a 0-d array)."""
    return Path("c", *[str(int(i)) for i in index])


def encode_chunk(values: np.ndarray, chunk_shape: Sequence[int], dtype: str, codec=None) -> bytes:
    """One chunk's bytes: padded to ``chunk_shape`` with the fill value (an edge chunk is
    stored at full size), little-endian, zstd-compressed."""
    block = np.asarray(values, dtype=dtype)
    if block.shape != tuple(chunk_shape):
        padded = np.full(tuple(chunk_shape), fill_value(dtype), dtype=dtype)
        padded[tuple(slice(0, n) for n in block.shape)] = block
        block = padded
    little = np.ascontiguousarray(block, dtype=np.dtype(dtype).newbyteorder("<"))
    return bytes((codec or _codec()).encode(little.tobytes()))


def decode_chunk(payload: bytes, chunk_shape: Sequence[int], dtype: str, codec=None) -> np.ndarray:
    """The array of one chunk file (the inverse of ``encode_chunk``, full chunk shape)."""
    raw = (codec or _codec()).decode(payload)
    return np.frombuffer(raw, dtype=np.dtype(dtype).newbyteorder("<")).reshape(tuple(chunk_shape)).astype(dtype)


def write_layout(folder: Path, spec: SweepSpec, chunk_shape: Sequence[int], group_json: dict) -> None:
    """Every array's metadata, the coordinate values and the root group with its
    consolidated metadata (metadata never changes after creation); not yet durable."""
    dims = spec.axis_names
    nodes: dict[str, dict] = {}
    for name, (dtype, long_name, units) in outputs_for(spec).items():
        nodes[name] = array_metadata(spec.shape, chunk_shape, dtype, dims, {"long_name": long_name, "units": units})
    codec = _codec()
    for name, (dim, values, attributes) in coordinates(spec).items():
        nodes[name] = array_metadata(values.shape, values.shape, "float64", (dim,), attributes)
        (folder / name / "c").mkdir(parents=True)
        write_new(folder / name / chunk_key((0,)), encode_chunk(values, values.shape, "float64", codec),
                  durable=False)
    for name, meta in nodes.items():
        (folder / name).mkdir(exist_ok=True)
        write_new(folder / name / "zarr.json", json.dumps(meta, indent=2).encode(), durable=False)
    nodes["_segslip"] = {**group_json, "consolidated_metadata": {"kind": "inline", "must_understand": False,
                                                                 "metadata": {}}}
    root = {"attributes": dataset_attributes(spec), "zarr_format": 3,
            "consolidated_metadata": {"kind": "inline", "must_understand": False,
                                      "metadata": dict(sorted(nodes.items()))},
            "node_type": "group"}
    write_new(folder / "zarr.json", json.dumps(root, indent=2).encode(), durable=False)


def direct_encoders(path: Path, names: Sequence[str]) -> dict | None:
    """name -> (little-endian dtype, zstd codec) of the arrays ``names`` of the store at
    ``path``, read from each one's zarr.json, when every one has this module's codec chain
    (little-endian bytes + zstd) and its output's dtype; else None (such a store is
    refused rather than written or decoded with the wrong codec)."""
    from numcodecs import Zstd

    table = {}
    for name in names:
        try:
            meta = read_json(path / name / "zarr.json", "array metadata")
            dtype = output_table(name)[0]
        except (ValueError, OSError):
            return None
        codecs = meta.get("codecs", [])
        if len(codecs) != 2 or codecs[0].get("name") != "bytes" or codecs[1].get("name") != "zstd":
            return None
        endian = codecs[0].get("configuration", {}).get("endian", "little")
        config = codecs[1].get("configuration", {})
        if endian != "little" or meta.get("data_type") != dtype:
            return None
        table[name] = (np.dtype(dtype).newbyteorder("<"),
                       Zstd(level=int(config.get("level", 0)), checksum=bool(config.get("checksum", False))))
    return table
