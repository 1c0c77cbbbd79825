"""Running a sweep: its chunks on this process, a local process pool or a Dask cluster,
written to the store as each finishes, with a progress bar.

The process pool is one helper (``process_pool``) for every caller (``run_sweep``,
``segslip paper`` and ``segslip explore``): one numba thread per worker, and workers that
die with their parent, hold none of its locks and leave the termination signals to it
(``segslip._process``), so an interrupt prints one line from the parent, no worker
tracebacks, and leaves no process behind.
"""

from __future__ import annotations

import contextlib
import functools
import multiprocessing
import os
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any, Iterator

import numpy as np

from ._chunks import auto_chunk_size, block_size, chunk_blocks, chunk_shape_for
from ._evaluate import compute_block, index_of, ranked_cost
from ._outputs import fill_value, make_dataset, outputs_for, status_counts
from .._process import end_workers, start_workers, watch_parent
from ._spec import SweepSpec
from ._read import open_store
from ._store import SweepStore


def limit_threads() -> None:
    """One numba thread per worker process, so N workers use N cores (the chunks run the
    serial kernel anyway; this also caps any parallel numba code)."""
    os.environ["OMP_NUM_THREADS"] = "1"
    try:
        import numba

        numba.set_num_threads(1)
    except Exception:  # pragma: no cover - threading layer not initialisable
        pass


def worker_init(parent: int) -> None:
    """Initialiser of every segslip worker process: it dies with ``parent``, drops the
    parent's store locks, leaves Ctrl-C and the termination signals to the parent (no
    worker tracebacks; the parent ends its workers) and uses one numba thread."""
    watch_parent(parent)
    limit_threads()


def worker_context(method: str | None = None):
    """(multiprocessing context, initialiser, initargs) of a segslip worker pool: fork
    where the platform has it (the workers inherit the loaded kernels), else spawn."""
    if method is None:
        method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    return multiprocessing.get_context(method), worker_init, (os.getpid(),)


def stop_pool(pool, wait_for_running: bool) -> None:
    """Shut a process pool down. Unless ``wait_for_running`` (a clean end), its workers
    are killed first: a chunk they were computing is not marked done, so nothing is lost,
    and the command ends now rather than when the slowest chunk would have."""
    if not wait_for_running:
        end_workers(list((getattr(pool, "_processes", None) or {}).values()))
    with contextlib.suppress(Exception):
        pool.shutdown(wait=True, cancel_futures=True)


