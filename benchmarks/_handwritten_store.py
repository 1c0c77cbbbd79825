"""The reference for bench_store.py: the hand-written Zarr v3 layout segslip wrote before
its store moved to zarr-python (metadata in xarray's form, chunks encoded here: padded to
the full chunk shape, little-endian bytes, zstd level 0; read back by decoding each chunk
file). Kept here only to be timed against the zarr path; nothing in src uses it.
"""

from __future__ import annotations

import base64
import hashlib
import json
from pathlib import Path
from typing import Sequence

import numpy as np
from numcodecs import Zstd

from segslip.sweep import read_plain, write_new
from segslip.sweep._chunks import chunk_blocks
from segslip.sweep._layout import chunk_key
from segslip.sweep._outputs import coordinates, dataset_attributes, fill_value, outputs_for

CODEC = Zstd(level=0, checksum=False)


def array_metadata(shape: Sequence[int], chunks: Sequence[int], dtype: str, dims: Sequence[str],
                   attributes: dict) -> dict:
    """The ``zarr.json`` of one array, in the form xarray writes it."""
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
            "codecs": [serializer, {"name": "zstd", "configuration": {"level": 0, "checksum": False}}],
            "attributes": attributes, "dimension_names": list(dims), "zarr_format": 3, "node_type": "array",
            "storage_transformers": []}


def encode_chunk(values: np.ndarray, chunk_shape: Sequence[int], dtype: str) -> bytes:
    block = np.asarray(values, dtype=dtype)
    if block.shape != tuple(chunk_shape):
        padded = np.full(tuple(chunk_shape), fill_value(dtype), dtype=dtype)
        padded[tuple(slice(0, n) for n in block.shape)] = block
        block = padded
    little = np.ascontiguousarray(block, dtype=np.dtype(dtype).newbyteorder("<"))
    return bytes(CODEC.encode(little.tobytes()))


def decode_chunk(payload: bytes, chunk_shape: Sequence[int], dtype: str) -> np.ndarray:
    raw = CODEC.decode(payload)
    return np.frombuffer(raw, dtype=np.dtype(dtype).newbyteorder("<")).reshape(tuple(chunk_shape)).astype(dtype)


def write_layout(folder: Path, spec, chunk_shape: Sequence[int], bookkeeping: str) -> None:
    """Every array's metadata, the coordinates and the consolidated root (not durable)."""
    group_json = {"zarr_format": 3, "node_type": "group", "attributes": {}}
    dims = spec.axis_names
    nodes: dict[str, dict] = {}
    for name, (dtype, long_name, units) in outputs_for(spec).items():
        nodes[name] = array_metadata(spec.shape, chunk_shape, dtype, dims, {"long_name": long_name, "units": units})
    for name, (dim, values, attributes) in coordinates(spec).items():
        nodes[name] = array_metadata(values.shape, values.shape, "float64", (dim,), attributes)
        (folder / name / "c").mkdir(parents=True)
        write_new(folder / name / chunk_key((0,)), encode_chunk(values, values.shape, "float64"), durable=False)
    for name, meta in nodes.items():
        (folder / name).mkdir(exist_ok=True)
        write_new(folder / name / "zarr.json", json.dumps(meta, indent=2).encode(), durable=False)
    (folder / bookkeeping).mkdir(exist_ok=True)
    write_new(folder / bookkeeping / "zarr.json", json.dumps(group_json).encode(), durable=False)
    nodes[bookkeeping] = {**group_json, "consolidated_metadata": {"kind": "inline", "must_understand": False,
                                                                  "metadata": {}}}
    root = {"attributes": dataset_attributes(spec), "zarr_format": 3,
            "consolidated_metadata": {"kind": "inline", "must_understand": False,
                                      "metadata": dict(sorted(nodes.items()))},
            "node_type": "group"}
    write_new(folder / "zarr.json", json.dumps(root, indent=2).encode(), durable=False)


def write_chunk(folder: Path, name: str, index, values, chunk_shape, dtype: str) -> str:
    """One chunk file written atomically; its SHA-256."""
    payload = encode_chunk(values, chunk_shape, dtype)
    chunk_file = folder / name / chunk_key(index)
    chunk_file.parent.mkdir(parents=True, exist_ok=True)
    write_new(chunk_file, payload, durable=False)
    return hashlib.sha256(payload).hexdigest()


def read_dataset(folder: Path, spec, chunk_shape):
    """The Dataset, each chunk decoded here (what open_store did for this layout)."""
    import xarray as xr

    shape = tuple(spec.shape)
    blocks = chunk_blocks(shape, tuple(chunk_shape))

    def attributes(name: str) -> dict:
        meta = json.loads(read_plain(folder / name / "zarr.json"))
        return {k: v for k, v in meta.get("attributes", {}).items() if k != "_FillValue"}

    variables = {}
    for name, (dtype, _, _) in outputs_for(spec).items():
        values = np.full(shape, fill_value(dtype), dtype=dtype)
        for index, slices in blocks:
            chunk = decode_chunk(read_plain(folder / name / chunk_key(index)), chunk_shape, dtype)
            values[slices] = chunk[tuple(slice(0, s.stop - s.start) for s in slices)]
        variables[name] = (tuple(spec.axis_names), values, attributes(name))
    coords = {}
    for axis, n in zip(spec.axis_names, shape):
        values = decode_chunk(read_plain(folder / axis / chunk_key((0,))), (n,), "float64")
        coords[axis] = (axis, values, attributes(axis))
    root = json.loads(read_plain(folder / "zarr.json"))
    return xr.Dataset(variables, coords=coords, attrs=root.get("attributes", {}))
