"""How a grid is cut into chunks: the unit of work, of storage and of resume."""

from __future__ import annotations

import itertools
import math
import sys
from typing import Sequence

import numpy as np

from ..model import validate as check

DEFAULT_CHUNK_SIZE = 1024
#: automatic chunks: at least this many per worker, so an interrupted sweep keeps nearly
#: all finished work and the workers stay busy to the end
CHUNKS_PER_WORKER = 8
#: ... between these sizes: below, the per-chunk write (one sync) dominates; above, a
#: chunk takes more than ~2 s on one core (about 2,000-3,500 fixed points/s)
MIN_AUTO_CHUNK = 64
MAX_AUTO_CHUNK = 4096


def auto_chunk_size(size: int, workers: int) -> int:
    """Points per chunk when none is given: ``size / (8 workers)``, clamped to [64, 4096]
    (each chunk a fraction of a second to ~2 s of one core's work).

    Parameters
    ----------
    size : int
        Grid points.
    workers : int
        Worker processes.

    Returns
    -------
    int

    Examples
    --------
    >>> auto_chunk_size(1800, 2), auto_chunk_size(10**6, 2)
    (113, 4096)
    """
    size = check.count("size", size, 0, sys.maxsize)
    workers = check.count("workers", workers, -sys.maxsize, sys.maxsize)
    wanted = math.ceil(size / (CHUNKS_PER_WORKER * max(int(workers), 1)))
    return int(min(MAX_AUTO_CHUNK, max(MIN_AUTO_CHUNK, wanted)))


def chunk_shape_for(shape: Sequence[int], chunk_size: int) -> tuple[int, ...]:
    """Chunk shape of about ``chunk_size`` points: trailing axes whole while they fit,
    then a slab of the next axis, leading axes 1.

    Parameters
    ----------
    shape : sequence of int
        Grid shape.
    chunk_size : int
        Points per chunk (>= 1).

    Returns
    -------
    tuple of int

    Examples
    --------
    >>> chunk_shape_for((10, 20), 50)
    (2, 20)
    """
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size must be an integer >= 1, got {chunk_size!r}")
    if isinstance(shape, (str, bytes)) or not isinstance(shape, Sequence | np.ndarray):
        raise ValueError(f"shape must be a sequence of axis lengths (integers >= 0), got {shape!r}")
    shape = tuple(check.count(f"shape[{k}]", n, 0, sys.maxsize) for k, n in enumerate(shape))
    chunks = [1] * len(shape)
    room = int(chunk_size)
    for k in range(len(shape) - 1, -1, -1):
        take = max(1, min(shape[k], room))
        chunks[k] = take
        if take < shape[k]:
            break
        room //= shape[k]
        if room < 1:
            break
    return tuple(chunks)


def chunk_blocks(shape: Sequence[int], chunks: Sequence[int]) -> list[tuple[tuple[int, ...], tuple[slice, ...]]]:
    """Every chunk as (block index, slices), in C order.

    Examples
    --------
    >>> chunk_blocks((3,), (2,))
    [((0,), (slice(0, 2, None),)), ((1,), (slice(2, 3, None),))]
    """
    counts = [math.ceil(n / c) for n, c in zip(shape, chunks)]
    blocks = []
    for index in itertools.product(*[range(c) for c in counts]):
        slices = tuple(slice(i * c, min((i + 1) * c, n)) for i, c, n in zip(index, chunks, shape))
        blocks.append((tuple(index), slices))
    return blocks


def block_size(slices: Sequence[slice]) -> int:
    """Number of grid points in a block."""
    return int(np.prod([s.stop - s.start for s in slices]))