def local_workers(workers: int | None) -> int:
    """The number of local worker processes: ``workers``, or all cores when None.

    Examples
    --------
    >>> local_workers(2)
    2
    """
    if workers is None:
        return max(1, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return int(workers)


@contextlib.contextmanager
def process_pool(workers: int | None) -> Iterator[Any]:
    """A process pool for sweeps, or None for one worker (run in this process).

    Workers use one numba thread each, ignore the termination signals and die with this
    process; on leaving the block by an exception or a signal, queued work is cancelled
    and the workers are killed (a chunk is marked done only once written, so nothing
    finished is lost).

    Parameters
    ----------
    workers : int or None
        Worker processes (None: all cores).

    Yields
    ------
    concurrent.futures.ProcessPoolExecutor or None
        Pass it to ``run_sweep(..., executor=pool)``.

    Examples
    --------
    >>> with process_pool(1) as pool:
    ...     pool is None
    True
    """
    count = local_workers(workers)
    if count <= 1:
        yield None
        return
    context, initializer, initargs = worker_context()
    pool = ProcessPoolExecutor(count, mp_context=context, initializer=initializer, initargs=initargs)
    clean = False
    try:
        start_workers(pool)
        yield pool
        clean = True
    finally:
        stop_pool(pool, wait_for_running=clean)


def _work(args):
    spec, block_index, slices = args
    return block_index, slices, compute_block(spec, slices)


class WorkerLost(RuntimeError):
    """A worker process of the pool died (killed from outside, e.g. by the out-of-memory
    killer): the chunks finished before it are kept."""


def _iter_pool(tasks, pool) -> Iterator:
    """Results as they finish; those finished together in submission order, so that an
    interrupted run keeps every chunk that finished before the failing one."""
    futures = [pool.submit(_work, t) for t in tasks]
    order = {id(f): k for k, f in enumerate(futures)}
    pending = set(futures)
    try:
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in sorted(finished, key=lambda f: order[id(f)]):
                try:
                    result = future.result()
                except BrokenProcessPool:
                    raise WorkerLost("a worker process died (killed from outside: the out-of-memory killer, or a "
                                     "signal to the worker alone)") from None
                yield result
    finally:
        for future in futures:
            future.cancel()


def _iter_dask(tasks, client, show_progress: bool) -> Iterator:
    from distributed import as_completed

    if show_progress:
        link = getattr(client, "dashboard_link", None)
        if link:
            print(f"segslip: Dask dashboard at {link}", file=sys.stderr)
    futures = client.map(_work, tasks, pure=False)
    for future in as_completed(futures):
        yield future.result()


class _Progress:
    """A rich progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, total: int, label: str, enabled: bool | None) -> None:
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self._bar = None
        if self.enabled:
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                                       TimeRemainingColumn)
            from rich.text import Text

            class _Rate(TextColumn):
                def render(self, task):  # points per second
                    speed = task.finished_speed or task.speed
                    return Text(f"{speed:,.0f} pt/s" if speed else "- pt/s")

            self._bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                                 _Rate(""), TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=Console(stderr=True), transient=False)
            self._bar.start()
            self._task = self._bar.add_task(label, total=total)

    def advance(self, n: int) -> None:
        if self._bar is not None:
            self._bar.advance(self._task, n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()


@dataclass
class SweepRun:
    """What a run did.

    Parameters
    ----------
    dataset : xarray.Dataset
        The results.
    counts : dict
        Points by status name.
    chunks_computed, chunks_skipped : int
        Chunks computed now, and those already done in a resumed store.
    points_computed : int
        Grid points computed now.
    seconds : float
        Wall time.
    backend : str
        ``in-process``, ``local xN``, ``executor`` or ``dask``.
    repaired : list of str
        Chunks of a resumed store that failed verification and were recomputed.
    """

    dataset: Any  # the Dataset, or a function that loads it (a store's, read on first use)
    counts: dict
    chunks_computed: int
    chunks_skipped: int
    points_computed: int
    seconds: float
    backend: str
    repaired: list = field(default_factory=list)

    def __getattribute__(self, name: str):
        value = object.__getattribute__(self, name)
        if name == "dataset" and callable(value):  # a store's dataset: load it once, when first asked
            value = value()
            object.__setattr__(self, "dataset", value)
        return value

    def summary(self) -> str:
        """One line: points, rate, backend, chunks, repairs and statuses."""
        counts = ", ".join(f"{n} {name}" for name, n in self.counts.items())
        rate = self.points_computed / self.seconds if self.seconds > 0 else float("nan")
        repaired = ""
        if self.repaired:
            shown = "; ".join(self.repaired[:3]) + ("; ..." if len(self.repaired) > 3 else "")
            repaired = f"; {len(self.repaired)} damaged chunks recomputed ({shown})"
        return (f"{self.points_computed} points computed in {self.seconds:.2f} s ({rate:,.0f} points/s, "
                f"{self.backend}; {self.chunks_computed} chunks computed, {self.chunks_skipped} already done"
                f"{repaired}); status: {counts}")


def _open_target(out, spec: SweepSpec, chunk_size: int, resume: bool, overwrite: bool) -> SweepStore:
    if resume and overwrite:
        raise ValueError("give either --resume or --overwrite, not both")
    chunks = chunk_shape_for(spec.shape, chunk_size)
    if resume:
        return SweepStore.open_for_resume(out, spec, chunks)
    return SweepStore.create(out, spec, chunks, overwrite=overwrite)


def _backend(client, executor, workers: int, tasks: list) -> str:
    if client is not None:
        return "dask"
    if executor is not None:
        return "executor"
    count = min(workers, max(len(tasks), 1))
    return "in-process" if count <= 1 else f"local x{count}"


def _results(tasks, client, executor, workers: int, show_progress: bool) -> Iterator:
    """(block index, slices, outputs) of every task, as they finish."""
    if client is not None:
        yield from _iter_dask(tasks, client, show_progress)
    elif executor is not None:
        yield from _iter_pool(tasks, executor)
    elif workers <= 1 or len(tasks) <= 1:
        for task in tasks:
            yield _work(task)
    else:
        with process_pool(min(workers, len(tasks))) as pool:
            yield from _iter_pool(tasks, pool)


def run_sweep(spec: SweepSpec, out=None, *, workers: int | None = None, chunk_size: int | None = None,
              resume: bool = False, overwrite: bool = False, client=None, progress: bool | None = None,
              executor=None) -> SweepRun:
    """Run a sweep (docs/model.md "Return map and fixed points" at every grid point, then
    the performance index, eq. 19, over the whole grid).

    Parameters
    ----------
    spec : SweepSpec
    out : path-like, optional
        A Zarr store (``SweepStore``: each chunk written and marked done as it finishes)
        or None (in memory).
    workers : int, optional
        Local worker processes (default: all cores; 1 runs in this process).
    chunk_size : int, optional
        Points per chunk (the unit of work and of resume); default ``auto_chunk_size``
        (at least 8 chunks per worker, at most 4,096 points). A resumed store keeps its
        own chunks.
    resume : bool
        Compute only the chunks of ``out`` that are not done (or fail verification).
    overwrite : bool
        Replace an existing segslip store at ``out``.
    client : distributed.Client, optional
        Run the chunks on a Dask cluster.
    progress : bool, optional
        A live bar (None: only when stderr is a terminal).
    executor : concurrent.futures.Executor, optional
        An existing pool (``process_pool``) to run the chunks on.

    Returns
    -------
    SweepRun
        ``dataset`` is the xarray Dataset.

    Raises
    ------
    ValueError
        Bad input, a refused store or a file-system error, in one line.

    Examples
    --------
    >>> spec = SweepSpec.create("straight", axes={"stiffness": [20.0]})
    >>> run_sweep(spec, workers=1, progress=False).counts
    {'ok': 1}
    """
    if not isinstance(spec, SweepSpec):
        raise ValueError(f"spec must be a segslip.sweep.SweepSpec, got {spec!r}")
    if client is not None and not callable(getattr(client, "map", None)):
        raise ValueError(f"client must be a distributed.Client or None, got {client!r}")
    if executor is not None and not callable(getattr(executor, "submit", None)):
        raise ValueError(f"executor must be a concurrent.futures.Executor or None, got {executor!r}")
    workers = local_workers(workers)
    if chunk_size is None:  # a pool's own size when given one; else the local workers
        chunk_size = auto_chunk_size(spec.size, getattr(executor, "_max_workers", workers))
    start = time.perf_counter()
    store = _open_target(out, spec, chunk_size, resume, overwrite) if out is not None else None
    try:
        run = _run(spec, store, workers, chunk_size, client, executor, progress)
    except BaseException:
        if store is not None:
            store.discard()
        raise
    finally:
        if store is not None:
            store.close()
    run.seconds = time.perf_counter() - start
    return run


def _run(spec: SweepSpec, store, workers: int, chunk_size: int, client, executor, progress) -> SweepRun:
    chunks = store.chunk_shape if store is not None else chunk_shape_for(spec.shape, chunk_size)
    blocks = chunk_blocks(spec.shape, chunks)
    done = store.done_chunks() if store is not None else set()
    tasks = [(spec, index, slices) for index, slices in blocks if index not in done]
    arrays = None
    if store is None:
        arrays = {name: np.full(spec.shape, fill_value(d), dtype=d) for name, (d, _, _) in outputs_for(spec).items()}
    n_points = sum(block_size(t[2]) for t in tasks)
    bar = _Progress(n_points, "sweep", progress)
    try:
        for block_index, slices, data in _results(tasks, client, executor, workers, bar.enabled):
            if store is not None:
                store.write_chunk(block_index, slices, data)
            else:
                for name, values in data.items():
                    arrays[name][slices] = values
            bar.advance(block_size(slices))
    finally:
        bar.close()
    if store is not None:
        status = store.finalize(lambda ds: index_of(spec, ranked_cost(spec, ds), ds["mobility"], ds))
        dataset = functools.partial(open_store, store.path)  # read on first use, when the lock may be gone: verified then
    else:
        arrays["performance_index"] = index_of(spec, ranked_cost(spec, arrays), arrays["mobility"], arrays)
        dataset = make_dataset(spec, arrays)
        status = arrays["status"]
    return SweepRun(dataset, status_counts(status), len(tasks), len(blocks) - len(tasks),
                    n_points, 0.0, _backend(client, executor, workers, tasks),
                    list(store.repaired) if store is not None else [])
