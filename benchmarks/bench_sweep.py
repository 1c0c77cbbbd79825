"""Design points per second of a sweep, in memory and into its store, the store's
overhead, the start-up of a small plane, and the per-point reference route.

Each design point is a passive fixed point (touchdown angle solved at apex speed 1.6,
height 1.05) with its losses, cost of locomotion, eigenvalue and mobility (docs/model.md
eqs. 13-18), over a num x num grid of segment ratio x knee angle of the linear knee leg
(``segslip.sweep.run_sweep``). Side by side, the reference route: one
``segslip.gaits.fixed_point`` call plus ``segslip.cost.mobility_of`` per point on a
subset of the same points, whose touchdown angles are compared with the sweep's. Numba
compile time (or the cache load) is reported on its own and kept out of the timings.

    python benchmarks/bench_sweep.py [--num 100] [--reference 200]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import segslip
from segslip import cost, gaits
from segslip.sweep import SweepSpec, auto_chunk_size, run_sweep, verify_store


def spec(num: int) -> SweepSpec:
    return SweepSpec.create("linear-knee", fixed={"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1},
                            axes={"segment_ratio": {"start": 0.4, "stop": 2.5, "num": num, "scale": "log"},
                                  "knee_angle": {"start": 60, "stop": 170, "num": num}})


def startup(folder: str) -> None:
    """Wall time of ``segslip sweep`` on a 4 x 4 plane in a fresh process, beside a bare
    ``python -c pass`` (both best of three)."""
    path = Path(folder) / "small.toml"
    path.write_text('[leg]\nkind = "linear-knee"\n[axes]\nsegment_ratio = [0.8, 1.0, 1.2, 1.4]\n'
                    'knee_angle = [90, 100, 110, 120]\n')

    def best(command) -> float:
        times = []
        for k in range(3):
            t0 = time.perf_counter()
            subprocess.run([*command, *(["--out", f"{folder}/small{k}.zarr"] if "sweep" in command else [])],
                           check=True, capture_output=True)
            times.append(time.perf_counter() - t0)
        return min(times)

    bare = best([sys.executable, "-c", "pass"])
    small = best([sys.executable, "-m", "segslip.cli", "sweep", str(path), "--processes", "1"])
    print(f"start-up: segslip sweep of a 4 x 4 plane into a store {small:.2f} s; bare python {bare:.2f} s; "
          f"difference {small - bare:.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num", type=int, default=100, help="grid points per axis")
    parser.add_argument("--reference", type=int, default=200, help="points of the per-point reference route")
    args = parser.parse_args()
    grid = spec(args.num)
    t0 = time.perf_counter()
    run_sweep(spec(2), None, workers=1, progress=False)  # compile or load the numba cache
    print(f"numba compile / cache load: {time.perf_counter() - t0:.2f} s")

    results, parent_cpu = {}, {}
    for workers in (1, 2):
        cpu = time.process_time()
        run = run_sweep(grid, None, workers=workers, progress=False)
        parent_cpu[workers] = time.process_time() - cpu
        results[workers] = run
        print(f"in memory, {workers} worker(s), chunks of {auto_chunk_size(grid.size, workers)}: {grid.size} points "
              f"in {run.seconds:.2f} s = {grid.size / run.seconds:,.0f} points/s  ({run.counts})")
    same = all(np.array_equal(results[1].dataset[v].values, results[2].dataset[v].values, equal_nan=True)
               for v in results[1].dataset.data_vars)
    print(f"scaling 1 -> 2 workers: {results[1].seconds / results[2].seconds:.2f}x; bit-for-bit equal: {same}")
    with tempfile.TemporaryDirectory() as folder:
        cpu = time.process_time()
        run = run_sweep(grid, f"{folder}/bench.zarr", workers=2, progress=False)
        cpu = time.process_time() - cpu
        t_verify = time.perf_counter()
        whole = verify_store(f"{folder}/bench.zarr").ok
        t_verify = time.perf_counter() - t_verify
        same = all(np.array_equal(run.dataset[v].values, results[2].dataset[v].values, equal_nan=True)
                   for v in run.dataset.data_vars)
        print(f"to a Zarr store, 2 workers: {grid.size / run.seconds:,.0f} points/s ({run.seconds:.2f} s incl. store "
              f"creation, one sync per chunk, index, reading back verified); store overhead "
              f"{run.seconds - results[2].seconds:+.2f} s vs in memory; equal to in memory: {same}; "
              f"verify {t_verify:.2f} s ({'ok' if whole else 'NOT OK'})")
        # CPU time of this (the writing) process: robust to other load on the machine
        print(f"parent-process CPU, 2 workers: store {cpu:.2f} s vs in memory {parent_cpu[2]:.2f} s: the store "
              f"costs {(cpu - parent_cpu[2]) / grid.size * 1e6:.1f} us of CPU per point")
        startup(folder)

    rng = np.random.default_rng(0)
    picks = rng.choice(grid.size, size=min(args.reference, grid.size), replace=False)
    angles = results[1].dataset["touchdown_angle_deg"].values
    worst = 0.0
    t0 = time.perf_counter()
    for flat in picks:
        i, j = np.unravel_index(flat, grid.shape)
        leg = segslip.LinearKneeLeg(20.0, grid.axes[0].values[i], grid.axes[1].values[j], attachment=(0.3, 0.6),
                                    damping_ratio=0.1)
        point = gaits.fixed_point(leg, speed=1.6, height=1.05)
        if point.ok:
            cost.mobility_of(leg, point)
            worst = max(worst, abs(point.touchdown_angle_deg - angles[i, j]))
    reference = len(picks) / (time.perf_counter() - t0)
    fast = grid.size / results[1].seconds
    print(f"reference (fixed_point + mobility_of per point, 1 core): {reference:,.0f} points/s; "
          f"sweep on 1 worker is {fast / reference:.1f}x faster; largest touchdown-angle difference "
          f"{worst:.1e} deg over {len(picks)} points")


if __name__ == "__main__":
    main()
