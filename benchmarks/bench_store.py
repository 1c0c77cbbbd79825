"""The store's array I/O through zarr-python against the hand-written Zarr v3 layout it
replaced (``_handwritten_store.py``), and what the zarr path costs a real sweep, in one
process.

Each route makes the same store from the same results: the metadata and coordinates,
every chunk of every output (the chunk outputs of a real in-memory sweep, cut by the
chunk shape a sweep of that size uses, each chunk file's SHA-256 taken as a done-marker
needs it), the performance index over the grid, and the whole Dataset read back. The
bookkeeping both routes share (the lock, one sync per chunk, markers, verification) is
left out of these timings. The sweep beside them is ``run_sweep`` into a store (zarr
path, bookkeeping included) on a num x num plane of segment ratio x knee angle of the
linear knee leg, its Dataset loaded (verified) after.

    python benchmarks/bench_store.py [--num 60] [--workers 2] [--repeats 3]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import _handwritten_store as hand  # benchmarks/ is on the path when a benchmark runs as a script
from segslip.sweep import BOOKKEEPING, SweepSpec, auto_chunk_size, chunk_blocks, chunk_shape_for, run_sweep
from segslip.sweep import verify_store
from segslip.sweep._layout import chunk_key, open_arrays, own_files, write_layout
from segslip.sweep._outputs import GRID_OUTPUT, chunk_outputs, output_table


def spec(num: int) -> SweepSpec:
    return SweepSpec.create("linear-knee", fixed={"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1},
                            axes={"segment_ratio": {"start": 0.4, "stop": 2.5, "num": num, "scale": "log"},
                                  "knee_angle": {"start": 60, "stop": 170, "num": num}})


def zarr_route(folder: Path, grid, chunk_shape, chunks, index_values) -> dict:
    import xarray as xr

    times = {}
    t0 = time.perf_counter()
    (folder / BOOKKEEPING).mkdir(parents=True)
    write_layout(folder, grid, chunk_shape, BOOKKEEPING)
    times["create"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    files, arrays = open_arrays(folder, tuple(grid.outputs), read_only=False)
    hashes = []
    for index, slices, data in chunks:
        key = chunk_key(index).as_posix()
        for name, values in data.items():
            arrays[name][slices] = values
        hashes.append({name: files.written[f"{name}/{key}"] for name in data})
    arrays[GRID_OUTPUT][...] = index_values
    times["write"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    with xr.open_zarr(own_files(folder, read_only=True), consolidated=True, chunks=None) as dataset:
        dataset = dataset.load()
    times["read"] = time.perf_counter() - t0
    return {"times": times, "dataset": dataset, "hashes": hashes}


def zarr_gathered_route(folder: Path, grid, chunk_shape, chunks, index_values) -> dict:
    """The zarr path with each chunk's outputs written in one event-loop round trip
    (``AsyncArray.setitem`` gathered on zarr's own loop) rather than one per output."""
    import asyncio

    import xarray as xr
    from zarr.core.sync import sync

    times = {}
    t0 = time.perf_counter()
    (folder / BOOKKEEPING).mkdir(parents=True)
    write_layout(folder, grid, chunk_shape, BOOKKEEPING)
    times["create"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    files, arrays = open_arrays(folder, tuple(grid.outputs), read_only=False)
    hashes = []

    async def write(slices, data):
        await asyncio.gather(*(arrays[name].async_array.setitem(slices, values) for name, values in data.items()))

    for index, slices, data in chunks:
        key = chunk_key(index).as_posix()
        sync(write(slices, data))
        hashes.append({name: files.written[f"{name}/{key}"] for name in data})
    arrays[GRID_OUTPUT][...] = index_values
    times["write"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    with xr.open_zarr(own_files(folder, read_only=True), consolidated=True, chunks=None) as dataset:
        dataset = dataset.load()
    times["read"] = time.perf_counter() - t0
    return {"times": times, "dataset": dataset, "hashes": hashes}


def hand_route(folder: Path, grid, chunk_shape, chunks, index_values) -> dict:
    times = {}
    t0 = time.perf_counter()
    (folder / BOOKKEEPING).mkdir(parents=True)
    hand.write_layout(folder, grid, chunk_shape, BOOKKEEPING)
    times["create"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    hashes = []
    for index, slices, data in chunks:
        hashes.append({name: hand.write_chunk(folder, name, index, values, chunk_shape, output_table(name)[0])
                       for name, values in data.items()})
    for index, slices in chunk_blocks(grid.shape, chunk_shape):
        hand.write_chunk(folder, GRID_OUTPUT, index, index_values[slices], chunk_shape, "float64")
    times["write"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    dataset = hand.read_dataset(folder, grid, chunk_shape)
    times["read"] = time.perf_counter() - t0
    return {"times": times, "dataset": dataset, "hashes": hashes}


def best_of(route, repeats: int, *args) -> dict:
    """The route's fastest run (by total) of ``repeats``, each into a fresh folder."""
    runs = []
    for _ in range(repeats):
        folder = Path(tempfile.mkdtemp(prefix="bench-store-"))
        try:
            runs.append(route(folder / "store.zarr", *args))
        finally:
            shutil.rmtree(folder, ignore_errors=True)
    return min(runs, key=lambda r: sum(r["times"].values()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num", type=int, default=60, help="grid points per axis")
    parser.add_argument("--workers", type=int, default=2, help="worker processes of the sweep")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each store route (best kept)")
    args = parser.parse_args()
    warnings.simplefilter("ignore")  # consolidated metadata of Zarr v3 is an extension (a zarr warning)
    grid = spec(args.num)
    t0 = time.perf_counter()
    run_sweep(spec(2), None, workers=1, progress=False)  # compile or load the numba cache
    print(f"numba compile / cache load: {time.perf_counter() - t0:.2f} s (not timed below)")

    memory = run_sweep(grid, None, workers=args.workers, progress=False)
    with tempfile.TemporaryDirectory() as folder:
        store = Path(folder) / "sweep.zarr"
        swept = run_sweep(grid, store, workers=args.workers, progress=False)
        t0 = time.perf_counter()
        loaded = swept.dataset
        load_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        verify_store(store)
        verify_s = time.perf_counter() - t0
    sweep_s = swept.seconds + load_s
    same = all(np.array_equal(loaded[v].values, memory.dataset[v].values, equal_nan=True)
               for v in memory.dataset.data_vars)
    chunk_shape = chunk_shape_for(grid.shape, auto_chunk_size(grid.size, args.workers))
    blocks = chunk_blocks(grid.shape, chunk_shape)
    print(f"sweep: {grid.size} points, {args.workers} workers, {len(blocks)} chunks of {chunk_shape}: "
          f"{swept.seconds:.2f} s into a zarr store + {load_s:.2f} s loading its Dataset (verified; verify alone "
          f"{verify_s:.2f} s) = {sweep_s:.2f} s; in memory {memory.seconds:.2f} s; equal to in memory: {same}")

    names = chunk_outputs(grid.outputs)
    values = {name: memory.dataset[name].values for name in grid.outputs}
    chunks = [(index, slices, {name: values[name][slices] for name in names}) for index, slices in blocks]
    args_ = (grid, chunk_shape, chunks, values[GRID_OUTPUT])
    z = best_of(zarr_route, args.repeats, *args_)
    g = best_of(zarr_gathered_route, args.repeats, *args_)
    h = best_of(hand_route, args.repeats, *args_)
    for label, r in (("zarr-python", z), ("zarr, gathered", g), ("hand-written", h)):
        t = r["times"]
        print(f"{label:>14}: create {t['create'] * 1e3:7.1f} ms, write {len(chunks)} chunks x {len(names)} outputs "
              f"+ index {t['write'] * 1e3:7.1f} ms, read {t['read'] * 1e3:7.1f} ms; total "
              f"{sum(t.values()) * 1e3:7.1f} ms")
    zt, gt, ht = sum(z["times"].values()), sum(g["times"].values()), sum(h["times"].values())
    same_values = all(np.array_equal(z["dataset"][v].values, h["dataset"][v].values, equal_nan=True)
                      for v in memory.dataset.data_vars)
    same_bytes = z["hashes"] == h["hashes"]
    print(f"zarr / hand-written: {zt / ht:.2f}x ({(zt - ht) * 1e3:+.1f} ms); the same values: {same_values}; "
          f"the same chunk bytes (SHA-256): {same_bytes}; attributes equal: "
          f"{z['dataset'].attrs == h['dataset'].attrs == memory.dataset.attrs}")
    print(f"zarr gathered / hand-written: {gt / ht:.2f}x ({(gt - ht) * 1e3:+.1f} ms)")
    for label, total in (("zarr-python", zt), ("zarr, gathered", gt)):
        print(f"share of the sweep's {sweep_s:.2f} s, {label}: array I/O {100 * total / sweep_s:.1f} %, its excess over "
              f"the hand-written layout {100 * (total - ht) / sweep_s:+.1f} % (the rule: zarr only while <= 10 %)")


if __name__ == "__main__":
    main()
