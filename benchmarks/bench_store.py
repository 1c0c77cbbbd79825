"""The store's array I/O through zarr-python (``_zarr_store.py``) against segslip's
hand-written Zarr v3 layout (``segslip.sweep._layout``), and what the zarr path would cost
a real sweep, in one process.

Each route makes the same store from the same results: the metadata and coordinates,
every chunk of every output (the chunk outputs of a real in-memory sweep, cut by the
chunk shape a sweep of that size uses, each chunk file's SHA-256 taken as a done-marker
needs it), the performance index over the grid, and the whole Dataset read back. The
bookkeeping both routes share (the lock, one sync per chunk, markers, verification) is
left out of these timings. The sweep beside them is ``run_sweep`` into a store (segslip's
own layout, bookkeeping included) on a num x num plane of segment ratio x knee angle of
the linear knee leg, its Dataset loaded (verified) after; zarr's share is its excess over
the hand-written layout against that sweep's wall time (the rule: zarr-python only if it
costs a sweep at most 10 %).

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

import _zarr_store as zs  # benchmarks/ is on the path when a benchmark runs as a script
from segslip.sweep import (BOOKKEEPING, SweepSpec, auto_chunk_size, chunk_blocks, chunk_shape_for, run_sweep,
                           verify_store, write_new)
from segslip.sweep._layout import chunk_key, direct_encoders, encode_chunk, write_layout
from segslip.sweep._outputs import GRID_OUTPUT, chunk_outputs, output_table
from segslip.sweep._read import _read_layout


def spec(num: int) -> SweepSpec:
    return SweepSpec.create("linear-knee", fixed={"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1},
                            axes={"segment_ratio": {"start": 0.4, "stop": 2.5, "num": num, "scale": "log"},
                                  "knee_angle": {"start": 60, "stop": 170, "num": num}})


def zarr_route(folder: Path, grid, chunk_shape, chunks, index_values) -> dict:
    import xarray as xr

    times = {}
    t0 = time.perf_counter()
    (folder / BOOKKEEPING).mkdir(parents=True)
    zs.write_layout(folder, grid, chunk_shape, BOOKKEEPING)
    times["create"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    files, arrays = zs.open_arrays(folder, tuple(grid.outputs), read_only=False)
    hashes = []
    for index, slices, data in chunks:
        key = chunk_key(index).as_posix()
        for name, values in data.items():
            arrays[name][slices] = values
        hashes.append({name: files.written[f"{name}/{key}"] for name in data})
    arrays[GRID_OUTPUT][...] = index_values
    times["write"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    with xr.open_zarr(zs.own_files(folder, read_only=True), consolidated=True, chunks=None) as dataset:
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
    zs.write_layout(folder, grid, chunk_shape, BOOKKEEPING)
    times["create"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    files, arrays = zs.open_arrays(folder, tuple(grid.outputs), read_only=False)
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
    with xr.open_zarr(zs.own_files(folder, read_only=True), consolidated=True, chunks=None) as dataset:
        dataset = dataset.load()
    times["read"] = time.perf_counter() - t0
    return {"times": times, "dataset": dataset, "hashes": hashes}


def hand_route(folder: Path, grid, chunk_shape, chunks, index_values) -> dict:
    """segslip's own path: ``_layout.write_layout``, each chunk encoded (``encode_chunk``)
    and written by ``write_new``, the Dataset decoded by ``open_store``'s ``_read_layout``."""
    import hashlib
    import json

    times = {}
    t0 = time.perf_counter()
    (folder / BOOKKEEPING).mkdir(parents=True)
    write_layout(folder, grid, chunk_shape, {"zarr_format": 3, "node_type": "group", "attributes": {}})
    times["create"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    encoders = direct_encoders(folder, tuple(grid.outputs))
    codec = next(iter(encoders.values()))[1]

    def write(name, index, values) -> str:
        payload = encode_chunk(values, chunk_shape, output_table(name)[0], codec)
        chunk_file = folder / name / chunk_key(index)
        chunk_file.parent.mkdir(parents=True, exist_ok=True)
        write_new(chunk_file, payload, durable=False)
        return hashlib.sha256(payload).hexdigest()

    hashes = [{name: write(name, index, values) for name, values in data.items()} for index, _, data in chunks]
    for index, slices in chunk_blocks(grid.shape, chunk_shape):
        write(GRID_OUTPUT, index, index_values[slices])
    times["write"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    info = {"spec": json.loads(grid.canonical_json()), "axes": list(grid.axis_names), "shape": list(grid.shape),
            "chunk_shape": list(chunk_shape)}
    dataset = _read_layout(folder, info, direct_encoders(folder, tuple(grid.outputs)))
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

    memory = min((run_sweep(grid, None, workers=args.workers, progress=False) for _ in range(args.repeats)),
                 key=lambda r: r.seconds)
    sweeps = []
    for _ in range(args.repeats):  # the fastest of ``repeats`` sweeps into a store, each a fresh one
        with tempfile.TemporaryDirectory() as folder:
            store = Path(folder) / "sweep.zarr"
            swept = run_sweep(grid, store, workers=args.workers, progress=False)
            t0 = time.perf_counter()
            loaded = swept.dataset
            load_s = time.perf_counter() - t0
            t0 = time.perf_counter()
            verify_store(store)
            verify_s = time.perf_counter() - t0
        sweeps.append((swept.seconds + load_s, swept, loaded, load_s, verify_s))
    _, swept, loaded, load_s, verify_s = min(sweeps, key=lambda s: s[0])
    sweep_s = swept.seconds + load_s
    same = all(np.array_equal(loaded[v].values, memory.dataset[v].values, equal_nan=True)
               for v in memory.dataset.data_vars)
    chunk_shape = chunk_shape_for(grid.shape, auto_chunk_size(grid.size, args.workers))
    blocks = chunk_blocks(grid.shape, chunk_shape)
    print(f"sweep: {grid.size} points, {args.workers} workers, {len(blocks)} chunks of {chunk_shape}: "
          f"{swept.seconds:.2f} s into a store + {load_s:.2f} s loading its Dataset (verified; verify alone "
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
        print(f"{label}: {100 * (total - ht) / sweep_s:+.1f} % on the sweep's {sweep_s:.2f} s (its excess over the "
              f"hand-written layout); array I/O {100 * total / (sweep_s - ht + total):.1f} % of a sweep on zarr "
              f"(the rule: zarr-python only while <= 10 %)")


if __name__ == "__main__":
    main()
