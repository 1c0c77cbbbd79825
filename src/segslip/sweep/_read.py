"""Reading a finished store: ``open_store``, the one reader of a sweep store, which
verifies it first (``_verify.verify_store``) and refuses a store that is unfinished,
damaged or not segslip's rather than return wrong or uncomputed cells.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ._chunks import chunk_blocks
from ._files import os_errors, read_json, read_plain
from ._layout import chunk_key, decode_chunk, direct_encoders
from ._outputs import fill_value, output_table, stored_outputs
from ._ownership import BOOKKEEPING, IDENTITY, identity
from ._verify import read_spec_file, verify_store


def open_store(path):
    """A finished store as an xarray Dataset, loaded into memory, after every chunk's
    SHA-256 is checked (``verify_store``): a store that fails is refused rather than read
    with wrong numbers.

    Parameters
    ----------
    path : path-like
        The store.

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
            info = read_spec_file(root)
            encoders = direct_encoders(root, stored_outputs(info["spec"]))
            if encoders is not None:
                return _read_layout(root, info, encoders)  # this module's layout: decode it directly
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # consolidated metadata of Zarr v3 is an extension
                with xr.open_zarr(root, consolidated=None, chunks=None) as dataset:
                    return dataset.load()
        except (OSError, ValueError):
            raise
        except Exception as error:  # noqa: BLE001 - an undecodable chunk, whatever the codec raises
            raise ValueError(f"the store {str(root)!r} cannot be decoded ({type(error).__name__}: {error}); see "
                             f"segslip verify {root}, and repair it by rerunning its sweep with --resume") from None


def _read_layout(root: Path, info: dict, encoders: dict):
    """The Dataset of a store in this module's layout, decoded here (the same values and
    attributes as ``xarray.open_zarr``, without zarr's per-array machinery)."""
    import xarray as xr

    shape, chunk_shape = tuple(info["shape"]), tuple(info["chunk_shape"])
    blocks = chunk_blocks(shape, chunk_shape)
    codec = next(iter(encoders.values()))[1]

    def attributes(name: str) -> dict:
        meta = read_json(root / name / "zarr.json", "array metadata")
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
    root_meta = read_json(root / "zarr.json", "the store's root metadata")
    return xr.Dataset(variables, coords=coords, attrs=root_meta.get("attributes", {}))
