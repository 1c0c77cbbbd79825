"""Design points per second of a sweep, and the scaling from 1 to 2 workers.

Each design point is a passive fixed point (touchdown angle solved at apex speed 1.6,
height 1.05) with its losses, cost of locomotion, eigenvalue and mobility (docs/model.md
eqs. 13-18), over a 100 x 100 grid of segment ratio x knee angle of the linear knee leg
(``segslip.sweep.run_sweep``). Side by side, the reference route: one
``segslip.gaits.fixed_point`` call plus ``segslip.cost.mobility_of`` per point on a
subset of the same points. Numba compile time (or the cache load) is reported on its own.

    python benchmarks/bench_sweep.py [--num 100] [--reference 200]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

import segslip
from segslip import cost, gaits
from segslip.sweep import SweepSpec, run_sweep


def spec(num: int) -> SweepSpec:
    return SweepSpec.create("linear-knee", fixed={"p1": 0.3, "p2": 0.6, "damping_ratio": 0.1},
                            axes={"segment_ratio": {"start": 0.4, "stop": 2.5, "num": num, "scale": "log"},
                                  "knee_angle": {"start": 60, "stop": 170, "num": num}})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num", type=int, default=100, help="grid points per axis")
    parser.add_argument("--reference", type=int, default=200, help="points of the per-point reference route")
    args = parser.parse_args()
    grid = spec(args.num)
    t0 = time.perf_counter()
    run_sweep(spec(2), None, workers=1, progress=False)  # compile or load the numba cache
    print(f"numba compile / cache load: {time.perf_counter() - t0:.2f} s")

    results = {}
    for workers in (1, 2):
        run = run_sweep(grid, None, workers=workers, chunk_size=grid.size // (4 * workers), progress=False)
        results[workers] = run
        print(f"in memory, {workers} worker(s): {grid.size} points in {run.seconds:.2f} s = "
              f"{grid.size / run.seconds:,.0f} points/s  ({run.counts})")
    same = all(np.array_equal(results[1].dataset[v].values, results[2].dataset[v].values, equal_nan=True)
               for v in results[1].dataset.data_vars)
    print(f"scaling 1 -> 2 workers: {results[1].seconds / results[2].seconds:.2f}x; bit-for-bit equal: {same}")
    with tempfile.TemporaryDirectory() as folder:
        run = run_sweep(grid, f"{folder}/bench.zarr", workers=2, chunk_size=1024, progress=False)
        print(f"to a Zarr store, 2 workers, chunks of 1024: {grid.size / run.seconds:,.0f} points/s "
              f"({run.seconds:.2f} s incl. store creation, fsync'ed chunks, index, consolidation)")

    rng = np.random.default_rng(0)
    picks = rng.choice(grid.size, size=min(args.reference, grid.size), replace=False)
    t0 = time.perf_counter()
    for flat in picks:
        i, j = np.unravel_index(flat, grid.shape)
        leg = segslip.LinearKneeLeg(20.0, grid.axes[0].values[i], grid.axes[1].values[j], attachment=(0.3, 0.6),
                                    damping_ratio=0.1)
        point = gaits.fixed_point(leg, speed=1.6, height=1.05)
        if point.ok:
            cost.mobility_of(leg, point)
    reference = len(picks) / (time.perf_counter() - t0)
    fast = grid.size / results[1].seconds
    print(f"reference (fixed_point + mobility_of per point, 1 core): {reference:,.0f} points/s; "
          f"sweep on 1 worker is {fast / reference:.1f}x faster")


if __name__ == "__main__":
    main()
