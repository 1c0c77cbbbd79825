"""Reading a finished store: ``open_store``, the one reader of a sweep store, which
verifies it first (``_verify.verify_store``) and refuses a store that is unfinished,
damaged or not segslip's rather than return wrong or uncomputed cells.
"""

from __future__ import annotations

from pathlib import Path

from ._files import os_errors
from ._layout import own_files
from ._ownership import BOOKKEEPING, IDENTITY, identity
from ._verify import verify_store


def open_store(path):
    """A finished store as an xarray Dataset, loaded into memory, after every chunk's
    SHA-256 is checked (``verify_store``): a store that fails is refused rather than read
    with wrong numbers. The arrays are read by ``xarray.open_zarr`` through ``OwnFiles``
    (no symbolic link followed).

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
            with xr.open_zarr(own_files(root, read_only=True), consolidated=True, chunks=None) as dataset:
                return dataset.load()
        except OSError:
            raise
        except Exception as error:  # noqa: BLE001 - an undecodable chunk, whatever the codec raises
            raise ValueError(f"the store {str(root)!r} cannot be decoded ({type(error).__name__}: {error}); see "
                             f"segslip verify {root}, and repair it by rerunning its sweep with --resume") from None
